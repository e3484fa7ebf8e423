//! The agents of a re-run of a recording whose vehicles were flown by programs of the
//! user's (`[external]`): each sends, at every tick, the command its vehicle's program
//! sent, as recorded, so that the world — dynamics, admission, and the command links with
//! their seeded fates — runs again against what the programs did, without them.
//!
//! With `[comm]` the commands are those of `/command_sent` (every command as sent, the
//! lost ones too; the re-run's links decide their fate again); without it, those of
//! `/command` (in lockstep, each applied at the tick it answers). A run with `[external]`
//! vehicles records both at every tick.

use swarm_agent::sensing::Perception;
use swarm_agent::{Agent, Controller, Step};
use swarm_recorder::Recording;
use swarm_schemas::Scenario;
use swarm_schemas::wire::{Command, Telemetry};

/// A vehicle's recorded commands, by tick.
struct Replayed {
    commands: Vec<Option<Command>>,
}

impl Controller for Replayed {
    fn step(&mut self, perception: &Perception) -> Step {
        let tick = perception.tick;
        let command = self.commands[tick as usize].expect("checked complete before the re-run");
        Step {
            command,
            telemetry: Telemetry {
                id: command.id,
                tick,
                ..Telemetry::default()
            },
            beacon: None,
        }
    }
}

/// A vehicle and tick the recording holds no command of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Missing {
    pub vehicle: u32,
    pub tick: u64,
}

/// One agent per vehicle of `scenario`, each sending its recorded commands; the first
/// vehicle and tick without one if the recording lacks any (an agent lost or late, a
/// recording cut short).
pub fn agents(scenario: &Scenario, recording: &Recording) -> Result<Vec<Agent>, Missing> {
    let ticks = scenario.timing.ticks() as usize;
    let count = scenario.fleet.count;
    let mut table = vec![vec![None; ticks]; count];
    let mut put = |c: &Command| {
        if let Some(slot) = table
            .get_mut(c.id as usize)
            .and_then(|v| v.get_mut(c.tick as usize))
        {
            slot.get_or_insert(*c);
        }
    };
    if scenario.comm.is_some() {
        recording
            .commands_sent
            .iter()
            .for_each(|s| put(&s.message.command));
    } else {
        recording.commands.iter().for_each(|c| put(&c.message));
    }
    for (vehicle, commands) in table.iter().enumerate() {
        if let Some(tick) = commands.iter().position(Option::is_none) {
            return Err(Missing {
                vehicle: vehicle as u32,
                tick: tick as u64,
            });
        }
    }
    Ok(table
        .into_iter()
        .enumerate()
        .map(|(id, commands)| {
            Agent::with_controller(scenario, id as u32, Box::new(Replayed { commands }))
        })
        .collect())
}

//! What the network layer decides for each command and beacon the scheduler takes in, the
//! delivery of those that are due, and the command failsafe.

use swarm_network::Fate;
use swarm_schemas::scenario::comm::FailsafeAction;
use swarm_schemas::wire::{Beacon, Command, CommandFate, SentCommand, WorldEventKind};

use super::{Scheduler, Transport};
use crate::in_flight::InFlight;

impl Scheduler {
    /// Hands `command`, sent at `now`, to its link; one the link delivers is applied
    /// when due ([`Scheduler::deliver_commands`]). An id that names no vehicle has no
    /// link and goes straight to the world, which rejects it.
    pub(super) fn send_command<T: Transport>(
        &mut self,
        transport: &mut T,
        command: &Command,
        now: u64,
    ) -> Result<(), T::Error> {
        let fate = self.network.send_command(command.id, now);
        let (logged, due) = match fate {
            Some(Fate::Delivered(due)) => (CommandFate::DELIVERED, due),
            Some(Fate::Lost) => (CommandFate::LOST, 0),
            Some(Fate::RateLimited) => (CommandFate::RATE_LIMITED, 0),
            Some(Fate::Blackout) => (CommandFate::BLACKOUT, 0),
            None => (CommandFate::NO_LINK, 0),
        };
        self.took_in(command, now, logged, due);
        match fate {
            Some(Fate::Delivered(due)) => self.commands_in_flight.push(due, now, *command),
            Some(_) => {}
            None => {
                self.apply(transport, command, now)?;
            }
        }
        Ok(())
    }

    /// Notes, for the log of a run with `[comm]`, that `command` was taken in at `now`
    /// and what became of it (`due`: when its link delivers it, or 0).
    pub(super) fn took_in(&mut self, command: &Command, now: u64, fate: CommandFate, due: u64) {
        if let Some(sent) = &mut self.sent {
            sent.push(SentCommand {
                sent_time_ns: now,
                due_time_ns: due,
                command: *command,
                fate,
                _reserved: 0,
            });
        }
    }

    /// Applies every command due by `now`, in delivery order. In realtime
    /// (`period_ns`), each applied command's age since its frame is measured too.
    pub(super) fn deliver_commands<T: Transport>(
        &mut self,
        transport: &mut T,
        now: u64,
        period_ns: Option<u64>,
    ) -> Result<(), T::Error> {
        let mut due = std::mem::replace(&mut self.commands_in_flight, InFlight::with_capacity(0));
        let result = due.take_due(now, |sent, command| {
            if self.apply(transport, &command, now)? {
                let vehicle = command.id as usize;
                self.network.command_stats.delivered(vehicle, sent, now);
                if let Some(period_ns) = period_ns {
                    let age = now.saturating_sub(command.tick * period_ns);
                    self.command_age.record(age);
                }
            }
            Ok(())
        });
        self.commands_in_flight = due;
        result
    }

    /// Acts for every vehicle whose newest command is older than the failsafe time.
    pub(super) fn check_failsafe<T: Transport>(
        &mut self,
        transport: &mut T,
    ) -> Result<(), T::Error> {
        let failsafe = self.network.failsafe();
        let Some(after_s) = failsafe.after_s else {
            return Ok(());
        };
        let now = self.world.sim_time_ns();
        let after_ns = (after_s * 1e9).round() as u64;
        for id in 0..self.last_applied_ns.len() {
            let age = now.saturating_sub(self.last_applied_ns[id]);
            if self.failsafe_on[id] || age <= after_ns {
                continue;
            }
            self.failsafe_on[id] = true;
            self.failsafes += 1;
            if failsafe.action == FailsafeAction::Cut {
                self.world.cut_motors(id as u32);
            }
            let age_s = age as f64 * 1e-9;
            self.event(transport, WorldEventKind::FAILSAFE, id as u32, age_s)?;
        }
        Ok(())
    }

    /// Hands a copy of `beacon` to the link to each of its leader's followers; the
    /// distances are those of the frame the leader answered.
    pub(super) fn send_beacon(&mut self, beacon: &Beacon) {
        let frame = &self.frame;
        let in_flight = &mut self.beacons_in_flight;
        let distance = |a: u32, b: u32| match (frame.get(a as usize), frame.get(b as usize)) {
            (Some(a), Some(b)) => {
                let d: f64 = (0..3)
                    .map(|k| (a.position[k] - b.position[k]).powi(2))
                    .sum();
                d.sqrt()
            }
            _ => 0.0,
        };
        self.network.send_beacon(beacon, distance, |copy, due| {
            in_flight.push(due, beacon.sim_time_ns, copy);
        });
    }
}

//! The realtime clock: frame k due at t0 + k·period/speed of wall time, commands applied
//! as their links deliver them between frames (zero-order hold), their ages measured,
//! an agent without a new command in a period counted as missing.

use std::time::{Duration, Instant};

use swarm_schemas::wire::CommandFate;

use super::{Scheduler, Transport};

impl Scheduler {
    pub(super) fn realtime<T: Transport>(
        &mut self,
        transport: &mut T,
        speed: f64,
    ) -> Result<(), T::Error> {
        let period_s = self.world.control_period_ns() as f64 * 1e-9 / speed;
        let due = |tick: u64| Duration::from_secs_f64(tick as f64 * period_s);
        let t0 = self.started;
        for tick in 0..self.ticks {
            transport.check_stop(tick)?;
            if t0.elapsed() > due(tick + 1) {
                self.counts.overruns += 1;
            }
            self.publish_frame(transport, 0)?;
            let lateness = t0.elapsed().saturating_sub(due(tick));
            self.frame_lateness.record(lateness.as_nanos() as u64);
            // An agent given less than half its period by the world's own delay is not
            // to blame if it misses the tick (summary: `commands_missing_late_frame`).
            let late_frame = lateness.as_secs_f64() > 0.5 * period_s;
            let next = t0 + due(tick + 1);
            loop {
                self.drain_realtime(transport, tick, speed)?;
                let now = Instant::now();
                if now >= next {
                    break;
                }
                // Wake for the next command the links deliver, or the next frame.
                let wake = self.commands_in_flight.next_due_ns().map_or(next, |at| {
                    next.min(t0 + Duration::from_secs_f64(at as f64 * 1e-9 / speed))
                });
                self.wait(transport, tick, wake.saturating_duration_since(now))?;
            }
            self.check_failsafe(transport)?;
            for agent in &mut self.agents {
                if !agent.fresh {
                    self.counts.missing += 1;
                    self.counts.missing_late_frame += u64::from(late_frame);
                }
                agent.fresh = false;
            }
            self.step(transport)?;
        }
        Ok(())
    }

    fn drain_realtime<T: Transport>(
        &mut self,
        transport: &mut T,
        tick: u64,
        speed: f64,
    ) -> Result<(), T::Error> {
        let period_ns = self.world.control_period_ns();
        while let Some(command) = self.next_command(transport)? {
            let sim_now = (self.started.elapsed().as_secs_f64() * speed * 1e9) as u64;
            if command.tick > tick {
                self.took_in(&command, sim_now, CommandFate::FUTURE, 0);
                self.reject_future(transport, &command)?;
                continue;
            }
            if command.tick < tick {
                self.counts.late += 1;
            }
            if let Some(agent) = self.agents.get(command.id as usize)
                && agent.answered.is_some_and(|newest| newest > command.tick)
            {
                // The agent's newer command is held already.
                self.took_in(&command, sim_now, CommandFate::SUPERSEDED, 0);
                continue;
            }
            self.send_command(transport, &command, sim_now)?;
            if let Some(agent) = self.agents.get_mut(command.id as usize) {
                agent.answered = Some(command.tick);
                agent.fresh = true;
            }
        }
        let sim_now = self.started.elapsed().as_secs_f64() * speed * 1e9;
        self.deliver_commands(transport, sim_now as u64, Some(period_ns))
    }
}

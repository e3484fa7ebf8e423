//! How each agent ended and how the commands travelled, for the summary.

use swarm_schemas::summary::{CommStats, Outcome, RealtimeTiming};
use swarm_schemas::wire::WorldStats;

use super::intake::Observed;
use crate::launch::{Children, describe};
use crate::run_summary::percentiles;
use swarm_recorder::{Level, RecordError, Recorder};

/// Each vehicle's outcome, from its agent's exit and the world's view of it; `cut_short`
/// names why the run ended early, which a cleanly exited agent then did not complete.
/// Each failed one is also an event; the first error recording them is returned beside
/// the outcomes, which are whole all the same.
pub(super) fn outcomes(
    children: &Children,
    recorder: &mut Recorder,
    observed: &Observed,
    cut_short: Option<&str>,
    count: usize,
) -> (Vec<Outcome>, Result<(), RecordError>) {
    let mut recorded = Ok(());
    let time = observed.last_header.sim_time_ns;
    let mut outcomes = Vec::with_capacity(count);
    for id in 0..count as u32 {
        // A manual agent has no exit status: the world's view is all there is.
        let exit = children
            .agent_status(id)
            .map(|s| Outcome::from_words(&describe(&s)));
        let outcome = match (exit, observed.lost_at[id as usize], cut_short) {
            (Some(Outcome::Failed(exit)), _, _) => Outcome::Failed(exit),
            _ if observed.never_connected[id as usize] => {
                Outcome::Failed("never connected: no command in the whole run".to_owned())
            }
            (_, Some(at), _) => Outcome::Failed(format!("lost: no command since t = {at:.3} s")),
            (_, None, Some(why)) => Outcome::Failed(why.to_owned()),
            _ => Outcome::Completed,
        };
        if let Outcome::Failed(why) = &outcome
            && let Err(e) = recorder.event(time, Level::Warning, &format!("agent-{id}"), why)
            && recorded.is_ok()
        {
            recorded = Err(e);
        }
        outcomes.push(outcome);
    }
    (outcomes, recorded)
}

pub(super) fn comm_stats(s: &WorldStats) -> CommStats {
    let (latency_kind, latency) = if s.clock == WorldStats::REALTIME {
        ("command age at application (simulated)", &s.command_age)
    } else {
        (
            "lockstep round trip: frame out to every command in (wall)",
            &s.lockstep_latency,
        )
    };
    CommStats {
        stepping_wall_time_s: s.wall_time_ns as f64 * 1e-9,
        commands_applied: s.commands_applied,
        commands_late: s.commands_late,
        commands_missing: s.commands_missing,
        deadline_misses: s.deadline_misses,
        lockstep_broken: s.clock == WorldStats::LOCKSTEP && s.deadline_misses > 0,
        latency_kind: latency_kind.to_owned(),
        latency_ns: percentiles(latency),
        realtime: (s.clock == WorldStats::REALTIME).then(|| RealtimeTiming {
            frame_lateness_ns: percentiles(&s.frame_lateness),
            overruns: s.overruns,
            commands_missing_late_frame: s.commands_missing_late_frame,
        }),
    }
}

//! The single-vehicle trackers of thesis chapter 3 on their shipped scenarios, in-process:
//! §3.1's Euler-angle tracker on the figure-eight of §3.1.3 (Theorem 3.1) and §3.2's
//! adaptive quaternion tracker through the disturbances and the mass step of §3.2.3
//! (Theorem 3.2), whose estimates must stay bounded and on the right side of their
//! projection bounds at every tick.

use swarm_schemas::wire::Telemetry;
use swarm_supervisor::progress::Progress;
use swarm_tests::scenario;

use swarm_tests::assert_meets_claims;

use crate::controller3::EstimateWatch;

/// The estimate watch plus the largest position error over two windows: right after the
/// mass step, and once the estimates have absorbed it.
struct StepWatch {
    estimates: EstimateWatch,
    step_at_s: f64,
    settled_from_s: f64,
    peak_after_step: f64,
    worst_settled: f64,
}

impl Progress for StepWatch {
    fn advance(&mut self, _: u64, _: u64) {}

    fn telemetry(&mut self, time_s: f64, t: &Telemetry) {
        self.estimates.telemetry(time_s, t);
        let error = t.position_error.iter().map(|x| x * x).sum::<f64>().sqrt();
        if time_s >= self.settled_from_s {
            self.worst_settled = self.worst_settled.max(error);
        } else if time_s >= self.step_at_s {
            self.peak_after_step = self.peak_after_step.max(error);
        }
    }
}

/// Theorem 3.2's claim through §3.2.3's mass step: after the transient the error stays
/// within the file's tolerance for the whole rest of the run, not only at its end.
#[test]
fn ch3_adaptive_tracks_through_the_mass_step_with_bounded_estimates() {
    let s = scenario("ch3-adaptive");
    let step_at_s = s
        .truth
        .as_ref()
        .and_then(|t| t.mass.step_at_s)
        .expect("ch3-adaptive steps the mass");
    let mut watch = StepWatch {
        estimates: EstimateWatch::new(&s),
        step_at_s,
        settled_from_s: step_at_s + 10.0,
        peak_after_step: 0.0,
        worst_settled: 0.0,
    };
    assert_meets_claims(&s, &mut watch);
    watch.estimates.report(&s.name);
    eprintln!(
        "ch3-adaptive: peak error {:.4} m within 10 s of the mass step, at most {:.4} m after",
        watch.peak_after_step, watch.worst_settled
    );
    assert!(
        watch.worst_settled <= s.expect.final_position_error_m,
        "error {:.4} m more than 10 s after the mass step",
        watch.worst_settled
    );
}

//! Controller 2 (thesis §4.3) on its shipped scenarios, in-process: the formation claims
//! of Theorem 4.2 under the disturbances (4.79)/(4.80) without velocity measurement, the
//! observers' convergence to the world truth ("all the observers converge to the real
//! values", §4.3.4), and the gain over Controller 1 on the same disturbed run.

use swarm_schemas::Scenario;
use swarm_schemas::scenario::{C1Gains, ControllerSpec};
use swarm_schemas::wire::{FrameHeader, Telemetry, VehicleState};
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_tests::{read_summary, scenario, scenario_path, swarm, temp_dir};
use swarm_world::{Perturbations, TruthModel};

/// The observers are judged over the last this many seconds of a run.
const WINDOW_S: f64 = 10.0;

/// Sums of squared estimate errors over the window, for one vehicle.
#[derive(Debug, Default, Clone, Copy)]
struct ObserverErrors {
    samples: u64,
    velocity: f64,
    velocity_disturbance: f64,
    velocity_disturbance_truth: f64,
    angular_disturbance: f64,
    angular_disturbance_truth: f64,
}

impl ObserverErrors {
    fn rms(sum: f64, samples: u64) -> f64 {
        (sum / samples as f64).sqrt()
    }
}

/// Watches an in-process run: keeps the latest frame and compares each telemetry with it
/// and with the world truth at the same instant.
struct TruthComparison {
    truth: TruthModel,
    from_s: f64,
    frame: Vec<VehicleState>,
    errors: Vec<ObserverErrors>,
}

impl TruthComparison {
    fn new(s: &Scenario) -> Self {
        TruthComparison {
            truth: TruthModel::new(s),
            from_s: s.timing.duration_s - WINDOW_S,
            frame: Vec::with_capacity(s.fleet.count),
            errors: vec![ObserverErrors::default(); s.fleet.count],
        }
    }
}

fn squared_distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum()
}

impl Progress for TruthComparison {
    fn advance(&mut self, _: u64, _: u64) {}

    fn frame(&mut self, _header: &FrameHeader, frame: &[VehicleState]) {
        self.frame.clear();
        self.frame.extend_from_slice(frame);
    }

    fn telemetry(&mut self, time_s: f64, t: &Telemetry) {
        if time_s < self.from_s {
            return;
        }
        let id = t.id as usize;
        let state = &self.frame[id];
        assert_eq!(state.id, t.id);
        let truth = self.truth.at(id, time_s);
        let (d_v, d_omega): ([f64; 3], [f64; 3]) = (truth.d_v.into(), truth.d_omega.into());
        let e = &mut self.errors[id];
        e.samples += 1;
        e.velocity += squared_distance(&t.velocity_estimate, &state.velocity);
        e.velocity_disturbance += squared_distance(&t.velocity_disturbance_estimate, &d_v);
        e.velocity_disturbance_truth += squared_distance(&d_v, &[0.0; 3]);
        e.angular_disturbance += squared_distance(&t.angular_disturbance_estimate, &d_omega);
        e.angular_disturbance_truth += squared_distance(&d_omega, &[0.0; 3]);
    }
}

/// Runs `s` and checks that over the last [`WINDOW_S`] every vehicle's velocity estimate
/// is within 0.05 m/s RMS of the truth, and its d_v estimate within 10 % of the
/// disturbance's RMS; returns the worst of each (velocity, d_v ratio, d_ω ratio).
fn assert_observers_converge(s: &Scenario) -> (f64, f64, f64) {
    let mut watch = TruthComparison::new(s);
    in_process::run(s, &mut watch);
    let (mut worst_v, mut worst_dv, mut worst_dw) = (0.0f64, 0.0f64, 0.0f64);
    for (id, e) in watch.errors.iter().enumerate() {
        assert!(e.samples > 0, "{}: no telemetry from vehicle {id}", s.name);
        let velocity = ObserverErrors::rms(e.velocity, e.samples);
        let d_v = ObserverErrors::rms(e.velocity_disturbance, e.samples);
        let d_v_truth = ObserverErrors::rms(e.velocity_disturbance_truth, e.samples);
        let d_w = ObserverErrors::rms(e.angular_disturbance, e.samples);
        let d_w_truth = ObserverErrors::rms(e.angular_disturbance_truth, e.samples);
        assert!(
            velocity <= 0.05,
            "{}: vehicle {id}'s velocity estimate is {velocity:.4} m/s RMS off",
            s.name
        );
        assert!(
            d_v <= 0.1 * d_v_truth,
            "{}: vehicle {id}'s d_v estimate is {d_v:.4} m/s² RMS off, truth RMS {d_v_truth:.3}",
            s.name
        );
        worst_v = worst_v.max(velocity);
        worst_dv = worst_dv.max(d_v / d_v_truth);
        worst_dw = worst_dw.max(d_w / d_w_truth);
    }
    (worst_v, worst_dv, worst_dw)
}

#[test]
fn c2_sine_observers_converge_to_the_truth() {
    let (v, d_v, d_w) = assert_observers_converge(&scenario("c2-sine"));
    eprintln!("c2-sine: worst RMS v error {v:.4} m/s, d_v {d_v:.4}, d_ω {d_w:.4} of RMS");
}

#[test]
fn c2_sine_rand_observers_converge_to_the_truth() {
    let (v, d_v, d_w) = assert_observers_converge(&scenario("c2-sine-rand"));
    eprintln!("c2-sine-rand: worst RMS v error {v:.4} m/s, d_v {d_v:.4}, d_ω {d_w:.4} of RMS");
}

/// Controller 1 with the same gains, limits and filter, given the velocity C2 is denied,
/// cannot reject d_v: with k1 = 1, k2 = 2 a constant d_v leaves p_e = d_v/(1 + k1k2), about
/// 0.6 m here. C2 must end closer on every vehicle's worst case.
#[test]
fn c2_beats_c1_on_the_disturbed_scenario() {
    let c2 = scenario("c2-sine");
    let ControllerSpec::C2(g) = c2.controller else {
        panic!("c2-sine runs controller 2")
    };
    let mut c1 = c2.clone();
    c1.controller = ControllerSpec::C1(C1Gains {
        k1: g.k1,
        k2: g.k2,
        attitude: g.attitude,
    });
    let with_c2 = in_process::run(&c2, &mut ());
    let with_c1 = in_process::run(&c1, &mut ());
    let (e2, e1) = (
        with_c2.final_position_error_m.max,
        with_c1.final_position_error_m.max,
    );
    eprintln!("c2-sine final position error: c2 {e2:.4} m, c1 {e1:.4} m");
    assert!(e2 < 0.25 * e1, "c2 {e2} m vs c1 {e1} m");
}

/// The world process integrates the same truth (random phases from the seed included)
/// and the agent processes withhold velocity alike: 5 s of c2-sine-rand across processes
/// end in exactly the in-process states.
#[test]
fn c2_sine_rand_across_processes_equals_in_process() {
    let dir = temp_dir();
    let output = swarm()
        .arg("run")
        .arg(scenario_path("c2-sine-rand"))
        .args(["--duration", "5", "--out"])
        .arg(dir.path())
        .output()
        .expect("swarm runs");
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let across = read_summary(dir.path());
    let mut s = scenario("c2-sine-rand");
    s.timing.duration_s = 5.0;
    let local = in_process::run(&s, &mut ());
    assert_eq!(across.clock, "lockstep");
    assert_eq!(across.ticks, local.ticks);
    for (a, b) in across.agents.iter().zip(&local.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
    }
}

/// V2 = ½‖p_e‖² + ½‖v_e‖² of (4.61) for one vehicle (no neighbours, so no β), from the
/// controller's own errors (v_e is on the estimate v̂), recorded every tick.
struct LyapunovTrace(Vec<(f64, f64)>);

impl Progress for LyapunovTrace {
    fn advance(&mut self, _: u64, _: u64) {}

    fn telemetry(&mut self, time_s: f64, t: &Telemetry) {
        let half_square = |v: &[f64; 3]| 0.5 * v.iter().map(|x| x * x).sum::<f64>();
        self.0.push((
            time_s,
            half_square(&t.position_error) + half_square(&t.velocity_error),
        ));
    }
}

/// With constant disturbances (where Lemma 4.1 promises exact convergence), one vehicle
/// flying to a goal: once take-off is over and the observers have converged, V2 decreases
/// at every tick and the errors vanish, as (4.75) says.
#[test]
fn c2_lyapunov_function_decreases_under_constant_disturbance() {
    use swarm_schemas::scenario::{PathSpec, Signal, StartLayout};

    let mut s = scenario("c2-sine");
    s.fleet.count = 1;
    s.fleet.start = StartLayout::Positions {
        positions_m: vec![[0.0, 0.0, 0.0]],
    };
    s.reference.path = PathSpec::Goal {
        point_m: [2.0, 1.0, -3.0],
    };
    s.reference.heading = Signal {
        offset: 0.3,
        ..Signal::default()
    };
    let truth = s.truth.as_mut().expect("c2-sine has a truth table");
    for signal in truth
        .velocity_disturbance
        .iter_mut()
        .chain(&mut truth.angular_disturbance)
    {
        signal.sines.clear();
    }
    s.timing.duration_s = 15.0;
    let mut trace = LyapunovTrace(Vec::new());
    in_process::run(&s, &mut trace);
    let settled: Vec<(f64, f64)> = trace.0.into_iter().filter(|(t, _)| *t >= 3.0).collect();
    assert_eq!(settled.len(), 6_000, "one sample per tick from 3 s to 15 s");
    for w in settled.windows(2) {
        let ((t0, v0), (t1, v1)) = (w[0], w[1]);
        assert!(
            v1 <= v0 * (1.0 + 1e-9),
            "V2 grew from {v0:e} at {t0} s to {v1:e} at {t1} s"
        );
    }
    let (_, last) = settled.last().copied().unwrap();
    assert!(last < 1e-8, "V2 ends at {last:e}");
}

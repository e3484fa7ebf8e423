//! Controller 3 (thesis §4.4) on its shipped scenarios, in-process: the formation claims
//! of Theorem 4.3 with unknown, varying mass and inertia and the disturbances of
//! (4.114)/(4.115); the adaptive estimates staying bounded and on the right side of their
//! projection bounds at every tick ("they need not converge", §4.4.3); the thesis's
//! Lyapunov function along a run with constant parameters; and the gain over
//! Controller 1 on the same disturbed run.

use nalgebra::{UnitQuaternion, Vector3};
use swarm_agent::control::formation_c3::{FormationC3, TrueParameters};
use swarm_agent::control::neighbourhood::Avoidance;
use swarm_agent::controller::Controller;
use swarm_agent::role::FormationReference;
use swarm_agent::sensing::{Perception, Sensing};
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{
    C1Gains, C3Gains, ControllerSpec, PathSpec, StartLayout, Truth, Variation, VehicleModel,
};
use swarm_schemas::wire::{Telemetry, VehicleState};
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_tests::{assert_meets_claims, scenario};
use swarm_world::World;

/// Largest |d̂| (m/s² or rad/s²) the estimates may reach: ten times the largest true
/// disturbance of the scenarios (1.7). "Bounded" is a claim about the whole run, so any
/// fixed bound would do; this one catches a drifting estimate long before it hurts.
const DISTURBANCE_ESTIMATE_BOUND: f64 = 17.0;

/// Watches every tick's telemetry: the projected estimates never cross their bounds,
/// every estimate stays finite and bounded; records the extremes for the report. The
/// telemetry carries 1/m̂ and 1/Ĵ whichever the law estimates, so Controller 3's
/// projection bounds (on 1/m̂, 1/Ĵ) are floors and the §3.2 tracker's (on m̂, Ĵ) ceilings;
/// the other side is bounded at a factor 10 from the nominal value.
#[derive(Debug)]
pub(crate) struct EstimateWatch {
    inverse_mass_floor: f64,
    inverse_inertia_floor: [f64; 3],
    inverse_mass_ceiling: f64,
    inverse_inertia_ceiling: [f64; 3],
    ticks: u64,
    lowest_inverse_mass: f64,
    highest_inverse_mass: f64,
    lowest_inverse_inertia: [f64; 3],
    highest_inverse_inertia: [f64; 3],
    largest_disturbance_estimate: f64,
}

impl EstimateWatch {
    pub(crate) fn new(s: &Scenario) -> Self {
        let VehicleModel::Quadrotor(q) = &s.fleet.model else {
            panic!("{}: not a quadrotor scenario", s.name);
        };
        let (mass_floor, inertia_floor, mass_ceiling, inertia_ceiling) = match &s.controller {
            ControllerSpec::C3(C3Gains { adaptation: a, .. })
            | ControllerSpec::C4(C3Gains { adaptation: a, .. }) => (
                1.0 / a.max_mass_kg,
                a.max_inertia_kg_m2.map(|j| 1.0 / j),
                a.min_mass_kg.map_or(10.0 / q.mass_kg, |m| 1.0 / m),
                a.min_inertia_kg_m2
                    .unwrap_or(q.inertia_kg_m2.map(|j| j / 10.0))
                    .map(|j| 1.0 / j),
            ),
            ControllerSpec::Ch3Quaternion(g) => {
                let a = &g.adaptation;
                (
                    0.1 / q.mass_kg,
                    q.inertia_kg_m2.map(|j| 0.1 / j),
                    1.0 / a.min_mass_kg,
                    a.min_inertia_kg_m2.map(|j| 1.0 / j),
                )
            }
            _ => panic!("{}: not an adaptive controller", s.name),
        };
        EstimateWatch {
            inverse_mass_floor: mass_floor,
            inverse_inertia_floor: inertia_floor,
            inverse_mass_ceiling: mass_ceiling,
            inverse_inertia_ceiling: inertia_ceiling,
            ticks: 0,
            lowest_inverse_mass: f64::INFINITY,
            highest_inverse_mass: 0.0,
            lowest_inverse_inertia: [f64::INFINITY; 3],
            highest_inverse_inertia: [0.0; 3],
            largest_disturbance_estimate: 0.0,
        }
    }

    pub(crate) fn report(&self, name: &str) {
        eprintln!(
            "{name}: 1/m̂ in [{:.3}, {:.3}] (allowed [{:.3}, {:.3}]), 1/Ĵ in [{:.1?}, {:.1?}] \
             (allowed [{:.1?}, {:.1?}]), largest |d̂| {:.2}",
            self.lowest_inverse_mass,
            self.highest_inverse_mass,
            self.inverse_mass_floor,
            self.inverse_mass_ceiling,
            self.lowest_inverse_inertia,
            self.highest_inverse_inertia,
            self.inverse_inertia_floor,
            self.inverse_inertia_ceiling,
            self.largest_disturbance_estimate
        );
    }
}

impl Progress for EstimateWatch {
    fn advance(&mut self, _: u64, _: u64) {}

    fn telemetry(&mut self, time_s: f64, t: &Telemetry) {
        self.ticks += 1;
        let id = t.id;
        let m = t.inverse_mass_estimate;
        assert!(
            m.is_finite() && m >= self.inverse_mass_floor && m <= self.inverse_mass_ceiling,
            "vehicle {id} at t = {time_s:.3} s: 1/m̂ = {m} outside [ς_m = {}, {}]",
            self.inverse_mass_floor,
            self.inverse_mass_ceiling
        );
        self.lowest_inverse_mass = self.lowest_inverse_mass.min(m);
        self.highest_inverse_mass = self.highest_inverse_mass.max(m);
        for k in 0..3 {
            let j = t.inverse_inertia_estimate[k];
            assert!(
                j.is_finite()
                    && j >= self.inverse_inertia_floor[k]
                    && j <= self.inverse_inertia_ceiling[k],
                "vehicle {id} at t = {time_s:.3} s: 1/Ĵ_{k} = {j} outside [{}, {}]",
                self.inverse_inertia_floor[k],
                self.inverse_inertia_ceiling[k]
            );
            self.lowest_inverse_inertia[k] = self.lowest_inverse_inertia[k].min(j);
            self.highest_inverse_inertia[k] = self.highest_inverse_inertia[k].max(j);
        }
        for d in t
            .velocity_disturbance_estimate
            .iter()
            .chain(&t.angular_disturbance_estimate)
        {
            assert!(
                d.is_finite() && d.abs() <= DISTURBANCE_ESTIMATE_BOUND,
                "vehicle {id} at t = {time_s:.3} s: disturbance estimate {d}"
            );
            self.largest_disturbance_estimate = self.largest_disturbance_estimate.max(d.abs());
        }
    }
}

pub(crate) fn assert_meets_claims_with_bounded_estimates(name: &str) {
    let s = scenario(name);
    let mut watch = EstimateWatch::new(&s);
    assert_meets_claims(&s, &mut watch);
    assert_eq!(watch.ticks, s.timing.ticks() * s.fleet.count as u64);
    watch.report(name);
}

#[test]
fn c3_sine_tracks_with_bounded_estimates_and_no_collision() {
    assert_meets_claims_with_bounded_estimates("c3-sine");
}

#[test]
fn c3_sine_rand_tracks_with_bounded_estimates_and_no_collision() {
    assert_meets_claims_with_bounded_estimates("c3-sine-rand");
}

/// Controller 1 (known nominal m and J, no disturbance model) on c3-sine's disturbed,
/// varying world, with the same gains, limits and filter.
fn with_controller_1(s: &Scenario) -> Scenario {
    let ControllerSpec::C3(g) = &s.controller else {
        panic!("not a Controller 3 scenario");
    };
    let mut c1 = s.clone();
    c1.controller = ControllerSpec::C1(C1Gains {
        k1: g.k1,
        k2: g.k2,
        attitude: g.attitude,
    });
    c1
}

#[test]
fn c3_beats_c1_on_the_disturbed_sine() {
    let s = scenario("c3-sine");
    let c3 = in_process::run(&s, &mut ());
    let c1 = in_process::run(&with_controller_1(&s), &mut ());
    let (e3, e1) = (c3.final_position_error_m.max, c1.final_position_error_m.max);
    let (h3, h1) = (
        c3.final_heading_error_rad.max,
        c1.final_heading_error_rad.max,
    );
    eprintln!("c3-sine: final error C3 {e3:.4} m / {h3:.4} rad, C1 {e1:.4} m / {h1:.4} rad");
    // Controller 1 has no integral action: the constant parts of d_v leave it a static
    // error of about |d_v|/(1 + k1 k2) ≈ 0.6 m, and of d_ω a heading offset.
    assert!(3.0 * e3 < e1, "C3 {e3} m is not well below C1 {e1} m");
    assert!(3.0 * h3 < h1, "C3 {h3} rad is not well below C1 {h1} rad");
}

/// A single vehicle of c3-sine in a constant world: mass and inertia 1.2 times nominal,
/// the constant parts of (4.114) as disturbances, starting in the air close to its
/// reference so that the thrust limits never act and the ground is never touched.
fn constant_world() -> Scenario {
    let mut s = scenario("c3-sine");
    s.fleet.count = 1;
    s.fleet.start = StartLayout::Positions {
        positions_m: vec![[0.4, 4.7, -2.6]],
    };
    let constant = |factor: f64| Variation {
        step_at_s: Some(0.0),
        step_factor: factor,
        ..Variation::default()
    };
    let truth = s.truth.as_ref().expect("c3-sine has a truth table");
    let mut constant_truth = Truth {
        mass: constant(1.2),
        inertia: constant(1.2),
        ..Truth::default()
    };
    for k in 0..3 {
        constant_truth.velocity_disturbance[k].offset = truth.velocity_disturbance[k].offset;
        constant_truth.angular_disturbance[k].offset = truth.angular_disturbance[k].offset;
    }
    s.truth = Some(constant_truth);
    assert!(matches!(s.reference.path, PathSpec::Axes { .. }));
    s
}

/// What [`lyapunov_run`] measured.
#[derive(Debug)]
struct LyapunovFigures {
    first: f64,
    last: f64,
    /// Largest |ΔV − ∫(−D + ρ) dt| over one control period (only its positive part over
    /// the periods whose update the projection cut).
    worst_residual: f64,
    projected_periods: u64,
    /// Periods in which V grew, and the largest growth, before and after `SETTLED_S`.
    increases: u64,
    largest_increase: f64,
    largest_increase_settled: f64,
    largest_coupling: f64,
    periods: u64,
}

/// After this time the transient of the run is over (for the report only).
const SETTLED_S: f64 = 2.0;

/// Runs [`constant_world`] at control period `period` with World and FormationC3 in a
/// loop of our own (the controller's internals are not in the telemetry) and measures V.
fn lyapunov_run(period: f64) -> LyapunovFigures {
    let mut s = constant_world();
    s.timing.control_period_s = period;
    s.timing.physics_step_s = period.min(1e-3);
    let VehicleModel::Quadrotor(params) = s.fleet.model else {
        unreachable!("c3-sine flies quadrotors")
    };
    let ControllerSpec::C3(gains) = &s.controller else {
        unreachable!("c3-sine runs Controller 3")
    };
    let truth = s.truth.as_ref().expect("constant_world has a truth");
    let true_parameters = TrueParameters {
        mass: params.mass_kg * 1.2,
        inertia: Vector3::from(params.inertia_kg_m2) * 1.2,
        velocity_disturbance: Vector3::from_fn(|k, _| truth.velocity_disturbance[k].offset),
        angular_disturbance: Vector3::from_fn(|k, _| truth.angular_disturbance[k].offset),
    };
    let mut world = World::new(&s);
    let sensing = Sensing {
        id: 0,
        radius_m: s.sensing.radius_m,
        velocity: true,
    };
    let mut controller = FormationC3::new(
        0,
        gains,
        &params,
        FormationReference::for_vehicle(&s, 0),
        Avoidance::for_vehicle(&s, 0),
        period,
    );
    let mut perception = Perception::with_capacity(1);
    let mut frame: Vec<VehicleState> = Vec::new();
    let mut previous: Option<(f64, f64)> = None; // (V, −D + ρ) of the last period
    let mut figures = LyapunovFigures {
        first: f64::NAN,
        last: f64::NAN,
        worst_residual: 0.0,
        projected_periods: 0,
        increases: 0,
        largest_increase: 0.0,
        largest_increase_settled: 0.0,
        largest_coupling: 0.0,
        periods: s.timing.ticks(),
    };
    let mut projected = false;
    for tick in 0..s.timing.ticks() {
        world.write_frame(&mut frame);
        sensing
            .perceive(&world.header(), &frame, &mut perception)
            .expect("the frame holds the vehicle");
        let command = controller.step(&perception).command;
        world.apply(&command).expect("a finite command");
        let step = controller.last_step().expect("stepped");
        let t = perception.time_s;
        assert!(!step.limited, "thrust limits active at t = {t}");
        assert!(frame[0].position[2] < -0.5, "near the ground at t = {t}");
        let v = step.lyapunov(&true_parameters);
        let rate = -step.dissipation(controller.setup()) + step.coupling;
        figures.largest_coupling = figures.largest_coupling.max(step.coupling.abs());
        if tick == 0 {
            figures.first = v;
        }
        if let Some((v_previous, rate_previous)) = previous {
            let increase = v - v_previous;
            let residual = increase - 0.5 * period * (rate + rate_previous);
            // Over a period whose update the projection cut, V may fall faster.
            figures.worst_residual =
                figures
                    .worst_residual
                    .max(if projected { residual } else { residual.abs() });
            if projected {
                figures.projected_periods += 1;
            }
            if increase > 0.0 {
                figures.increases += 1;
                figures.largest_increase = figures.largest_increase.max(increase);
                if t > SETTLED_S {
                    figures.largest_increase_settled =
                        figures.largest_increase_settled.max(increase);
                }
            }
        }
        previous = Some((v, rate));
        projected = step.projecting;
        figures.last = v;
        world.step();
    }
    figures
}

/// The thesis's V (module `formation_c3`: (4.89), (4.94), (4.103), (4.106) plus the
/// estimates' errors) along a closed-loop run on the full dynamics with constant
/// parameters, thrust limits inactive and the ground never touched.
///
/// The derivation gives V̇ = −D + ρ: D = k1‖Ω‖² + k2‖v_e‖² + k3‖Gᵀq_e‖² + k4‖ω_e‖² ≥ 0,
/// and ρ = v_eᵀ(F̂ − θ̂1 u), the coupling of the attitude error into the translation that
/// the thesis's "ideal case" (Q = Q_d) drops and the controller reports. Checked: over
/// every control period, |ΔV − ∫(−D + ρ) dt| ≤ 40·dt²·V(0) (trapezoidal integral), and
/// that this residual is integration error: it falls as dt² (to at most 0.35 of itself
/// when dt halves; a sign error in an update law would leave an O(dt) residual per
/// period). So V is non-increasing wherever ρ ≤ D; where the attitude lags (the first
/// second of the run), ρ > D and V does grow, which the report shows.
///
/// 40·dt²·V(0) is 3e-4 at dt = 2 ms; the measured residual was 1.4e-4, reached in the
/// first 0.1 s, where the discrete (zero-order-hold) control of a fast transient differs
/// most from the continuous law; after 2 s it is below 2e-7.
#[test]
fn c3_lyapunov_function_follows_its_derivative_with_constant_parameters() {
    let coarse = lyapunov_run(2e-3);
    let fine = lyapunov_run(1e-3);
    for (dt, f) in [(2e-3, &coarse), (1e-3, &fine)] {
        eprintln!(
            "dt = {dt} s: V {:.4} → {:.4}; |ΔV − ∫(−D + ρ)| ≤ {:.3e} per period; V grew in \
             {} of {} periods, by at most {:.3e} ({:.3e} after {SETTLED_S} s); |ρ| ≤ {:.3}",
            f.first,
            f.last,
            f.worst_residual,
            f.increases,
            f.periods,
            f.largest_increase,
            f.largest_increase_settled,
            f.largest_coupling
        );
        assert!(
            f.worst_residual <= 40.0 * dt * dt * f.first,
            "dt = {dt}: V departs from its derivative by {:.3e} in one period",
            f.worst_residual
        );
        assert!(f.last < f.first, "V did not fall: {} → {}", f.first, f.last);
    }
    assert!(
        fine.worst_residual <= 0.35 * coarse.worst_residual,
        "the residual does not fall as dt²: {:.3e} at 2 ms, {:.3e} at 1 ms",
        coarse.worst_residual,
        fine.worst_residual
    );
}

/// The largest one-period increase of the translational V, and V at the start and end,
/// of [`ideal_attitude_run`].
struct IdealFigures {
    first: f64,
    last: f64,
    largest_increase: f64,
}

/// The thesis's ideal case of (4.88): the attitude is where the extraction puts it, so
/// the thrust acts along F. The controller runs on [`constant_world`]'s translational
/// plant v̇ = g e3 − θ1 u + d_v (true θ1 and d_v, u held over the period and integrated
/// exactly), and perceives at each tick the attitude whose body z axis lies along that
/// tick's F: found by stepping a copy of the controller first (F does not depend on the
/// attitude), so the u it applies and adapts with is F/θ̂1.
fn ideal_attitude_run(period: f64) -> IdealFigures {
    let s = constant_world();
    let VehicleModel::Quadrotor(params) = s.fleet.model else {
        unreachable!("c3-sine flies quadrotors")
    };
    let ControllerSpec::C3(gains) = &s.controller else {
        unreachable!("c3-sine runs Controller 3")
    };
    let truth = s.truth.as_ref().expect("constant_world has a truth");
    let d_v = Vector3::from_fn(|k, _| truth.velocity_disturbance[k].offset);
    let true_parameters = TrueParameters {
        mass: params.mass_kg * 1.2,
        inertia: Vector3::from(params.inertia_kg_m2) * 1.2,
        velocity_disturbance: d_v,
        angular_disturbance: Vector3::from_fn(|k, _| truth.angular_disturbance[k].offset),
    };
    let mut controller = FormationC3::new(
        0,
        gains,
        &params,
        FormationReference::for_vehicle(&s, 0),
        Avoidance::for_vehicle(&s, 0),
        period,
    );
    let (mut position, mut velocity) = (Vector3::from(s.start_positions()[0]), Vector3::zeros());
    let mut perception = Perception::with_capacity(0);
    let ticks = (s.timing.duration_s / period).round() as u64;
    let mut figures = IdealFigures {
        first: f64::NAN,
        last: f64::NAN,
        largest_increase: f64::NEG_INFINITY,
    };
    for tick in 0..ticks {
        perception.tick = tick;
        perception.time_s = tick as f64 * period;
        perception.own.position = position;
        perception.own.velocity = Some(velocity);
        let force = Vector3::from(controller.clone().step(&perception).telemetry.force);
        perception.own.attitude = UnitQuaternion::rotation_between(&Vector3::z(), &force)
            .expect("F points up, never opposite to e3");
        let command = controller.step(&perception).command;
        let step = controller.last_step().expect("stepped");
        assert!(
            !step.limited,
            "thrust limits active at t = {}",
            perception.time_s
        );
        assert!(
            step.coupling.abs() < 1e-9,
            "ρ = {} in the ideal case",
            step.coupling
        );
        let v = step.translational_lyapunov(&true_parameters);
        if tick == 0 {
            figures.first = v;
        } else {
            figures.largest_increase = figures.largest_increase.max(v - figures.last);
        }
        figures.last = v;
        let u = command.thrust * (perception.own.attitude * Vector3::z());
        let a =
            Vector3::new(0.0, 0.0, swarm_schemas::GRAVITY_M_S2) - u / true_parameters.mass + d_v;
        position += period * velocity + 0.5 * period * period * a;
        velocity += period * a;
    }
    figures
}

/// In the ideal case the thesis assumes (Q = Q_d, so ρ = 0), the translational V of
/// Controller 3, with its corrected update laws and constant parameters, is
/// non-increasing along the run: over every control period it may rise by integration
/// error only (the control is held over each period while V̇ = −k1‖Ω‖² − k2‖v_e‖² is the
/// continuous law's), at most 5·dt²·V(0). Measured: it never rose at all (largest change
/// −3.5e-10 at 2 ms), and fell from 1.46 to 0.44; what remains is the estimates' error
/// energy, which Lemma 2.3 bounds but does not drive to zero.
#[test]
fn c3_translational_lyapunov_function_does_not_rise_in_the_ideal_case() {
    for dt in [2e-3, 1e-3] {
        let f = ideal_attitude_run(dt);
        eprintln!(
            "dt = {dt} s: V {:.4} → {:.4}; largest one-period change {:.3e}",
            f.first, f.last, f.largest_increase
        );
        assert!(
            f.largest_increase <= 5.0 * dt * dt * f.first,
            "dt = {dt}: V rose by {:.3e} in one period",
            f.largest_increase
        );
        assert!(
            f.last < 0.5 * f.first,
            "V did not fall: {} → {}",
            f.first,
            f.last
        );
    }
}

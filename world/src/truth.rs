//! The world truth of a scenario's `[truth]` table as a source of [`Perturbations`]:
//! disturbances d_v, d_ω built from signals with optional random phases (thesis (4.79),
//! (4.80)), piecewise-constant uniform noise (§3.2.3), and a mass and inertia that vary
//! by a relative amount or step (DESIGN.md on (4.114)).
//!
//! [`TruthModel::at`] is a pure function of (vehicle, t): the RK4 stages call it out of
//! order, and the supervisor evaluates its own copy of the model to log the truth next to
//! the agents' estimates. All randomness comes from ChaCha8 generators rooted in the
//! scenario seed, so equal seeds give equal worlds:
//! - the root key is `ChaCha8Rng::seed_from_u64(seed ^ TRUTH_DOMAIN)`;
//! - vehicle i's random phases are drawn from the root key's stream i, one U(0, 2π) per
//!   sine term, in the order d_v x, y, z then d_ω x, y, z, terms in file order;
//! - vehicle i's noise key is the first 32 bytes of the root key's stream 2³² + i, and
//!   the noise of hold period k is drawn from that key's stream k (counter-based: any
//!   period is computed directly, without replaying the ones before it).

use std::sync::Mutex;

use nalgebra::Vector3;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{Noise, Signal, Truth};

use crate::perturbation::{Perturbation, Perturbations};

/// Mixed into the scenario seed so the truth's generators never coincide with those other
/// parts of the run (link model, obstacles) root in the same seed.
const TRUTH_DOMAIN: u64 = 0x7472_7574_685f_7631; // "truth_v1"

/// Stream offset of the noise keys in the root generator, past any fleet's phase streams.
const NOISE_KEY_STREAMS: u64 = 1 << 32;

/// The world truth of one scenario, for every vehicle of its fleet.
#[derive(Debug)]
pub struct TruthModel {
    truth: Truth,
    /// Start of each of the six signals' phases within one vehicle's block.
    signal_starts: [usize; 6],
    /// Sine terms per vehicle (the length of one block of `phases`).
    terms: usize,
    /// Extra phase of every sine term, `terms` per vehicle, vehicle after vehicle; zeros
    /// without `random_phases`.
    phases: Vec<f64>,
    /// Per vehicle, the key of its noise generator and the last noise sample drawn.
    noise: Vec<NoiseSource>,
}

#[derive(Debug)]
struct NoiseSource {
    key: [u8; 32],
    /// The last (hold period, sample) drawn: RK4's four stages and every substep of a
    /// hold period share one draw, so each period is generated once, not per call.
    cached: Mutex<Option<(i64, NoiseSample)>>,
}

/// One draw of noise: d_v then d_ω components.
type NoiseSample = [f64; 6];

impl TruthModel {
    /// The truth of `scenario` (validated); without a `[truth]` table, the nominal world.
    pub fn new(scenario: &Scenario) -> TruthModel {
        let truth = scenario.truth.clone().unwrap_or_default();
        TruthModel::from_truth(truth, scenario.seed, scenario.fleet.count)
    }

    /// The truth `truth` for a fleet of `vehicles`, with randomness rooted in `seed`.
    pub fn from_truth(truth: Truth, seed: u64, vehicles: usize) -> TruthModel {
        let mut signal_starts = [0; 6];
        let mut terms = 0;
        for (start, signal) in signal_starts.iter_mut().zip(signals(&truth)) {
            *start = terms;
            terms += signal.sines.len();
        }
        let root = ChaCha8Rng::seed_from_u64(seed ^ TRUTH_DOMAIN);
        let mut phases = vec![0.0; terms * vehicles];
        if truth.random_phases {
            for (vehicle, block) in phases.chunks_exact_mut(terms.max(1)).enumerate() {
                let mut rng = root.clone();
                rng.set_stream(vehicle as u64);
                for phase in block {
                    *phase = rng.random_range(0.0..std::f64::consts::TAU);
                }
            }
        }
        let noise = (0..vehicles)
            .map(|vehicle| {
                let mut rng = root.clone();
                rng.set_stream(NOISE_KEY_STREAMS + vehicle as u64);
                let mut key = [0; 32];
                rng.fill_bytes(&mut key);
                NoiseSource {
                    key,
                    cached: Mutex::new(None),
                }
            })
            .collect();
        TruthModel {
            truth,
            signal_starts,
            terms,
            phases,
            noise,
        }
    }

    /// The scenario's `[truth]` table this model evaluates.
    pub fn truth(&self) -> &Truth {
        &self.truth
    }

    /// The extra phases of vehicle `vehicle`'s sine terms (all zero without
    /// `random_phases`), in the order the module doc gives.
    pub fn phases(&self, vehicle: usize) -> &[f64] {
        &self.phases[vehicle * self.terms..(vehicle + 1) * self.terms]
    }

    /// The noise of `vehicle` at `t`: zero without a `noise` table.
    fn noise_at(&self, vehicle: usize, t: f64) -> NoiseSample {
        let Some(noise) = &self.truth.noise else {
            return [0.0; 6];
        };
        // The small offset puts a t computed as k·period (up to rounding) into period k.
        let period = (t / noise.period_s + 1e-9).floor() as i64;
        let source = &self.noise[vehicle];
        let mut cached = source.cached.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((k, sample)) = *cached
            && k == period
        {
            return sample;
        }
        let sample = draw_noise(&source.key, period, noise);
        *cached = Some((period, sample));
        sample
    }
}

/// The six signals in phase order: d_v x, y, z, then d_ω x, y, z.
fn signals(truth: &Truth) -> impl Iterator<Item = &Signal> {
    truth
        .velocity_disturbance
        .iter()
        .chain(&truth.angular_disturbance)
}

/// The noise of hold period `period` from the vehicle's noise key: U(−a, a) per component.
fn draw_noise(key: &[u8; 32], period: i64, noise: &Noise) -> NoiseSample {
    let mut rng = ChaCha8Rng::from_seed(*key);
    rng.set_stream(period as u64);
    let mut sample = [0.0; 6];
    let amplitudes = noise.velocity.iter().chain(&noise.angular);
    for (value, amplitude) in sample.iter_mut().zip(amplitudes) {
        let unit: f64 = rng.random();
        *value = amplitude * (2.0 * unit - 1.0);
    }
    sample
}

impl Perturbations for TruthModel {
    /// The truth of `vehicle` at `t`: d_v, d_ω as Thesis (4.79), (4.80) build them, with
    /// noise, and the mass and inertia scales. Panics for a vehicle outside the fleet.
    fn at(&self, vehicle: usize, t: f64) -> Perturbation {
        let phases = self.phases(vehicle);
        let noise = self.noise_at(vehicle, t);
        let mut values = [0.0; 6];
        for (axis, signal) in signals(&self.truth).enumerate() {
            let start = self.signal_starts[axis];
            let own = &phases[start..start + signal.sines.len()];
            values[axis] = signal.value_with_phases(t, own) + noise[axis];
        }
        Perturbation {
            mass_scale: self.truth.mass.scale(t),
            inertia_scale: Vector3::repeat(self.truth.inertia.scale(t)),
            d_v: Vector3::new(values[0], values[1], values[2]),
            d_omega: Vector3::new(values[3], values[4], values[5]),
        }
    }
}

#[cfg(test)]
mod tests {
    use swarm_schemas::scenario::{Sine, Variation};

    use super::*;

    fn sine(offset: f64, amplitude: f64, frequency_rad_s: f64) -> Signal {
        Signal {
            offset,
            rate: 0.0,
            sines: vec![Sine {
                amplitude,
                frequency_rad_s,
                phase_rad: 0.0,
            }],
        }
    }

    /// The disturbances of (4.79)/(4.80), with noise and a varying mass on top.
    fn truth(random_phases: bool) -> Truth {
        Truth {
            velocity_disturbance: [
                sine(0.5, 0.2, 0.5),
                sine(1.0, 0.2, 1.0),
                sine(1.5, 0.2, 1.5),
            ],
            angular_disturbance: [sine(0.1, 0.2, 0.25), sine(0.3, 0.2, 0.5), Signal::default()],
            random_phases,
            noise: Some(Noise {
                velocity: [0.1, 0.2, 0.3],
                angular: [0.0, 0.0, 0.05],
                period_s: 0.01,
            }),
            mass: Variation {
                relative_amplitude: 0.3,
                frequency_rad_s: 0.25,
                ..Variation::default()
            },
            inertia: Variation {
                step_at_s: Some(10.0),
                step_factor: 2.0,
                ..Variation::default()
            },
        }
    }

    fn samples(model: &TruthModel, vehicle: usize) -> Vec<Perturbation> {
        (0..500)
            .map(|k| model.at(vehicle, k as f64 * 0.0137))
            .collect()
    }

    #[test]
    fn same_seed_gives_the_same_truth_and_another_seed_another() {
        let a = TruthModel::from_truth(truth(true), 7, 3);
        let b = TruthModel::from_truth(truth(true), 7, 3);
        let c = TruthModel::from_truth(truth(true), 8, 3);
        assert_eq!(samples(&a, 2), samples(&b, 2));
        assert_ne!(samples(&a, 2), samples(&c, 2));
        assert_ne!(samples(&a, 0), samples(&a, 1), "vehicles differ");
    }

    #[test]
    fn truth_is_a_pure_function_of_time() {
        let model = TruthModel::from_truth(truth(true), 3, 2);
        let times = [5.003, 0.5, 12.0, 5.003, 0.5, 0.504, 12.0, 5.003];
        let first: Vec<_> = times.iter().map(|&t| model.at(1, t)).collect();
        let fresh = TruthModel::from_truth(truth(true), 3, 2);
        for (t, expected) in times.iter().zip(&first).rev() {
            assert_eq!(fresh.at(1, *t), *expected, "t = {t}");
            assert_eq!(model.at(1, *t), *expected, "t = {t}");
        }
    }

    #[test]
    fn noise_is_held_over_its_period_and_bounded() {
        let model = TruthModel::from_truth(truth(false), 3, 1);
        let clean = TruthModel::from_truth(
            Truth {
                noise: None,
                ..truth(false)
            },
            3,
            1,
        );
        let noise = |t: f64| model.at(0, t).d_v - clean.at(0, t).d_v;
        assert!(
            (noise(0.0301) - noise(0.0399)).norm() < 1e-12,
            "held within a period"
        );
        let draws: Vec<_> = (0..2000).map(|k| noise(k as f64 * 0.01 + 0.005)).collect();
        for d in &draws {
            assert!(
                d.x.abs() <= 0.1 && d.y.abs() <= 0.2 && d.z.abs() <= 0.3,
                "{d}"
            );
        }
        let mean = draws.iter().sum::<Vector3<f64>>() / draws.len() as f64;
        assert!(mean.norm() < 0.02, "zero-mean noise, got {mean}");
        assert!(
            draws.windows(2).all(|w| w[0] != w[1]),
            "a new draw per period"
        );
    }

    #[test]
    fn without_random_phases_the_signals_are_the_file_ones() {
        let model = TruthModel::from_truth(
            Truth {
                noise: None,
                ..truth(false)
            },
            3,
            2,
        );
        let p = model.at(1, 2.0);
        assert_eq!(p.d_v.x, 0.5 + 0.2 * 1.0f64.sin());
        assert_eq!(p.d_omega.y, 0.3 + 0.2 * 1.0f64.sin());
        assert_eq!(p.d_omega.z, 0.0);
        assert!(model.phases(1).iter().all(|&phase| phase == 0.0));
    }

    #[test]
    fn random_phases_are_uniform_per_vehicle_and_term() {
        let model = TruthModel::from_truth(truth(true), 11, 200);
        let all: Vec<f64> = (0..200).flat_map(|v| model.phases(v).to_vec()).collect();
        assert_eq!(all.len(), 200 * 5);
        assert!(all.iter().all(|p| (0.0..std::f64::consts::TAU).contains(p)));
        let mean = all.iter().sum::<f64>() / all.len() as f64;
        assert!((mean - std::f64::consts::PI).abs() < 0.2, "mean {mean}");
    }

    #[test]
    fn mass_stays_positive_and_inertia_steps_at_its_time() {
        let model = TruthModel::from_truth(truth(true), 1, 1);
        for k in 0..10_000 {
            let p = model.at(0, k as f64 * 0.01);
            assert!(p.mass_scale >= 0.7 - 1e-12 && p.mass_scale <= 1.3 + 1e-12);
        }
        assert_eq!(model.at(0, 9.999).inertia_scale, Vector3::repeat(1.0));
        assert_eq!(model.at(0, 10.0).inertia_scale, Vector3::repeat(2.0));
    }

    /// `World::new` integrates the scenario's truth: under hover thrust a constant
    /// d_v = 0.3 m/s² along x gives x = ½·0.3·t².
    #[test]
    fn world_new_applies_the_scenario_truth() {
        use swarm_schemas::scenario::StartLayout;
        use swarm_schemas::wire::Command;

        let text = include_str!("../../scenarios/c1-goal.toml");
        let mut scenario = Scenario::parse(text, "c1-goal.toml").unwrap();
        scenario.fleet.count = 1;
        scenario.fleet.start = StartLayout::Positions {
            positions_m: vec![[0.0, 0.0, -5.0]],
        };
        let mut truth = Truth::default();
        truth.velocity_disturbance[0].offset = 0.3;
        scenario.truth = Some(truth);
        let mut world = crate::World::new(&scenario);
        let hover = Command::thrust_torque(0, 0, 0.35 * crate::GRAVITY_M_S2, [0.0; 3]);
        world.apply(&hover).unwrap();
        for _ in 0..1000 {
            world.step();
        }
        let t = world.time_s();
        let x = world.frame().next().unwrap().position[0];
        assert!((x - 0.15 * t * t).abs() < 1e-9, "x = {x} at t = {t}");
    }

    #[test]
    fn scenario_without_truth_is_the_nominal_world() {
        let text = include_str!("../../scenarios/c1-goal.toml");
        let scenario = Scenario::parse(text, "c1-goal.toml").unwrap();
        let model = TruthModel::new(&scenario);
        assert_eq!(model.at(11, 3.0), Perturbation::default());
    }
}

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
mod tests;

//! `[reference]`: the virtual structure's path p_0d, heading ψ_d and offsets L_i (thesis
//! (4.36)); for leader–follower groups the leaders' offsets, with the followers' in
//! module `leader_follower`.

use serde::{Deserialize, Serialize};

use super::fleet::{is_zero, jitter, scatter};
use super::{FollowerReference, FormationMotion, Signal};

/// The virtual structure: a path for its base point p_0d, a heading ψ_d and the offsets
/// L_i of each vehicle, so that vehicle i tracks p_di = p_0d + L_i (thesis (4.36)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    pub path: PathSpec,
    /// ψ_d(t) in radians: offset and amplitudes in [-10, 10] rad, rate in [-10, 10] rad/s,
    /// frequencies in [0, 100] rad/s, phases in [-10, 10] rad.
    #[serde(default)]
    pub heading: Signal,
    /// L_i of every vehicle; with `fleet.groups`, L⁰_g of the leader of group g (one
    /// offset per group, counted over the groups).
    pub formation: FormationSpec,
    /// Rotation and scaling of `formation` in time; fixed if absent.
    #[serde(default)]
    pub motion: FormationMotion,
    /// The followers' offsets from their leader; required with `fleet.groups`.
    #[serde(default)]
    pub followers: Option<FollowerReference>,
}

/// The path of the formation's base point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathSpec {
    /// A fixed point, m (NED): each component in [-10 000, 10 000].
    Goal { point_m: [f64; 3] },
    /// `[cx + r sin(ωt + φ), cy + r cos(ωt + φ), cz − c·t]`: a circle for c = 0, a helix
    /// climbing at c m/s otherwise (climbing is towards negative z).
    Helix {
        /// m (NED): each component in [-10 000, 10 000].
        centre_m: [f64; 3],
        /// r, m: in [0, 1000].
        radius_m: f64,
        /// ω, rad/s: in [-10, 10].
        angular_rate_rad_s: f64,
        /// φ, rad: in [-10, 10]. Default 0.
        #[serde(default)]
        phase_rad: f64,
        /// c, m/s: in [-20, 20]. Default 0.
        #[serde(default)]
        climb_rate_m_s: f64,
    },
    /// Each coordinate its own signal, m: offset in [-10 000, 10 000] m, rate in
    /// [-50, 50] m/s, amplitudes in [-1000, 1000] m, frequencies in [0, 100] rad/s, phases
    /// in [-10, 10] rad.
    Axes { x: Signal, y: Signal, z: Signal },
}

/// The offsets L_i of the vehicles from the base point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FormationSpec {
    /// `L_i = [a sin(2π(i−1)/N), b cos(2π(i−1)/N), 0]` (thesis (4.36), i counted from 1);
    /// a and b in [-1000, 1000] m; each offset moved by a draw uniform in the disc of
    /// radius `jitter_m` (m, in [0, 100], default 0) from the seed, as a `ring` start.
    Ellipse {
        semi_x_m: f64,
        semi_y_m: f64,
        #[serde(default, skip_serializing_if = "is_zero")]
        jitter_m: f64,
    },
    /// One offset per vehicle, m: each component in [-1000, 1000].
    Offsets { offsets_m: Vec<[f64; 3]> },
    /// Offsets drawn at random, uniformly in a horizontal rectangle centred on the base
    /// point, each at least `min_spacing_m` from every earlier one (random sequential
    /// placement, as random starts), in vehicle order, from the scenario's seed with a key
    /// of their own: the same seed gives the same formation, and the starts and the
    /// formation are independent draws.
    Random {
        /// The rectangle's extent north and east, m: each in [0, 2000] (offsets within
        /// ±1000 m).
        area_m: [f64; 2],
        /// The least horizontal distance between two offsets, m: in [0.01, 100], above
        /// the safety radius, and small enough for the formation to fit the area.
        min_spacing_m: f64,
        /// Every offset also at least `min_spacing_m` from the base point itself: for
        /// followers, whose leader is there. Default false.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        clear_of_base: bool,
    },
}

/// Random formations are drawn with this key mixed into their seed, so they never share
/// a stream with the random starts or another use of the seed.
const RANDOM_FORMATION_DOMAIN: u64 = 0x464F_524D_4154_0001;

impl FormationSpec {
    /// Offset of vehicle `index` (counted from 0) in a fleet of `count`, `seed` the
    /// draw's (random formations; [`Scenario::seed`](super::Scenario) for
    /// `reference.formation`). A random formation must be one that validation placed.
    pub fn offset(&self, index: usize, count: usize, seed: u64) -> [f64; 3] {
        match self {
            FormationSpec::Ellipse {
                semi_x_m,
                semi_y_m,
                jitter_m,
            } => {
                let angle = index as f64 * std::f64::consts::TAU / count as f64;
                let [dx, dy] = jitter(*jitter_m, index, seed ^ RANDOM_FORMATION_DOMAIN);
                [
                    semi_x_m * angle.sin() + dx,
                    semi_y_m * angle.cos() + dy,
                    0.0,
                ]
            }
            FormationSpec::Offsets { offsets_m } => offsets_m[index],
            FormationSpec::Random { .. } => self
                .random_offsets(index + 1, seed)
                .get(index)
                .copied()
                .expect("validation: the random formation fits"),
        }
    }

    /// Up to `count` offsets of a random formation, fewer where the placement found no
    /// room; empty for the other kinds. The first k of `count` are the k drawn alone.
    pub fn random_offsets(&self, count: usize, seed: u64) -> Vec<[f64; 3]> {
        match self {
            FormationSpec::Random {
                area_m,
                min_spacing_m,
                clear_of_base,
            } => {
                let corner = [-0.5 * area_m[0], -0.5 * area_m[1], 0.0];
                let base: &[[f64; 3]] = if *clear_of_base { &[[0.0; 3]] } else { &[] };
                let stream = seed ^ RANDOM_FORMATION_DOMAIN;
                scatter(area_m, &corner, *min_spacing_m, count, base, stream)
            }
            FormationSpec::Ellipse { .. } | FormationSpec::Offsets { .. } => Vec::new(),
        }
    }
}

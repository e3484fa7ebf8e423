//! `[fleet]`: how many vehicles, the dynamics they obey (quadrotor (2.9) with the rotor
//! model (2.11), or point mass (4.164)) and where they start.

use serde::{Deserialize, Serialize};

use super::obstacle::SplitMix64;
use super::{Group, Onboard};

/// The vehicles: how many, what they are, where they start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fleet {
    /// How many vehicles: 1 to 1000.
    pub count: usize,
    pub model: VehicleModel,
    pub start: StartLayout,
    /// Leader–follower groups of thesis §4.6 (Assumption 4.6); empty for a virtual
    /// structure. When present every vehicle belongs to exactly one group, and
    /// `reference.followers` gives the followers' offsets (module `leader_follower`).
    #[serde(default)]
    pub groups: Vec<Group>,
}

/// The dynamics every vehicle of the fleet obeys.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleModel {
    /// Underactuated quadrotor, thesis (2.9).
    Quadrotor(QuadrotorParams),
    /// Double integrator, thesis (4.164).
    PointMass(PointMassParams),
}

/// Rigid-body and rotor parameters of a quadrotor, thesis (2.9) and (2.11).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadrotorParams {
    /// m, kg: in [0.01, 100].
    pub mass_kg: f64,
    /// Principal moments [Ix, Iy, Iz], kg m²: each in [1e-6, 100].
    pub inertia_kg_m2: [f64; 3],
    /// Centre to rotor axis, l, m: in [0.01, 5].
    pub arm_length_m: f64,
    /// Kt in T = Kt G², N s²: in [1e-10, 0.01].
    pub thrust_coefficient: f64,
    /// Kd in the yaw torque of (2.11), N m s²: in [1e-12, 0.001].
    pub drag_coefficient: f64,
    /// Rotor speed limits and motor lag; without it T and τ are applied exactly.
    #[serde(default)]
    pub rotor: Option<RotorParams>,
    /// `[fleet.model.onboard]`: the onboard loops that fly setpoint commands; absent,
    /// their defaults.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub onboard: Option<Onboard>,
}

impl QuadrotorParams {
    /// The onboard loops' gains and limits: the scenario's, or the defaults.
    pub fn onboard(&self) -> Onboard {
        self.onboard.unwrap_or_default()
    }
}

/// Motor model of (2.11): speed limits and a first-order lag.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorParams {
    /// Slowest rotor speed, rad/s: in [0, 1e5] and below `max_speed_rad_s`. Default 0.
    #[serde(default)]
    pub min_speed_rad_s: f64,
    /// Fastest rotor speed, rad/s: in [0, 1e5], fast enough for four rotors to lift the
    /// vehicle.
    pub max_speed_rad_s: f64,
    /// Time constant of each motor's speed response, s: in [0, 1]; 0 means
    /// instantaneous.
    #[serde(default)]
    pub time_constant_s: f64,
}

/// A point-mass vehicle, thesis (4.164).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassParams {
    /// m, kg: in [0.01, 100].
    pub mass_kg: f64,
}

/// Initial positions. Vehicles start at rest, level, heading north.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum StartLayout {
    /// Row-major grid in the horizontal plane: vehicle i sits at
    /// `origin + [(i mod columns)·spacing, (i div columns)·spacing, 0]`.
    Grid {
        /// 1 to 1000.
        rows: usize,
        /// 1 to 1000.
        columns: usize,
        /// m: in [0.01, 100].
        spacing_m: f64,
        /// m (NED): each component in [-10 000, 10 000]. Default the origin.
        #[serde(default)]
        origin_m: [f64; 3],
    },
    /// One position per vehicle, in vehicle order, m (NED): each component in
    /// [-10 000, 10 000].
    Positions { positions_m: Vec<[f64; 3]> },
    /// Drawn at random, uniformly in a horizontal rectangle, each start at least
    /// `min_spacing_m` from every earlier one (random sequential placement), from the
    /// scenario's seed: the same seed gives the same starts.
    Random {
        /// The rectangle's extent north and east of `origin_m`, m: each in [0, 10 000].
        area_m: [f64; 2],
        /// The rectangle's corner (NED), m: each component in [-10 000, 10 000]. Default
        /// the origin.
        #[serde(default)]
        origin_m: [f64; 3],
        /// The least distance between two starts, m: in [0.01, 100], above the safety
        /// radius, and small enough for the fleet to fit the area.
        min_spacing_m: f64,
    },
    /// Vehicle i of N on a horizontal circle, at `centre_m + r [sin(2πi/N), cos(2πi/N), 0]`
    /// (the angles of an `ellipse` formation), each moved by a draw uniform in the disc of
    /// radius `jitter_m` from the scenario's seed. With an `ellipse` formation of
    /// semi-axes −r about the ring's centre (the reference's base point there) every
    /// vehicle flies to the far side: the antipodal swap, a different one per seed when
    /// either jitter is above 0.
    Ring {
        /// m (NED): each component in [-10 000, 10 000].
        centre_m: [f64; 3],
        /// r, m: in [0.01, 1000].
        radius_m: f64,
        /// m: in [0, 100]. Default 0 (no draw).
        #[serde(default, skip_serializing_if = "is_zero")]
        jitter_m: f64,
    },
}

/// Random starts are drawn with this key mixed into the scenario's seed, so they never
/// share a stream with another use of the seed.
pub(super) const RANDOM_START_DOMAIN: u64 = 0x5354_4152_5453_0001;

/// Draws per vehicle before random placement gives up: far more than a layout that fits
/// comfortably needs, few enough that one that does not fit is refused at once.
const RANDOM_START_DRAWS: usize = 1000;

impl StartLayout {
    /// The start of each of `count` vehicles, in vehicle order, with `seed` the
    /// scenario's (random layouts); `None` if the layout places fewer (a grid or list too
    /// short, random starts that do not fit).
    pub fn positions(&self, count: usize, seed: u64) -> Option<Vec<[f64; 3]>> {
        match self {
            StartLayout::Grid {
                rows,
                columns,
                spacing_m,
                origin_m,
            } => (count <= rows.saturating_mul(*columns)).then(|| {
                (0..count)
                    .map(|index| {
                        let (row, col) = (index / columns, index % columns);
                        [
                            origin_m[0] + col as f64 * spacing_m,
                            origin_m[1] + row as f64 * spacing_m,
                            origin_m[2],
                        ]
                    })
                    .collect()
            }),
            StartLayout::Positions { positions_m } => positions_m.get(..count).map(<[_]>::to_vec),
            StartLayout::Random {
                area_m,
                origin_m,
                min_spacing_m,
            } => {
                let placed = random_starts(area_m, origin_m, *min_spacing_m, count, seed);
                (placed.len() == count).then_some(placed)
            }
            StartLayout::Ring {
                centre_m,
                radius_m,
                jitter_m,
            } => Some(
                (0..count)
                    .map(|i| {
                        let angle = i as f64 * std::f64::consts::TAU / count as f64;
                        let [dx, dy] = jitter(*jitter_m, i, seed ^ RANDOM_START_DOMAIN);
                        [
                            centre_m[0] + radius_m * angle.sin() + dx,
                            centre_m[1] + radius_m * angle.cos() + dy,
                            centre_m[2],
                        ]
                    })
                    .collect(),
            ),
        }
    }
}

impl StartLayout {
    /// How many vehicles a grid or a list places; `None` for random starts, which place
    /// as many as fit, and a ring, which places any number.
    pub(super) fn capacity(&self) -> Option<usize> {
        match self {
            StartLayout::Grid { rows, columns, .. } => Some(rows.saturating_mul(*columns)),
            StartLayout::Positions { positions_m } => Some(positions_m.len()),
            StartLayout::Random { .. } | StartLayout::Ring { .. } => None,
        }
    }
}

/// Up to `count` starts drawn uniformly in the rectangle `area_m` from `origin_m`, each
/// at least `spacing` from the earlier ones, [`RANDOM_START_DRAWS`] draws per start; fewer
/// when one finds no room.
pub(super) fn random_starts(
    area_m: &[f64; 2],
    origin_m: &[f64; 3],
    spacing: f64,
    count: usize,
    seed: u64,
) -> Vec<[f64; 3]> {
    scatter(
        area_m,
        origin_m,
        spacing,
        count,
        &[],
        seed ^ RANDOM_START_DOMAIN,
    )
}

/// Whether a default-zero field is at its default (left out when written).
pub(super) fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Vehicle `index`'s draw uniform in the disc of radius `radius` (m) from the stream
/// `stream`: the stream's draws 2·index and 2·index + 1, so each index has its own
/// whatever the fleet's size; [0, 0] for radius 0.
pub(super) fn jitter(radius: f64, index: usize, stream: u64) -> [f64; 2] {
    if radius == 0.0 {
        return [0.0, 0.0];
    }
    // SplitMix64 advances its state by a constant: skipping 2·index draws is one product.
    let skip = (2 * index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let mut rng = SplitMix64(stream.wrapping_add(skip));
    let (r, angle) = (
        radius * rng.unit().sqrt(),
        std::f64::consts::TAU * rng.unit(),
    );
    [r * angle.cos(), r * angle.sin()]
}

/// Random sequential placement from the stream `stream`: up to `count` points drawn
/// uniformly in the rectangle `area_m` from `origin_m` (at its altitude), each at least
/// `spacing` horizontally from the earlier ones and from the `reserved` points (which
/// are not returned), [`RANDOM_START_DRAWS`] draws per point; fewer when one finds no
/// room.
pub(super) fn scatter(
    area_m: &[f64; 2],
    origin_m: &[f64; 3],
    spacing: f64,
    count: usize,
    reserved: &[[f64; 3]],
    stream: u64,
) -> Vec<[f64; 3]> {
    let mut rng = SplitMix64(stream);
    let mut placed: Vec<[f64; 3]> = Vec::with_capacity(reserved.len() + count);
    placed.extend_from_slice(reserved);
    for _ in 0..count {
        let found = (0..RANDOM_START_DRAWS).find_map(|_| {
            let p = [
                origin_m[0] + area_m[0] * rng.unit(),
                origin_m[1] + area_m[1] * rng.unit(),
                origin_m[2],
            ];
            placed
                .iter()
                .all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= spacing)
                .then_some(p)
        });
        match found {
            Some(p) => placed.push(p),
            None => break,
        }
    }
    placed.split_off(reserved.len())
}

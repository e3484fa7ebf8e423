//! `[fleet]`: how many vehicles, the dynamics they obey (quadrotor (2.9) with the rotor
//! model (2.11), or point mass (4.164)) and where they start.

use serde::{Deserialize, Serialize};

use super::Group;

/// The vehicles: how many, what they are, where they start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fleet {
    /// How many vehicles: 1 to 256.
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
        /// 1 to 256.
        rows: usize,
        /// 1 to 256.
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
}

impl StartLayout {
    /// Start position of vehicle `index`; `None` past the layout's end.
    pub fn position(&self, index: usize) -> Option<[f64; 3]> {
        match self {
            StartLayout::Grid {
                rows,
                columns,
                spacing_m,
                origin_m,
            } => (index < rows.saturating_mul(*columns)).then(|| {
                let (row, col) = (index / columns, index % columns);
                [
                    origin_m[0] + col as f64 * spacing_m,
                    origin_m[1] + row as f64 * spacing_m,
                    origin_m[2],
                ]
            }),
            StartLayout::Positions { positions_m } => positions_m.get(index).copied(),
        }
    }

    /// How many vehicles the layout places.
    pub(super) fn capacity(&self) -> usize {
        match self {
            StartLayout::Grid { rows, columns, .. } => rows.saturating_mul(*columns),
            StartLayout::Positions { positions_m } => positions_m.len(),
        }
    }
}

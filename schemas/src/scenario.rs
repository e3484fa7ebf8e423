//! The scenario file: what a user writes to describe one experiment, and the checks that
//! turn a typo or an impossible value into a message naming the file, line and column.
//!
//! Units are SI and every length is in metres; the earth frame is NED (z down), so an
//! altitude h is written z = -h.

mod leader_follower;
mod locate;
mod obstacle;
mod validate;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use leader_follower::{FollowerReference, FormationMotion, Group};
pub use obstacle::{Cylinder, ObstacleSpec};

/// A complete experiment: vehicles, reference, controller, safety radii and timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short identifier, e.g. `c1-goal`.
    pub name: String,
    /// One or two sentences for humans.
    #[serde(default)]
    pub description: String,
    /// Root of every random generator of the run (world truth, link model); with the same
    /// seed a lockstep run repeats bit for bit.
    #[serde(default)]
    pub seed: u64,
    pub timing: Timing,
    pub fleet: Fleet,
    pub reference: Reference,
    pub controller: ControllerSpec,
    pub avoidance: Avoidance,
    pub sensing: Sensing,
    /// What the run is expected to achieve; the test suite checks these.
    pub expect: Expect,
    /// How the world departs from the nominal model: disturbances, noise, varying mass
    /// and inertia. World truth only: no agent reads it. Absent means the nominal world.
    #[serde(default)]
    pub truth: Option<Truth>,
    /// Vertical cylinders standing on the ground (thesis §4.6.3 cases 6–7); none if
    /// absent. `Scenario::cylinders` expands them.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

/// Durations and rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Simulated time to run.
    pub duration_s: f64,
    /// RK4 step of the world; at most 1 ms.
    pub physics_step_s: f64,
    /// Period of every agent's controller; a whole multiple of `physics_step_s`.
    pub control_period_s: f64,
}

impl Timing {
    /// Physics steps per control period.
    pub fn substeps(&self) -> u32 {
        (self.control_period_s / self.physics_step_s).round() as u32
    }

    /// Control ticks in the whole run.
    pub fn ticks(&self) -> u64 {
        (self.duration_s / self.control_period_s).round() as u64
    }
}

/// The vehicles: how many, what they are, where they start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fleet {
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
    pub mass_kg: f64,
    /// Principal moments [Ix, Iy, Iz].
    pub inertia_kg_m2: [f64; 3],
    /// Centre to rotor axis, l.
    pub arm_length_m: f64,
    /// Kt in T = Kt G² (N s²).
    pub thrust_coefficient: f64,
    /// Kd in the yaw torque of (2.11) (N m s²).
    pub drag_coefficient: f64,
    /// Rotor speed limits and motor lag; without it T and τ are applied exactly.
    #[serde(default)]
    pub rotor: Option<RotorParams>,
}

/// Motor model of (2.11): speed limits and a first-order lag.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorParams {
    #[serde(default)]
    pub min_speed_rad_s: f64,
    pub max_speed_rad_s: f64,
    /// Time constant of each motor's speed response; 0 means instantaneous.
    #[serde(default)]
    pub time_constant_s: f64,
}

/// A point-mass vehicle, thesis (4.164).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassParams {
    pub mass_kg: f64,
}

/// Initial positions. Vehicles start at rest, level, heading north.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum StartLayout {
    /// Row-major grid in the horizontal plane: vehicle i sits at
    /// `origin + [(i mod columns)·spacing, (i div columns)·spacing, 0]`.
    Grid {
        rows: usize,
        columns: usize,
        spacing_m: f64,
        #[serde(default)]
        origin_m: [f64; 3],
    },
    /// One position per vehicle, in vehicle order.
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
            } => (index < rows * columns).then(|| {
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

    fn capacity(&self) -> usize {
        match self {
            StartLayout::Grid { rows, columns, .. } => rows * columns,
            StartLayout::Positions { positions_m } => positions_m.len(),
        }
    }
}

/// The virtual structure: a path for its base point p_0d, a heading ψ_d and the offsets
/// L_i of each vehicle, so that vehicle i tracks p_di = p_0d + L_i (thesis (4.36)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    pub path: PathSpec,
    /// ψ_d(t) in radians.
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
    /// A fixed point.
    Goal { point_m: [f64; 3] },
    /// `[cx + r sin(ωt + φ), cy + r cos(ωt + φ), cz − c·t]`: a circle for c = 0, a helix
    /// climbing at c m/s otherwise (climbing is towards negative z).
    Helix {
        centre_m: [f64; 3],
        radius_m: f64,
        angular_rate_rad_s: f64,
        #[serde(default)]
        phase_rad: f64,
        #[serde(default)]
        climb_rate_m_s: f64,
    },
    /// Each coordinate its own signal.
    Axes { x: Signal, y: Signal, z: Signal },
}

/// A scalar signal `offset + rate·t + Σ amplitude·sin(frequency·t + phase)`, which covers
/// every reference of the thesis and has exact derivatives of every order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Signal {
    #[serde(default)]
    pub offset: f64,
    #[serde(default)]
    pub rate: f64,
    #[serde(default)]
    pub sines: Vec<Sine>,
}

/// One term `amplitude·sin(frequency_rad_s·t + phase_rad)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    pub amplitude: f64,
    pub frequency_rad_s: f64,
    #[serde(default)]
    pub phase_rad: f64,
}

/// The offsets L_i of the vehicles from the base point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FormationSpec {
    /// `L_i = [a sin(2π(i−1)/N), b cos(2π(i−1)/N), 0]` (thesis (4.36), i counted from 1).
    Ellipse { semi_x_m: f64, semi_y_m: f64 },
    /// One offset per vehicle.
    Offsets { offsets_m: Vec<[f64; 3]> },
}

impl FormationSpec {
    /// Offset of vehicle `index` (counted from 0) in a fleet of `count`.
    pub fn offset(&self, index: usize, count: usize) -> [f64; 3] {
        match self {
            FormationSpec::Ellipse { semi_x_m, semi_y_m } => {
                let angle = index as f64 * std::f64::consts::TAU / count as f64;
                [semi_x_m * angle.sin(), semi_y_m * angle.cos(), 0.0]
            }
            FormationSpec::Offsets { offsets_m } => offsets_m[index],
        }
    }
}

/// Which formation controller every agent runs, with its gains. Every quadrotor law
/// writes its translational gains k1, k2 in `[controller]` and the cascade under its force
/// law in `[controller.attitude]` ([`AttitudeLoop`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// Controller 1: virtual structure, full state, thesis (4.12)–(4.32).
    C1(C1Gains),
    /// Controller 2: linear velocity not measured, disturbances observed, thesis
    /// (4.45)–(4.74) with the velocity observer replaced (DESIGN.md).
    C2(C2Gains),
    /// Controller 3: adaptive backstepping with projection for unknown mass, inertia and
    /// disturbances, thesis (4.87)–(4.110) with the update laws rederived (DESIGN.md).
    C3(C3Gains),
    /// Controller 4: Controller 3's law on leader–follower groups of quadrotors with the
    /// two-sided avoidance of `[avoidance.two_sided]`, thesis (4.116)–(4.157).
    C4(C3Gains),
    /// Controller 5: leader–follower formation of point-mass vehicles with two-sided
    /// avoidance of neighbours and obstacles, thesis (4.164)–(4.189); on quadrotors with
    /// `attitude` set, its force law is the outer loop of Controller 1's cascade.
    C5(C5Gains),
    /// Thesis §3.1: single-vehicle Euler-angle backstepping tracker, (3.4)–(3.29):
    /// Controller 1's translational law without neighbours over an Euler-angle loop.
    Ch3Euler(C1Gains),
    /// Thesis §3.2: single-vehicle adaptive quaternion tracker, (3.36)–(3.44).
    Ch3Quaternion(Ch3QuaternionGains),
}

impl ControllerSpec {
    /// The name written in the scenario file.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSpec::C1(_) => "c1",
            ControllerSpec::C2(_) => "c2",
            ControllerSpec::C3(_) => "c3",
            ControllerSpec::C4(_) => "c4",
            ControllerSpec::C5(_) => "c5",
            ControllerSpec::Ch3Euler(_) => "ch3_euler",
            ControllerSpec::Ch3Quaternion(_) => "ch3_quaternion",
        }
    }

    /// Whether the controller assumes measured linear velocity (own and neighbours'); the
    /// sensing layer withholds it from those that do not.
    pub fn measures_linear_velocity(&self) -> bool {
        !matches!(self, ControllerSpec::C2(_))
    }

    /// Whether the controller runs leader–follower groups with the two-sided β (c4, c5);
    /// the virtual-structure ones use the one-sided β between all pairs.
    pub fn leader_follower(&self) -> bool {
        matches!(self, ControllerSpec::C4(_) | ControllerSpec::C5(_))
    }
}

/// Gains of Controller 1 (thesis §4.2), and of the §3.1 tracker, whose translational law
/// is Controller 1's for one vehicle (Ω = p_e).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C1Gains {
    /// k1 > 0 of the virtual control α_v = −k1 Ω + ṗ_d (4.18), (3.8): the rate, 1/s, at
    /// which the position error closes. Thesis 1 (2 in §3.1.3).
    pub k1: f64,
    /// k2 > 0 of F = k2 v_e + g e3 − α̇_v + Ω (4.21), (3.13): the rate, 1/s, at which the
    /// velocity error closes. Thesis 2 (3 in §3.1.3).
    pub k2: f64,
    /// The cascade under F: (4.22)–(4.32), or the Euler-angle loop (3.16)–(3.29).
    pub attitude: AttitudeLoop,
}

/// Gains and observers of Controller 2 (thesis §4.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C2Gains {
    /// k1 > 0 of α_v = −k1 Ω + ṗ_d (4.60), 1/s. Thesis 1.
    pub k1: f64,
    /// k2 > 0 of F = k2 v_e + g e3 − α̇_v + Ω + d̂_v (4.63), 1/s. Thesis 2.
    pub k2: f64,
    pub observer: C2Observers,
    /// The cascade under F, (4.64)–(4.74), with the d̂_ω of the disturbance observer
    /// cancelled in the torque.
    pub attitude: AttitudeLoop,
}

/// The observers of Controller 2. Each bandwidth times the control period must be at
/// most 0.5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C2Observers {
    /// ω_o of the extended-state observer of p, v and d_v on the own position (triple
    /// pole at −ω_o), which replaces the ill-posed (4.45); typically 10–30 rad/s.
    pub velocity_bandwidth_rad_s: f64,
    /// ω_o of the observers of each neighbour's relative position, velocity and
    /// acceleration, which give the v_ij that α̇_v needs; typically 10–30 rad/s.
    pub neighbour_bandwidth_rad_s: f64,
    /// K0 = k0·I of the disturbance observer (4.52) for d_ω: d̂_ω follows d_ω with time
    /// constant 1/k0; typically 10–50 1/s.
    pub angular_disturbance_gain_1_s: f64,
}

/// Gains and adaptation of Controller 3 (thesis §4.4), and of Controller 4 (§4.5), which
/// runs the same law on leader–follower references.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C3Gains {
    /// k1 > 0 of α_v = −k1 Ω + ṗ_d (4.93), (4.128)/(4.137), 1/s. Thesis 1 (3 in §4.5.3).
    pub k1: f64,
    /// k2 > 0 of F̂ = k2 v_e + g e3 − α̇_v + Ω + d̂_v (4.96), (4.131)/(4.140), 1/s.
    /// Thesis 2.
    pub k2: f64,
    pub adaptation: C3Adaptation,
    /// The cascade under F̂, (4.98)–(4.109), with the adaptive torque law.
    pub attitude: AttitudeLoop,
}

/// Adaptation rates and projection bounds of Controller 3, which estimates θ1 = 1/m and
/// θ1 = diag(J)⁻¹ (Lemma 2.3), starting from the nominal `fleet.model` values. The
/// thesis gives no rates. A rate of 0 freezes that estimate at its start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C3Adaptation {
    /// γ1v of 1/m̂, in (1/kg)² per (m/s · N · s); typically 0.1–10.
    pub inverse_mass_rate: f64,
    /// γ2v of d̂_v, in (m/s²)/(m/s · s); typically 0.5–10.
    pub velocity_disturbance_rate: f64,
    /// γ1ω of each axis's 1/Ĵ_k, in (1/(kg m²))² per (rad/s · N m · s); typically 10⁴–10⁶
    /// (1/J is of order 50).
    pub inverse_inertia_rate: f64,
    /// γ of the estimated gyroscopic coefficients (J_y − J_z)/J_x, …; 0 keeps the
    /// nominal ones.
    pub gyroscopic_rate: f64,
    /// γ2ω of d̂_ω, in (rad/s²)/(rad/s · s); typically 1–20.
    pub angular_disturbance_rate: f64,
    /// Largest mass the vehicle may have: the projection (2.19) keeps 1/m̂ ≥
    /// ς_m = 1/max_mass_kg. At least `fleet.model.mass_kg`, and at least the true mass
    /// at every instant for the Lyapunov argument to hold.
    pub max_mass_kg: f64,
    /// Largest principal moments, likewise: 1/Ĵ_k ≥ 1/`max_inertia_kg_m2[k]`.
    pub max_inertia_kg_m2: [f64; 3],
    /// Smallest mass and principal moments (both or neither): 1/m̂ ≤ 1/min_mass_kg and
    /// 1/Ĵ_k ≤ 1/`min_inertia_kg_m2[k]`, the two-sided projection (module `projection` of
    /// the agent crate says why large initial errors need it). At most the nominal and
    /// the true values. Without them the estimates are bounded below only, as in (2.19).
    #[serde(default)]
    pub min_mass_kg: Option<f64>,
    #[serde(default)]
    pub min_inertia_kg_m2: Option<[f64; 3]>,
    /// Bound on every axis of d̂_v (m/s²) and of d̂_ω (rad/s²): the estimates are projected
    /// onto [−bound, bound], which must hold the truth's disturbances. Unbounded without.
    #[serde(default)]
    pub max_velocity_disturbance_m_s2: Option<f64>,
    #[serde(default)]
    pub max_angular_disturbance_rad_s2: Option<f64>,
}

/// Gains of Controller 5 (thesis §4.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C5Gains {
    /// k1 > 0 of α_v = −k1 Ω + ṗ_d (4.177)/(4.185), 1/s. Thesis 2.
    pub k1: f64,
    /// k2 > 0 of F = −k2 v_e + α̇_v − Ω (4.180)/(4.188), 1/s. Thesis 5.
    pub k2: f64,
    /// The cascade that turns the force law into thrust and torque on quadrotors
    /// (required there, refused on point masses): Controller 1's, (4.22)–(4.32), with
    /// the known nominal model.
    #[serde(default)]
    pub attitude: Option<AttitudeLoop>,
}

/// The cascade under a quadrotor force law, `[controller.attitude]`: the bounds on the
/// specific force F, the command filter on the extracted attitude, and the attitude
/// gains. Controllers 1–4 and the §3.2 tracker run the quaternion loop (4.25)–(4.32) (or
/// its variants (4.67)–(4.74), (4.101)–(4.109), (3.42)–(3.44)); the §3.1 tracker runs the
/// Euler-angle loop (3.20)–(3.29) with the same two gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeLoop {
    /// k3 > 0 of the virtual control α_ω = −k3 Gᵀq_e + R(Q_e)ᵀω_d (4.29), (4.71),
    /// (4.105), (4.152), (3.42), or α_ω = W(η)(−k3 η_e + α̇_η) (3.24): the rate, 1/s, at
    /// which the attitude error closes. Thesis 5 (1 in §3.1.3 and §4.5.3). Well below
    /// the filter's natural frequency, which it cannot outpace.
    pub k3: f64,
    /// k4 > 0 of the torque τ = J(−k4 ω_e + α̇_ω − Gᵀq_e) + ω × Jω (4.32), (4.74),
    /// (4.108), (4.155), (3.44), (3.29): the rate, 1/s, at which the body-rate error
    /// closes. Thesis 2 (1 in §3.1.3 and §4.5.3).
    pub k4: f64,
    pub limits: ThrustLimits,
    pub attitude_filter: CommandFilter,
}

/// Gains and adaptation of the §3.2 adaptive quaternion tracker.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ch3QuaternionGains {
    /// k1 > 0 of α_v = −k1 p_e + ṗ_d (3.36), 1/s. Thesis 1.
    pub k1: f64,
    /// k2 > 0 of F = Ĵ1(k2 v_e + p_e − α̇_v + g e3 + d̂_v) (3.38), 1/s. Thesis 2.
    pub k2: f64,
    pub adaptation: Ch3Adaptation,
    /// The cascade under F, (3.39)–(3.44), with the adaptive torque law.
    pub attitude: AttitudeLoop,
}

/// Adaptation rates and projection bounds of the §3.2 tracker, which estimates the mass
/// J1 = m and the principal moments J2 = diag(J) themselves (F = Ĵ1(…), τ = Ĵ2(…) as
/// (3.38), (3.44) write), starting from the nominal `fleet.model` values. The thesis
/// gives no rates. A rate of 0 freezes that estimate at its start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ch3Adaptation {
    /// γv1 of m̂, in kg per (m/s · m/s² · s); typically 0.1–5.
    pub mass_rate: f64,
    /// γv2 of d̂_v; typically 0.5–10.
    pub velocity_disturbance_rate: f64,
    /// γω1 of each Ĵ_k, in kg m² per (rad/s · rad/s² · s); typically 10⁻⁵–10⁻³.
    pub inertia_rate: f64,
    /// γ of the estimated gyroscopic coefficients; 0 keeps the nominal ones.
    pub gyroscopic_rate: f64,
    /// γω2 of d̂_ω; typically 1–20.
    pub angular_disturbance_rate: f64,
    /// Smallest mass the vehicle may have: the projection (2.19) keeps m̂ ≥ min_mass_kg.
    /// At most `fleet.model.mass_kg` and the true mass.
    pub min_mass_kg: f64,
    /// Smallest principal moments, likewise: Ĵ_k ≥ `min_inertia_kg_m2[k]`.
    pub min_inertia_kg_m2: [f64; 3],
}

/// Bounds on the commanded specific force F, which (4.21) leaves unbounded although rotors
/// only push (DESIGN.md: the thesis's own climb asks for F3 < 0): the admissible set K of
/// module `thrust_limits` of the agent crate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrustLimits {
    /// f_min, the least upward component F3, m/s²: in (0, g), so thrust stays positive
    /// and the vehicle can still descend; 0.3 g = 2.943 in the shipped files.
    pub min_vertical_m_s2: f64,
    /// θ_max, the largest tilt of the thrust axis from vertical, rad: in (0, π/2);
    /// 0.698 (40°) in the shipped files, 1.0 for the §3.1 figure-eight.
    pub max_tilt_rad: f64,
    /// f_max, the largest ‖F‖ = T/m, m/s²: above g or the vehicle cannot hover; 2 g in
    /// the shipped files (3 g for the figure-eight).
    pub max_m_s2: f64,
}

/// Second-order filter ẍ_c = ω_n²(x − x_c) − 2ζω_n ẋ_c on the extracted roll and pitch,
/// which gives the attitude reference its exact first and second derivatives (for ω_d of
/// (2.18) and its rate) instead of differencing it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandFilter {
    /// ω_n > 0, rad/s, with ω_n × control period ≤ 0.5 for the discrete filter to follow
    /// the continuous one; 40–100 in the shipped files. Its lag, about 2ζ/ω_n, is a
    /// tracking error the attitude loop does not remove.
    pub natural_frequency_rad_s: f64,
    /// ζ > 0; 1 (critically damped, no overshoot) in the shipped files.
    pub damping: f64,
}

/// Pairwise avoidance of (4.3): β = (1 − h(α, a, b))/α with α = ½‖p_ij‖².
/// The radii are distances in metres; a = ½·inner², b = ½·outer².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Avoidance {
    /// Distance two vehicles must never come closer than (α^S of (4.7)).
    pub safety_radius_m: f64,
    /// Below this distance β = 1/α exactly (a of (4.4)).
    pub inner_radius_m: f64,
    /// Beyond this distance β = 0 (b of (4.4)).
    pub outer_radius_m: f64,
    /// The two-sided β of the leader–follower controllers (c4, c5): required with them,
    /// refused otherwise.
    #[serde(default)]
    pub two_sided: Option<TwoSided>,
}

/// The two-sided β of (4.120)/(4.169) that Controllers 4 and 5 use, `[avoidance.two_sided]`:
/// a push near the safety distance α^S (`avoidance.safety_radius_m`) and a pull near the
/// sensing edge α^R (`sensing.radius_m`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoSided {
    /// δ > 0 of (4.169): width of the push zone (α^S, α^S + δ) and of the pull zone
    /// (α^R − δ, α^R), in α = ½‖p‖² units (m²), since (4.169) adds it to α. The zones
    /// must not overlap: ½ safety² + δ ≤ ½ sensing² − δ. Thesis 0.5 (1 in §4.5.3).
    pub delta_m2: f64,
    /// k_β > 0 of (4.169), the weight of β in Ω; the thesis gives no value (1 here).
    pub avoidance_gain: f64,
    /// Whether the pull acts between a follower and its leader (the only pairs that
    /// pull; module `neighbourhood` of the agent crate says why); `false` keeps only the
    /// push (a comparison run, not the thesis's law). Obstacles never pull. Default true.
    #[serde(default = "TwoSided::pull_default")]
    pub pull: bool,
}

impl TwoSided {
    fn pull_default() -> bool {
        true
    }
}

/// What each agent can perceive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensing {
    /// Neighbours farther than this are invisible (α^R of (4.8)).
    pub radius_m: f64,
}

/// The claims a run of this scenario must meet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// Largest final distance of any vehicle from its reference.
    pub final_position_error_m: f64,
    /// Largest final heading error.
    pub final_heading_error_rad: f64,
    /// The most time any follower may spend, in all, farther from its leader than the
    /// sensing radius (leader–follower scenarios); 0 unless the file documents why.
    #[serde(default)]
    pub leader_out_of_range_s: f64,
}

/// World truth the agents never see: the disturbances d_v, d_ω of thesis (4.38)/(4.81)
/// and the departure of the true mass and inertia from the nominal ones of
/// `fleet.model`. The world integrates it (module `truth` of the world crate); the
/// supervisor may evaluate the same model to log it next to the agents' estimates.
///
/// For vehicle i at time t:
///   d_v(t) = signal(t) + noise_v(t),  d_ω(t) = signal(t) + noise_ω(t),
///   m(t) = m0·mass.scale(t),  J(t) = J0·inertia.scale(t) (every axis alike).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Truth {
    /// d_v per earth axis (NED), m/s², added to v̇ as in (4.38).
    #[serde(default)]
    pub velocity_disturbance: [Signal; 3],
    /// d_ω per body axis, rad/s²: ω̇ = J⁻¹(τ − ω × Jω) + d_ω, as (4.81) writes it
    /// (J ω̇ = … + J d_ω). (4.38) adds d_ω to J ω̇ instead, i.e. as a torque; the
    /// scenario files say which reading they take.
    #[serde(default)]
    pub angular_disturbance: [Signal; 3],
    /// Adds a phase drawn from U(0, 2π) to every sine term of both disturbances, one draw
    /// per vehicle and term, from the scenario seed: the "+ rand" of (4.80).
    #[serde(default)]
    pub random_phases: bool,
    /// Uniform noise on top of the signals, held piecewise constant.
    #[serde(default)]
    pub noise: Option<Noise>,
    /// How the true mass departs from `fleet.model.mass_kg`.
    #[serde(default)]
    pub mass: Variation,
    /// How the true inertia departs from `fleet.model.inertia_kg_m2`.
    #[serde(default)]
    pub inertia: Variation,
}

/// Noise added to the disturbances: each component is drawn from U(−a, a) with its own
/// amplitude a, independently per vehicle, axis and hold period, and held for
/// `period_s` (period k covers [k·period_s, (k+1)·period_s)). It is zero-mean: a
/// one-sided noise such as 0.1·rand with rand ~ U(0, 1) is written as offset 0.05 in the
/// signal plus amplitude 0.05 here.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// Amplitudes on d_v, m/s².
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Amplitudes on d_ω, rad/s².
    #[serde(default)]
    pub angular: [f64; 3],
    /// How long each draw is held, s.
    pub period_s: f64,
}

/// A positive scale on a nominal parameter:
/// `scale(t) = (1 + relative_amplitude·sin(frequency_rad_s·t + phase_rad)) ·
/// (step_factor if t ≥ step_at_s else 1)`.
///
/// Relative, not additive as (4.114) prints (m0 + sin(0.5 s) is negative for
/// m0 = 0.35 kg; DESIGN.md): |relative_amplitude| < 1 and step_factor > 0 keep the scale
/// positive for every t. The default is 1 throughout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variation {
    #[serde(default)]
    pub relative_amplitude: f64,
    #[serde(default)]
    pub frequency_rad_s: f64,
    #[serde(default)]
    pub phase_rad: f64,
    /// Time of a step change, s; none if absent.
    #[serde(default)]
    pub step_at_s: Option<f64>,
    /// Factor applied from `step_at_s` on (2 doubles the parameter).
    #[serde(default = "Variation::no_step")]
    pub step_factor: f64,
}

impl Variation {
    fn no_step() -> f64 {
        1.0
    }

    /// The scale at time `t`.
    pub fn scale(&self, t: f64) -> f64 {
        let wave =
            1.0 + self.relative_amplitude * (self.frequency_rad_s * t + self.phase_rad).sin();
        match self.step_at_s {
            Some(at) if t >= at => wave * self.step_factor,
            _ => wave,
        }
    }
}

impl Default for Variation {
    /// No variation: scale 1 at every t.
    fn default() -> Variation {
        Variation {
            relative_amplitude: 0.0,
            frequency_rad_s: 0.0,
            phase_rad: 0.0,
            step_at_s: None,
            step_factor: 1.0,
        }
    }
}

impl Signal {
    /// The value at time `t`, with `phases[k]` added to the phase of sine term k (missing
    /// entries add nothing).
    pub fn value_with_phases(&self, t: f64, phases: &[f64]) -> f64 {
        self.sines
            .iter()
            .enumerate()
            .fold(self.offset + self.rate * t, |v, (k, sine)| {
                let extra = phases.get(k).copied().unwrap_or(0.0);
                v + sine.amplitude * (sine.frequency_rad_s * t + sine.phase_rad + extra).sin()
            })
    }

    /// The value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        self.value_with_phases(t, &[])
    }

    /// The value and its first two time derivatives at `t`, exactly.
    pub fn derivatives(&self, t: f64) -> [f64; 3] {
        self.sines.iter().fold(
            [self.offset + self.rate * t, self.rate, 0.0],
            |[v, d1, d2], sine| {
                let (sin, cos) = (sine.frequency_rad_s * t + sine.phase_rad).sin_cos();
                let (a, w) = (sine.amplitude, sine.frequency_rad_s);
                [v + a * sin, d1 + a * w * cos, d2 - a * w * w * sin]
            },
        )
    }
}

/// A vehicle's place in a leader–follower group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Tracks p_d + L_L of its group (4.177).
    Leader,
    /// Follower number k (from 0) of its group's `followers`; tracks p_L + L_F (4.185).
    Follower(usize),
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {file}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The text is not TOML of the scenario's shape; the parser's message carries the
    /// line, the column and a snippet.
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    /// The file parsed, but values are impossible.
    #[error("{file}: invalid scenario:\n{}", format_problems(.problems))]
    Invalid {
        file: String,
        problems: Vec<Problem>,
    },
}

/// One impossible value, located where the file allows.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted key path, e.g. `fleet.model.mass_kg`.
    pub key: String,
    /// 1-based line and column of the key's value, when it is written in the file.
    pub location: Option<(usize, usize)>,
    pub message: String,
}

fn format_problems(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| match p.location {
            Some((line, col)) => format!("  line {line}, column {col}: `{}` {}", p.key, p.message),
            None => format!("  `{}` {}", p.key, p.message),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: file.clone(),
            source,
        })?;
        Scenario::parse(&text, &file)
    }

    /// Parses and validates scenario text; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let scenario: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: file.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        let mut problems = validate::check(&scenario);
        if problems.is_empty() {
            return Ok(scenario);
        }
        for problem in &mut problems {
            problem.location = locate::line_column(text, &problem.key);
        }
        Err(ScenarioError::Invalid {
            file: file.to_owned(),
            problems,
        })
    }

    /// Every obstacle, expanded (grids drawn from their seeds), in file order.
    pub fn cylinders(&self) -> Vec<Cylinder> {
        self.obstacles
            .iter()
            .flat_map(ObstacleSpec::cylinders)
            .collect()
    }

    /// The group vehicle `index` leads or follows in, with its role; `None` without
    /// groups.
    pub fn role(&self, index: usize) -> Option<(usize, Role)> {
        self.fleet.groups.iter().enumerate().find_map(|(g, group)| {
            if group.leader == index {
                Some((g, Role::Leader))
            } else {
                group
                    .followers
                    .iter()
                    .position(|&f| f == index)
                    .map(|k| (g, Role::Follower(k)))
            }
        })
    }

    /// Start position of every vehicle, in vehicle order.
    pub fn start_positions(&self) -> Vec<[f64; 3]> {
        (0..self.fleet.count)
            .map(|i| self.fleet.start.position(i).expect("validated layout"))
            .collect()
    }
}

#[cfg(test)]
mod tests;

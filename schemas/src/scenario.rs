//! The scenario file: what a user writes to describe one experiment, and the checks that
//! turn a typo or an impossible value into a message naming the file, line and column.
//!
//! Units are SI and every length is in metres; the earth frame is NED (z down), so an
//! altitude h is written z = -h.

mod locate;
mod validate;

use std::path::Path;

use serde::{Deserialize, Serialize};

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
    pub formation: FormationSpec,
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

/// Which formation controller every agent runs, with its gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// Controller 1: virtual structure, full state, thesis (4.12)–(4.32).
    C1(C1Gains),
}

impl ControllerSpec {
    /// The name written in the scenario file.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSpec::C1(_) => "c1",
        }
    }
}

/// Gains and limits of Controller 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C1Gains {
    /// Position gain of (4.18); thesis 1.
    pub k1: f64,
    /// Velocity gain of (4.21); thesis 2.
    pub k2: f64,
    /// Attitude gain of (4.29); thesis 5.
    pub k3: f64,
    /// Angular-rate gain of (4.32); thesis 2.
    pub k4: f64,
    pub limits: ThrustLimits,
    pub attitude_filter: CommandFilter,
}

/// Bounds on the commanded specific force F, which (4.21) leaves unbounded although rotors
/// only push (DESIGN.md: the thesis's own climb asks for F3 < 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrustLimits {
    /// Lower bound on the upward component F3 (m/s²); 0.3 g keeps thrust positive.
    pub min_vertical_m_s2: f64,
    /// Largest tilt of the thrust axis from vertical.
    pub max_tilt_rad: f64,
    /// Upper bound on ‖F‖ = T/m (m/s²).
    pub max_m_s2: f64,
}

/// Second-order filter that turns the extracted attitude angles into a smooth reference
/// with exact first and second derivatives (for ω_d of (2.18) and its rate).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandFilter {
    pub natural_frequency_rad_s: f64,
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

    /// Start position of every vehicle, in vehicle order.
    pub fn start_positions(&self) -> Vec<[f64; 3]> {
        (0..self.fleet.count)
            .map(|i| self.fleet.start.position(i).expect("validated layout"))
            .collect()
    }
}

#[cfg(test)]
mod tests;

//! `[controller]`: which law every agent runs and its gains, each documented with the
//! thesis equation it enters and its typical range. The cascade under a quadrotor force
//! law is module `attitude_loop`'s; adaptation rates and bounds are module `adaptation`'s.

use serde::{Deserialize, Serialize};

use super::{AttitudeLoop, C3Adaptation, Ch3Adaptation, ThrustLimits};

/// Which formation controller every agent runs, with its gains. Every quadrotor law
/// writes its translational gains k1, k2 in `[controller]` and the cascade under its force
/// law in `[controller.attitude]` ([`AttitudeLoop`]). Every gain k1, k2 is in
/// [0.001, 100] 1/s.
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
    /// Not in the thesis: the geometric tracking controller on SE(3) of Lee, Leok and
    /// McClamroch (2010), with Controller 1's avoidance term as a feed-forward
    /// acceleration, the practitioners' baseline (agent module `control::se3`).
    Se3(Se3Gains),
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
            ControllerSpec::Se3(_) => "se3",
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

    /// The cascade under the force law, for the laws that fly quadrotors (c5 only with
    /// `[controller.attitude]`); `None` for se3, whose attitude law is its own.
    pub fn attitude(&self) -> Option<&AttitudeLoop> {
        match self {
            ControllerSpec::C1(g) | ControllerSpec::Ch3Euler(g) => Some(&g.attitude),
            ControllerSpec::C2(g) => Some(&g.attitude),
            ControllerSpec::C3(g) | ControllerSpec::C4(g) => Some(&g.attitude),
            ControllerSpec::C5(g) => g.attitude.as_ref(),
            ControllerSpec::Ch3Quaternion(g) => Some(&g.attitude),
            ControllerSpec::Se3(_) => None,
        }
    }

    /// The bounds on the specific force of a quadrotor law, with the key they are
    /// written under: `controller.attitude.limits`, or `controller.limits` for se3.
    pub fn thrust_limits(&self) -> Option<(&ThrustLimits, &'static str)> {
        match self {
            ControllerSpec::Se3(g) => Some((&g.limits, "controller.limits")),
            _ => self
                .attitude()
                .map(|a| (&a.limits, "controller.attitude.limits")),
        }
    }
}

/// Gains of Controller 1 (thesis §4.2), and of the §3.1 tracker, whose translational law
/// is Controller 1's for one vehicle (Ω = p_e).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C1Gains {
    /// k1 > 0 of the virtual control α_v = −k1 Ω + ṗ_d (4.18), (3.8): the rate, 1/s, at
    /// which the position error closes. Thesis 1 (2 in §3.1.3). In [0.001, 100].
    pub k1: f64,
    /// k2 > 0 of F = k2 v_e + g e3 − α̇_v + Ω (4.21), (3.13): the rate, 1/s, at which the
    /// velocity error closes. Thesis 2 (3 in §3.1.3). In [0.001, 100].
    pub k2: f64,
    /// The cascade under F: (4.22)–(4.32), or the Euler-angle loop (3.16)–(3.29).
    pub attitude: AttitudeLoop,
}

/// Gains and observers of Controller 2 (thesis §4.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C2Gains {
    /// k1 > 0 of α_v = −k1 Ω + ṗ_d (4.60), 1/s. Thesis 1. In [0.001, 100].
    pub k1: f64,
    /// k2 > 0 of F = k2 v_e + g e3 − α̇_v + Ω + d̂_v (4.63), 1/s. Thesis 2. In [0.001, 100].
    pub k2: f64,
    /// `[controller.observer]`: the observers of v, d_v, v_ij and d_ω.
    pub observer: C2Observers,
    /// The cascade under F, (4.64)–(4.74), with the d̂_ω of the disturbance observer
    /// cancelled in the torque.
    pub attitude: AttitudeLoop,
}

/// The observers of Controller 2. Each bandwidth or gain is in [0.01, 1000], and times
/// the control period at most 0.5.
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
    /// In [0.001, 100].
    pub k1: f64,
    /// k2 > 0 of F̂ = k2 v_e + g e3 − α̇_v + Ω + d̂_v (4.96), (4.131)/(4.140), 1/s.
    /// Thesis 2. In [0.001, 100].
    pub k2: f64,
    /// `[controller.adaptation]`: the update laws of 1/m̂, d̂_v, 1/Ĵ, ĉ, d̂_ω.
    pub adaptation: C3Adaptation,
    /// The cascade under F̂, (4.98)–(4.109), with the adaptive torque law.
    pub attitude: AttitudeLoop,
    /// `[controller.takeoff]`: a take-off phase from the ground (not in the thesis).
    /// Absent, the law is the thesis's from the first tick.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub takeoff: Option<Takeoff>,
}

/// A take-off phase for fleets that start on the ground far from their references (not in
/// the thesis; the agent's module `control::takeoff` has the derivation). Each vehicle
/// tracks its reference plus the offset e₀ = p − p_d it had at its first step, and that
/// offset fades out smoothly (the smooth step of Lemma 2.1): its vertical part over
/// [0, `climb_s`], its horizontal part over [`horizontal_from_s`, `horizontal_from_s` +
/// `horizontal_s`], in time since that step (for a follower, since it first heard its
/// leader). So a vehicle climbs first, above its start, then moves over to its place;
/// after the later of the two ends the law tracks the thesis's reference exactly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Takeoff {
    /// How long the climb takes, s: in [0.01, 600]. The reference's vertical speed peaks
    /// at about 2 × height / `climb_s` halfway.
    pub climb_s: f64,
    /// When the horizontal offset starts to fade, s: in [0, 600]; before it the vehicle
    /// holds its start's horizontal position relative to its reference.
    pub horizontal_from_s: f64,
    /// How long the horizontal offset takes to fade, s: in [0.01, 600].
    pub horizontal_s: f64,
    /// `[controller.takeoff.attitude]`: attitude gains for the take-off. Absent, the
    /// attitude loop runs with `[controller.attitude]`'s k3, k4 throughout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<TakeoffAttitude>,
}

impl Takeoff {
    /// When the reference is the law's own again, s after the take-off's start (the
    /// attitude gains may take `attitude.fade_s` longer to return to the law's).
    pub fn end_s(&self) -> f64 {
        self.climb_s.max(self.horizontal_from_s + self.horizontal_s)
    }

    /// When the take-off is over, s after its start: the reference and the attitude gains
    /// are the law's from then on.
    pub fn over_s(&self) -> f64 {
        self.end_s() + self.attitude.map_or(0.0, |a| a.fade_s)
    }
}

/// The attitude loop's gains during a take-off (not in the thesis; the agent's module
/// `control::takeoff` has the derivation): from the take-off's start until its reference
/// is the law's (`Takeoff::end_s`) the loop runs with these k3, k4; over the next
/// `fade_s` they return to `[controller.attitude]`'s with the smooth step of Lemma 2.1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TakeoffAttitude {
    /// k3 of (4.29) (α_ω = −k3 Gᵀq_e + …) during the take-off, 1/s: in [0.001, 100].
    pub k3: f64,
    /// k4 of (4.32) during the take-off, 1/s: in [0.001, 100].
    pub k4: f64,
    /// How long the gains take to return to the law's, s: in [0.01, 600].
    pub fade_s: f64,
}

/// Gains of Controller 5 (thesis §4.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct C5Gains {
    /// k1 > 0 of α_v = −k1 Ω + ṗ_d (4.177)/(4.185), 1/s. Thesis 2. In [0.001, 100].
    pub k1: f64,
    /// k2 > 0 of F = −k2 v_e + α̇_v − Ω (4.180)/(4.188), 1/s. Thesis 5. In [0.001, 100].
    pub k2: f64,
    /// The cascade that turns the force law into thrust and torque on quadrotors
    /// (required there, refused on point masses): Controller 1's, (4.22)–(4.32), with
    /// the known nominal model.
    #[serde(default)]
    pub attitude: Option<AttitudeLoop>,
}

/// Gains of the geometric SE(3) controller (Lee, Leok, McClamroch 2010), in the paper's
/// units: forces and moments per unit error, not rates. Lee's own example has
/// k_x = 16 m, k_v = 5.6 m, k_R = 8.81, k_Ω = 2.54 for m = 4.34 kg and J ≈ 0.08 kg m²;
/// the shipped files match Controller 1's translational poles (k_x = (1 + k1 k2) m,
/// k_v = (k1 + k2) m) and put the attitude loop at 20 rad/s, critically damped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Se3Gains {
    /// k_x > 0 of Lee's A = −k_x e_x − k_v e_v − m g e3 + m ẍ_d, whose negative is the
    /// thrust vector (e3 down, as in the paper and the NED frame here: module doc of the
    /// agent's `control::se3`), N/m. 1.05 (= 3 m) in the shipped files. In [0.001, 1000].
    pub k_x: f64,
    /// k_v > 0 of the same A, N s/m. 1.05 (= 3 m) in the shipped files.
    /// In [0.001, 1000].
    pub k_v: f64,
    /// k_R > 0 of M = −k_R e_R − k_Ω e_Ω + Ω × JΩ − J(…), N m/rad. 6.4 (≈ 400 J_x) in
    /// the shipped files. In [0.0001, 100].
    pub k_r: f64,
    /// k_Ω > 0 of the same M, N m s/rad. 0.64 (≈ 40 J_x) in the shipped files.
    /// In [0.0001, 100], and k_Ω / min diag(J) times control_period_s at most 0.5
    /// (the body-rate damping a sampled loop can apply without overshoot).
    pub k_omega: f64,
    /// `[controller.limits]`: the set the specific force F_d/m is kept in, as
    /// `[controller.attitude.limits]` for the thesis laws.
    pub limits: ThrustLimits,
}

/// Gains and adaptation of the §3.2 adaptive quaternion tracker.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ch3QuaternionGains {
    /// k1 > 0 of α_v = −k1 p_e + ṗ_d (3.38), 1/s. Thesis 1. In [0.001, 100].
    pub k1: f64,
    /// k2 > 0 of F = Ĵ1(k2 v_e + p_e − α̇_v + g e3 + d̂_v) (3.38), 1/s. Thesis 2. In [0.001, 100].
    pub k2: f64,
    /// `[controller.adaptation]`: the update laws of m̂, d̂_v, Ĵ, ĉ, d̂_ω.
    pub adaptation: Ch3Adaptation,
    /// The cascade under F, (3.39)–(3.44), with the adaptive torque law.
    pub attitude: AttitudeLoop,
}

#[cfg(test)]
mod tests;

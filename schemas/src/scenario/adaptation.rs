//! `[controller.adaptation]`: the rates and projection bounds (2.19) of the adaptive laws,
//! Controllers 3 and 4 (which estimate 1/m and 1/J) and the §3.2 tracker (which estimates
//! m and J).

use serde::{Deserialize, Serialize};

/// Adaptation rates and projection bounds of Controller 3, which estimates θ1 = 1/m and
/// θ1 = diag(J)⁻¹ (Lemma 2.3), starting from the nominal `fleet.model` values. The
/// thesis gives no rates. A rate of 0 freezes that estimate at its start. Every rate is in
/// [0, 1000] but `inverse_inertia_rate`, in [0, 1e8]; mass bounds are in [0.001, 10 000]
/// kg, inertia bounds in [1e-7, 10 000] kg m².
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
    /// In [0.001, 1000] m/s² and [0.001, 10 000] rad/s².
    #[serde(default)]
    pub max_velocity_disturbance_m_s2: Option<f64>,
    #[serde(default)]
    pub max_angular_disturbance_rad_s2: Option<f64>,
}

/// Adaptation rates and projection bounds of the §3.2 tracker, which estimates the mass
/// J1 = m and the principal moments J2 = diag(J) themselves (F = Ĵ1(…), τ = Ĵ2(…) as
/// (3.38), (3.44) write), starting from the nominal `fleet.model` values. The thesis
/// gives no rates. A rate of 0 freezes that estimate at its start. Every rate is in
/// [0, 1000] but `inertia_rate`, in [0, 1]; `min_mass_kg` is in [0.001, 10 000] kg,
/// `min_inertia_kg_m2` each in [1e-7, 10 000] kg m².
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

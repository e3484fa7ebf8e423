//! `[avoidance]` and `[sensing]`: how vehicles keep apart — the one-sided β (4.3) of the
//! virtual-structure laws, the two-sided β (4.120)/(4.169) of the leader–follower ones —
//! and how far each one perceives.

use serde::{Deserialize, Serialize};

/// `[avoidance]`: the pairwise avoidance of (4.3), β = (1 − h(α, a, b))/α with
/// α = ½‖p_ij‖², and the safety distance every run is measured against. The radii are
/// distances in metres; a = ½·inner², b = ½·outer². (The agent crate's `Avoidance` is the
/// field built from it.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AvoidanceSpec {
    /// Distance two vehicles must never come closer than (α^S of (4.7)), m: > 0 and below
    /// `outer_radius_m`, in [0.01, 100]; 0.3–0.4 in the shipped files.
    pub safety_radius_m: f64,
    /// Below this distance β = 1/α exactly (a of (4.4)), m: in [0.01, 100] and below
    /// `outer_radius_m`.
    pub inner_radius_m: f64,
    /// Beyond this distance β = 0 (b of (4.4)), m: in [0.01, 100] and at most
    /// `sensing.radius_m`.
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
    /// must not overlap: ½ safety² + δ ≤ ½ sensing² − δ. In [1e-4, 1e5]. Thesis 0.5 (1 in
    /// §4.5.3).
    pub delta_m2: f64,
    /// k_β of (4.169), the weight of β in Ω: in [0.001, 1000]; the thesis gives no value
    /// (1 here).
    pub avoidance_gain: f64,
    /// Whether the pull acts between a follower and its leader (the only pairs that
    /// pull; module `neighbourhood` of the agent crate says why); `false` keeps only the
    /// push (a comparison run, not the thesis's law). Obstacles never pull. Default true.
    #[serde(default = "TwoSided::pull_default")]
    pub pull: bool,
    /// κ ≥ 0: weight of the circulation round obstacles, a term of Ω that turns each
    /// obstacle's push by 90° about the vertical towards the side its reference lies on,
    /// so that a vehicle whose reference is behind a cylinder goes round it instead of
    /// being held off in front of it (agent crate, module `circulation`, which derives why
    /// the thesis's Lyapunov argument survives it). Its push is unchanged; the tangential
    /// part is at most κ times the push, and zero outside the obstacle's push zone. Not in
    /// the thesis: 0 (the default) is the thesis's law. In [0, 10].
    #[serde(default)]
    pub obstacle_circulation: f64,
    /// R, m: the width over which each obstacle's push yields to the vehicle's reference,
    /// so that a reference the formation puts inside an obstacle's push zone is an
    /// equilibrium of the law instead of a point the push holds the vehicle off. For a
    /// vehicle within the zone's depth of its reference (none of this beyond twice that),
    /// the push is the thesis's where the vehicle is more than R nearer the surface than
    /// its reference, fades out over the next R, and is none at or beyond the reference's
    /// distance; references within safety + R of the surface get the thesis's push, those
    /// from safety + 2R on the whole yield, so no push is yielded within the safety radius
    /// (agent crate, module `obstacle_yield`, which derives what it does to the Lyapunov
    /// argument). In [0.001, 100] m and at most (e − safety)/2, e = √(2(½ safety² + δ))
    /// the push zone's edge, so that some references in the zone get all of it. Not in the thesis: absent (the
    /// default), its law, bit for bit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_yield_m: Option<f64>,
}

impl TwoSided {
    fn pull_default() -> bool {
        true
    }
}

/// `[sensing]`: what each agent can perceive. (The agent crate's `Sensing` is the layer
/// that applies it.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensingSpec {
    /// Neighbours farther than this are invisible (α^R of (4.8)), m: > 0 and at least
    /// `avoidance.outer_radius_m`, in [0.01, 1000]; 5–10 in the shipped files.
    pub radius_m: f64,
}

//! The leader–follower structure of thesis §4.6 (Assumption 4.6): groups of one leader
//! and its followers, and formations whose offsets rotate and scale in time.
//!
//! Leader of group g tracks p_Ldg(t) = p_d(t) + L_Lg(t) with
//! L_Lg(t) = σ(t)·R_z(θ(t))·L⁰_g, L⁰_g = `reference.formation.offset(g, groups, seed)`;
//! follower k of group g tracks p_Fgk(t) = p_Lg(t) + L_Fgk(t) with
//! L_Fgk(t) = σ_F(t)·R_z(θ_F(t))·L⁰_Fk, L⁰_Fk = `formation.offset(k, followers in g, …)` (k
//! counted from 0 in the group's `followers` list), with the group's own `formation` if it
//! has one (thesis (4.162) gives each group its shape) and `reference.followers.formation`
//! otherwise. The thesis's
//! (4.165)–(4.167) only ask the offsets to be smooth and bounded with their derivatives;
//! the rotation angle θ and scale σ are `Signal`s, so every derivative is exact.

use serde::{Deserialize, Serialize};

use super::obstacle::SplitMix64;
use super::{FormationSpec, Signal};

/// One group of `fleet.groups`: vehicle indices, counted from 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Group {
    pub leader: usize,
    pub followers: Vec<usize>,
    /// This group's follower offsets, in place of `reference.followers.formation`.
    #[serde(default)]
    pub formation: Option<FormationSpec>,
}

/// `reference.followers`: the followers' offsets from their leader.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowerReference {
    pub formation: FormationSpec,
    #[serde(default)]
    pub motion: FormationMotion,
}

impl FollowerReference {
    /// L⁰_F of follower `k` of `group`, group number `g` (module doc), `seed` the
    /// scenario's.
    pub fn offset(&self, g: usize, group: &Group, k: usize, seed: u64) -> [f64; 3] {
        group.formation.as_ref().unwrap_or(&self.formation).offset(
            k,
            group.followers.len(),
            followers_seed(seed, g),
        )
    }
}

/// The seed of group `g`'s random follower formation: the scenario's `seed` mixed with
/// the group's number, so that groups sharing a random formation each get their own
/// shape and none shares the leaders' draw.
pub(super) fn followers_seed(seed: u64, g: usize) -> u64 {
    seed ^ SplitMix64(g as u64).next()
}

/// How a formation's offsets move: rotated by θ(t) about the vertical (NED z) axis
/// through their base point, then scaled by σ(t). Default: θ = 0, σ = 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationMotion {
    /// θ(t), rad; `rate = 0.1` turns the formation at 0.1 rad/s (north towards east).
    /// Offset and amplitudes in [-10, 10] rad, rate in [-10, 10] rad/s, frequencies in
    /// [0, 100] rad/s, phases in [-10, 10] rad.
    #[serde(default)]
    pub rotation_rad: Signal,
    /// σ(t), dimensionless; must stay > 0 over the run. Offset in [0, 100], rate in
    /// [-10, 10] 1/s, amplitudes in [-100, 100], frequencies in [0, 100] rad/s.
    #[serde(default = "FormationMotion::unit_scale")]
    pub scale: Signal,
}

impl Default for FormationMotion {
    fn default() -> FormationMotion {
        FormationMotion {
            rotation_rad: Signal::default(),
            scale: FormationMotion::unit_scale(),
        }
    }
}

impl FormationMotion {
    fn unit_scale() -> Signal {
        Signal {
            offset: 1.0,
            ..Signal::default()
        }
    }

    /// L(t), L̇(t), L̈(t) for the base offset `base`: with u = R_z(θ)L⁰ and
    /// u′ = ∂u/∂θ = R_z(θ + π/2)L⁰ (horizontal part; ∂²u/∂θ² = −u horizontally),
    ///   L = σu,  L̇ = σ̇u + σθ̇u′,  L̈ = σ̈u + 2σ̇θ̇u′ + σ(θ̈u′ − θ̇²u_h),
    /// where u_h is u with its vertical component zeroed (the rotation leaves z alone).
    pub fn offset_at(&self, base: [f64; 3], t: f64) -> [[f64; 3]; 3] {
        let [th, th1, th2] = self.rotation_rad.derivatives(t);
        let [s, s1, s2] = self.scale.derivatives(t);
        let (sin, cos) = th.sin_cos();
        let u = [
            cos * base[0] - sin * base[1],
            sin * base[0] + cos * base[1],
            base[2],
        ];
        let du = [-u[1], u[0], 0.0];
        let uh = [u[0], u[1], 0.0];
        let mut out = [[0.0; 3]; 3];
        for k in 0..3 {
            out[0][k] = s * u[k];
            out[1][k] = s1 * u[k] + s * th1 * du[k];
            out[2][k] = s2 * u[k] + 2.0 * s1 * th1 * du[k] + s * (th2 * du[k] - th1 * th1 * uh[k]);
        }
        out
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

#[cfg(test)]
mod tests;

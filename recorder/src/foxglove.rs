//! Foxglove's well-known messages that make a recording viewable in its 3D and Log panels:
//! `foxglove.FrameTransforms` on `/tf`, `foxglove.SceneUpdate` on `/scene` and
//! `foxglove.Log` on `/log`, built from the Foxglove SDK's protobuf types, whose
//! descriptors the channels carry.
//!
//! # Frames
//! The simulation's earth frame is NED (z down); Foxglove's 3D view is z-up. Rather than
//! converting every pose, each `/tf` message starts with one fixed transform from a root
//! frame `world_enu` (x east, y north, z up) to `world` (NED, the frame of every number in
//! `/frame`), a rotation of π about the axis (1, 1, 0)/√2. Below it each vehicle's frame
//! `vehicle_<id>` (body FRD) hangs from `world` with the position and attitude as
//! simulated, rounded to single precision ([`to_view`]: 24 significant bits, a micrometre
//! at 10 m): more no view can show, and it halves what `/tf` takes in the file (`/frame`
//! has the exact numbers). With `world_enu` as the display frame the swarm is upright;
//! with `world` it is shown as stored, upside down. `world_enu` is what the 3D panel
//! picks by itself: with
//! none of the ROS frame names (`base_link`, `odom`, `map`, `earth`) present it follows the
//! root with the most frames, and `world_enu` is the only root. The fixed transform is
//! repeated in every message so that a seek never loses it.

use foxglove::schemas::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, Duration, FrameTransform,
    FrameTransforms, KeyValuePair, Pose, Quaternion, SceneEntity, SceneUpdate, TextPrimitive,
    Timestamp, Vector3,
};
use swarm_schemas::wire::VehicleState;

/// Root frame of the tree: x east, y north, z up.
pub const ENU_FRAME: &str = "world_enu";
/// The simulation's earth frame: x north, y east, z down.
pub const WORLD_FRAME: &str = "world";

/// The rotation of `world` (NED) in `world_enu`: π about (1, 1, 0)/√2, as {x, y, z, w}.
/// It maps (n, e, d) to (e, n, −d).
const NED_IN_ENU: Quaternion = Quaternion {
    x: std::f64::consts::FRAC_1_SQRT_2,
    y: std::f64::consts::FRAC_1_SQRT_2,
    z: 0.0,
    w: 0.0,
};

/// Foxglove's `time` of a simulated time in ns (seconds saturate at `u32::MAX`).
pub(super) fn time(ns: u64) -> Timestamp {
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

fn vector3([x, y, z]: [f64; 3]) -> Vector3 {
    Vector3 { x, y, z }
}

/// `x` rounded to the nearest single-precision number (ties to even): the half of its
/// mantissa a view cannot show is zero, so zstd compresses it to almost nothing. Beyond
/// the single-precision range (±3.4e38) it is infinite; NaN stays NaN.
pub(super) fn to_view(x: f64) -> f64 {
    x as f32 as f64
}

/// From swarm's scalar-first [η, q1, q2, q3].
fn from_scalar_first([w, x, y, z]: [f64; 4]) -> Quaternion {
    Quaternion { x, y, z, w }
}

fn pose_at(position: [f64; 3]) -> Pose {
    Pose {
        position: Some(vector3(position)),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    }
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

/// The name of a vehicle's frame.
fn vehicle_frame(id: u32) -> String {
    format!("vehicle_{id}")
}

/// `/tf`, kept from frame to frame: the fixed root transform, then one per vehicle, whose
/// frame names are written once, so that a frame only overwrites numbers.
#[derive(Debug, Default)]
pub(super) struct Transforms {
    message: FrameTransforms,
    /// The vehicle id of each transform after the root.
    ids: Vec<u32>,
}

impl Transforms {
    /// Sets every transform to the frame at `sim_time_ns` and returns the message.
    pub(super) fn set(&mut self, sim_time_ns: u64, states: &[VehicleState]) -> &FrameTransforms {
        let transforms = &mut self.message.transforms;
        if transforms.is_empty() {
            transforms.push(FrameTransform {
                parent_frame_id: ENU_FRAME.to_owned(),
                child_frame_id: WORLD_FRAME.to_owned(),
                translation: Some(vector3([0.0; 3])),
                rotation: Some(NED_IN_ENU),
                ..FrameTransform::default()
            });
        }
        transforms.truncate(1 + states.len());
        self.ids.truncate(states.len());
        let timestamp = Some(time(sim_time_ns));
        transforms[0].timestamp = timestamp;
        for (i, s) in states.iter().enumerate() {
            if self.ids.get(i) != Some(&s.id) {
                let t = FrameTransform {
                    parent_frame_id: WORLD_FRAME.to_owned(),
                    child_frame_id: vehicle_frame(s.id),
                    ..FrameTransform::default()
                };
                match self.ids.get_mut(i) {
                    Some(id) => {
                        *id = s.id;
                        transforms[1 + i] = t;
                    }
                    None => {
                        self.ids.push(s.id);
                        transforms.push(t);
                    }
                }
            }
            let t = &mut transforms[1 + i];
            t.timestamp = timestamp;
            t.translation = Some(vector3(s.position.map(to_view)));
            t.rotation = Some(from_scalar_first(s.attitude.map(to_view)));
        }
        &self.message
    }
}

/// An entity that stays until replaced (a zero lifetime).
fn entity(timestamp: Timestamp, frame_id: String, id: String, frame_locked: bool) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp),
        frame_id,
        id,
        lifetime: Some(Duration::new(0, 0)),
        frame_locked,
        ..SceneEntity::default()
    }
}

/// A distinct colour per vehicle: hues a golden angle apart.
fn vehicle_color(id: u32, alpha: f64) -> Option<Color> {
    let hue = (f64::from(id) * 0.618_033_988_75).fract() * 6.0;
    let (s, v) = (0.7, 0.95);
    let c = v * s;
    let x = c * (1.0 - (hue % 2.0 - 1.0).abs());
    let (r, g, b) = match hue as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    rgba(r + m, g + m, b + m, alpha)
}

/// One entity per vehicle, locked to its frame `vehicle_<id>` (body FRD): a flat
/// 0.3 × 0.3 × 0.05 m box, an arrow along the body x axis (the heading) and its id as a
/// label above it (−z is up in FRD).
pub(super) fn vehicles_scene(timestamp: Timestamp, ids: impl Iterator<Item = u32>) -> SceneUpdate {
    let entities = ids
        .map(|id| {
            let frame = vehicle_frame(id);
            let mut e = entity(timestamp, frame.clone(), frame, true);
            e.metadata.push(KeyValuePair {
                key: "vehicle".to_owned(),
                value: id.to_string(),
            });
            e.cubes.push(CubePrimitive {
                pose: Some(pose_at([0.0; 3])),
                size: Some(vector3([0.3, 0.3, 0.05])),
                color: vehicle_color(id, 0.9),
            });
            e.arrows.push(ArrowPrimitive {
                pose: Some(pose_at([0.0, 0.0, -0.03])),
                shaft_length: 0.25,
                shaft_diameter: 0.03,
                head_length: 0.1,
                head_diameter: 0.07,
                color: rgba(0.9, 0.1, 0.1, 1.0),
            });
            e.texts.push(TextPrimitive {
                pose: Some(pose_at([0.0, 0.0, -0.25])),
                billboard: true,
                font_size: 14.0,
                scale_invariant: true,
                color: rgba(1.0, 1.0, 1.0, 1.0),
                text: id.to_string(),
            });
            e
        })
        .collect();
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// A vertical cylinder obstacle as drawn on `/scene`: standing on the ground (z = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalCylinder {
    /// North and east of its axis, m.
    pub centre_m: [f64; 2],
    pub radius_m: f64,
    pub height_m: f64,
}

/// One entity per obstacle in frame `world` (NED), ids `obstacle_<n>` in iteration order.
pub(super) fn obstacles_scene<'a>(
    timestamp: Timestamp,
    obstacles: impl Iterator<Item = &'a VerticalCylinder>,
) -> SceneUpdate {
    let entities = obstacles
        .enumerate()
        .map(|(n, o)| {
            let mut e = entity(
                timestamp,
                WORLD_FRAME.to_owned(),
                format!("obstacle_{n}"),
                false,
            );
            e.metadata.push(KeyValuePair {
                key: "obstacle".to_owned(),
                value: format!("radius {} m, height {} m", o.radius_m, o.height_m),
            });
            let [x, y] = o.centre_m;
            e.cylinders.push(CylinderPrimitive {
                // Standing on the ground z = 0 and reaching up to z = −height.
                pose: Some(pose_at([x, y, -o.height_m / 2.0])),
                size: Some(vector3([2.0 * o.radius_m, 2.0 * o.radius_m, o.height_m])),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: rgba(0.55, 0.55, 0.6, 0.8),
            });
            e
        })
        .collect();
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

#[cfg(test)]
mod tests;

//! Foxglove's well-known messages that make a recording viewable in its 3D and Log panels:
//! `foxglove.FrameTransforms` on `/tf`, `foxglove.SceneUpdate` on `/scene` and
//! `foxglove.Log` on `/log`, with JSON Schemas that hold the fields swarm writes, named
//! and typed as in Foxglove's own schema definitions.
//!
//! # Frames
//! The simulation's earth frame is NED (z down); Foxglove's 3D view is z-up. Rather than
//! converting every pose, each `/tf` message starts with one fixed transform from a root
//! frame `world_enu` (x east, y north, z up) to `world` (NED, the frame of every number in
//! `/frame`), a rotation of π about the axis (1, 1, 0)/√2. Below it each vehicle's frame
//! `vehicle_<id>` (body FRD) hangs from `world` with the position and attitude exactly as
//! simulated. With `world_enu` as the display frame the swarm is upright; with `world` it
//! is shown as stored, upside down. `world_enu` is what the 3D panel picks by itself: with
//! none of the ROS frame names (`base_link`, `odom`, `map`, `earth`) present it follows the
//! root with the most frames, and `world_enu` is the only root. The fixed transform is
//! repeated in every message so that a seek never loses it.

use std::fmt::Write as _;

use serde::{Serialize, Serializer};
use serde_json::{Value, json};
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

/// Foxglove `time` / `duration`: seconds and nanoseconds.
#[derive(Serialize, Clone, Copy)]
pub(super) struct Time {
    sec: u32,
    nsec: u32,
}

impl Time {
    pub(super) fn from_ns(ns: u64) -> Time {
        Time {
            sec: u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Serialize, Clone, Copy)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Vector3 { x, y, z }
    }
}

#[derive(Serialize, Clone, Copy)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

impl Quaternion {
    const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// From swarm's scalar-first [η, q1, q2, q3].
    fn from_scalar_first([w, x, y, z]: [f64; 4]) -> Self {
        Quaternion { x, y, z, w }
    }
}

#[derive(Serialize, Clone, Copy)]
struct Color {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

#[derive(Serialize, Clone, Copy)]
struct Pose {
    position: Vector3,
    orientation: Quaternion,
}

impl Pose {
    fn at(position: [f64; 3]) -> Pose {
        Pose {
            position: position.into(),
            orientation: Quaternion::IDENTITY,
        }
    }
}

/// The name of a vehicle's frame, written without allocating.
#[derive(Clone, Copy)]
pub(super) struct VehicleFrame(pub u32);

impl std::fmt::Display for VehicleFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "vehicle_{}", self.0)
    }
}

impl Serialize for VehicleFrame {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

#[derive(Serialize)]
struct FrameTransform<C> {
    timestamp: Time,
    parent_frame_id: &'static str,
    child_frame_id: C,
    translation: Vector3,
    rotation: Quaternion,
}

/// `/tf`: the fixed `world_enu` → `world` transform, then one per vehicle.
pub(super) struct FrameTransforms<'a> {
    pub timestamp: Time,
    pub states: &'a [VehicleState],
}

impl Serialize for FrameTransforms<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        struct Transforms<'a>(&'a FrameTransforms<'a>);
        impl Serialize for Transforms<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                use serde::ser::SerializeSeq;
                let FrameTransforms { timestamp, states } = *self.0;
                let mut seq = s.serialize_seq(Some(states.len() + 1))?;
                seq.serialize_element(&FrameTransform {
                    timestamp,
                    parent_frame_id: ENU_FRAME,
                    child_frame_id: WORLD_FRAME,
                    translation: [0.0; 3].into(),
                    rotation: NED_IN_ENU,
                })?;
                for v in states {
                    seq.serialize_element(&FrameTransform {
                        timestamp,
                        parent_frame_id: WORLD_FRAME,
                        child_frame_id: VehicleFrame(v.id),
                        translation: v.position.into(),
                        rotation: Quaternion::from_scalar_first(v.attitude),
                    })?;
                }
                seq.end()
            }
        }
        let mut st = s.serialize_struct("FrameTransforms", 1)?;
        st.serialize_field("transforms", &Transforms(self))?;
        st.end()
    }
}

/// `/log`: Foxglove's log message. Levels: 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
#[derive(Serialize)]
pub(super) struct Log<'a> {
    pub timestamp: Time,
    pub level: u8,
    pub message: &'a str,
    pub name: &'a str,
    pub file: &'a str,
    pub line: u32,
}

#[derive(Serialize)]
struct KeyValuePair {
    key: &'static str,
    value: String,
}

#[derive(Serialize)]
struct CubePrimitive {
    pose: Pose,
    size: Vector3,
    color: Color,
}

#[derive(Serialize)]
struct ArrowPrimitive {
    pose: Pose,
    shaft_length: f64,
    shaft_diameter: f64,
    head_length: f64,
    head_diameter: f64,
    color: Color,
}

#[derive(Serialize)]
struct CylinderPrimitive {
    pose: Pose,
    size: Vector3,
    bottom_scale: f64,
    top_scale: f64,
    color: Color,
}

#[derive(Serialize)]
struct TextPrimitive {
    pose: Pose,
    billboard: bool,
    font_size: f64,
    scale_invariant: bool,
    color: Color,
    text: String,
}

/// A primitive kind swarm never draws; always an empty list.
#[derive(Serialize)]
enum Unused {}

#[derive(Serialize)]
struct SceneEntity {
    timestamp: Time,
    frame_id: String,
    id: String,
    lifetime: Time,
    frame_locked: bool,
    metadata: Vec<KeyValuePair>,
    arrows: Vec<ArrowPrimitive>,
    cubes: Vec<CubePrimitive>,
    spheres: Vec<Unused>,
    cylinders: Vec<CylinderPrimitive>,
    lines: Vec<Unused>,
    triangles: Vec<Unused>,
    texts: Vec<TextPrimitive>,
    models: Vec<Unused>,
}

impl SceneEntity {
    fn new(timestamp: Time, frame_id: String, id: String, frame_locked: bool) -> SceneEntity {
        SceneEntity {
            timestamp,
            frame_id,
            id,
            // Zero: the entity stays until replaced or deleted.
            lifetime: Time { sec: 0, nsec: 0 },
            frame_locked,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

/// `/scene`: entities to add (swarm never deletes any).
#[derive(Serialize)]
pub(super) struct SceneUpdate {
    deletions: [Unused; 0],
    entities: Vec<SceneEntity>,
}

/// A distinct colour per vehicle: hues a golden angle apart.
fn vehicle_color(id: u32, alpha: f64) -> Color {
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
    Color {
        r: r + m,
        g: g + m,
        b: b + m,
        a: alpha,
    }
}

/// One entity per vehicle, locked to its frame `vehicle_<id>` (body FRD): a flat
/// 0.3 × 0.3 × 0.05 m box, an arrow along the body x axis (the heading) and its id as a
/// label above it (−z is up in FRD).
pub(super) fn vehicles_scene(timestamp: Time, ids: impl Iterator<Item = u32>) -> SceneUpdate {
    let entities = ids
        .map(|id| {
            let frame = VehicleFrame(id).to_string();
            let mut e = SceneEntity::new(timestamp, frame.clone(), frame, true);
            e.metadata.push(KeyValuePair {
                key: "vehicle",
                value: id.to_string(),
            });
            e.cubes.push(CubePrimitive {
                pose: Pose::at([0.0; 3]),
                size: [0.3, 0.3, 0.05].into(),
                color: vehicle_color(id, 0.9),
            });
            e.arrows.push(ArrowPrimitive {
                pose: Pose::at([0.0, 0.0, -0.03]),
                shaft_length: 0.25,
                shaft_diameter: 0.03,
                head_length: 0.1,
                head_diameter: 0.07,
                color: Color {
                    r: 0.9,
                    g: 0.1,
                    b: 0.1,
                    a: 1.0,
                },
            });
            e.texts.push(TextPrimitive {
                pose: Pose::at([0.0, 0.0, -0.25]),
                billboard: true,
                font_size: 14.0,
                scale_invariant: true,
                color: Color {
                    r: 1.0,
                    g: 1.0,
                    b: 1.0,
                    a: 1.0,
                },
                text: id.to_string(),
            });
            e
        })
        .collect();
    SceneUpdate {
        deletions: [],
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
    timestamp: Time,
    obstacles: impl Iterator<Item = &'a VerticalCylinder>,
) -> SceneUpdate {
    let entities = obstacles
        .enumerate()
        .map(|(n, o)| {
            let mut e = SceneEntity::new(
                timestamp,
                WORLD_FRAME.to_owned(),
                format!("obstacle_{n}"),
                false,
            );
            let mut value = String::new();
            let _ = write!(value, "radius {} m, height {} m", o.radius_m, o.height_m);
            e.metadata.push(KeyValuePair {
                key: "obstacle",
                value,
            });
            let [x, y] = o.centre_m;
            e.cylinders.push(CylinderPrimitive {
                // Standing on the ground z = 0 and reaching up to z = −height.
                pose: Pose::at([x, y, -o.height_m / 2.0]),
                size: [2.0 * o.radius_m, 2.0 * o.radius_m, o.height_m].into(),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Color {
                    r: 0.55,
                    g: 0.55,
                    b: 0.6,
                    a: 0.8,
                },
            });
            e
        })
        .collect();
    SceneUpdate {
        deletions: [],
        entities,
    }
}

fn time_schema(title: &str, description: &str) -> Value {
    json!({
        "type": "object",
        "title": title,
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 },
        },
        "required": ["sec", "nsec"],
        "description": description,
    })
}

fn fields(title: &str, names: &[&str], ty: &str) -> Value {
    let properties: serde_json::Map<String, Value> = names
        .iter()
        .map(|n| ((*n).to_owned(), json!({ "type": ty })))
        .collect();
    json!({ "title": title, "type": "object", "properties": properties, "required": names })
}

fn vector3() -> Value {
    fields("foxglove.Vector3", &["x", "y", "z"], "number")
}

fn quaternion() -> Value {
    fields("foxglove.Quaternion", &["x", "y", "z", "w"], "number")
}

fn color() -> Value {
    fields("foxglove.Color", &["r", "g", "b", "a"], "number")
}

fn pose() -> Value {
    json!({
        "title": "foxglove.Pose",
        "type": "object",
        "properties": { "position": vector3(), "orientation": quaternion() },
        "required": ["position", "orientation"],
    })
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<&String> = properties.as_object().expect("properties").keys().collect();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

fn array_of(items: Value) -> Value {
    json!({ "type": "array", "items": items })
}

/// Schema of `/tf`.
pub(super) fn frame_transforms_schema() -> Value {
    let transform = object(
        "foxglove.FrameTransform",
        "A transform between two reference frames in 3D space",
        json!({
            "timestamp": time_schema("time", "Timestamp of transform"),
            "parent_frame_id": { "type": "string" },
            "child_frame_id": { "type": "string" },
            "translation": vector3(),
            "rotation": quaternion(),
        }),
    );
    object(
        "foxglove.FrameTransforms",
        "An array of FrameTransform messages",
        json!({ "transforms": array_of(transform) }),
    )
}

/// Schema of `/log`.
pub(super) fn log_schema() -> Value {
    let level = |title: &str, value: u8| json!({ "title": title, "const": value });
    object(
        "foxglove.Log",
        "A log message",
        json!({
            "timestamp": time_schema("time", "Timestamp of log message"),
            "level": {
                "title": "foxglove.LogLevel",
                "oneOf": [
                    level("UNKNOWN", 0), level("DEBUG", 1), level("INFO", 2),
                    level("WARNING", 3), level("ERROR", 4), level("FATAL", 5),
                ],
            },
            "message": { "type": "string" },
            "name": { "type": "string", "description": "Process or node name" },
            "file": { "type": "string" },
            "line": { "type": "integer", "minimum": 0 },
        }),
    )
}

/// Schema of `/scene`: full detail for the primitives swarm draws (cubes, arrows,
/// cylinders, texts); the others are lists swarm leaves empty.
pub(super) fn scene_update_schema() -> Value {
    let cube = object(
        "foxglove.CubePrimitive",
        "A cube or rectangular prism",
        json!({ "pose": pose(), "size": vector3(), "color": color() }),
    );
    let arrow = object(
        "foxglove.ArrowPrimitive",
        "An arrow; identity orientation points along +x",
        json!({
            "pose": pose(),
            "shaft_length": { "type": "number" },
            "shaft_diameter": { "type": "number" },
            "head_length": { "type": "number" },
            "head_diameter": { "type": "number" },
            "color": color(),
        }),
    );
    let cylinder = object(
        "foxglove.CylinderPrimitive",
        "A cylinder, its axis along z",
        json!({
            "pose": pose(),
            "size": vector3(),
            "bottom_scale": { "type": "number" },
            "top_scale": { "type": "number" },
            "color": color(),
        }),
    );
    let text = object(
        "foxglove.TextPrimitive",
        "A text label",
        json!({
            "pose": pose(),
            "billboard": { "type": "boolean" },
            "font_size": { "type": "number" },
            "scale_invariant": { "type": "boolean" },
            "color": color(),
            "text": { "type": "string" },
        }),
    );
    let unused = || array_of(json!({ "type": "object" }));
    let entity = object(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene",
        json!({
            "timestamp": time_schema("time", "Timestamp of the entity"),
            "frame_id": { "type": "string" },
            "id": { "type": "string" },
            "lifetime": time_schema("duration", "Zero: visible until replaced or deleted"),
            "frame_locked": { "type": "boolean" },
            "metadata": array_of(fields("foxglove.KeyValuePair", &["key", "value"], "string")),
            "arrows": array_of(arrow),
            "cubes": array_of(cube),
            "spheres": unused(),
            "cylinders": array_of(cylinder),
            "lines": unused(),
            "triangles": unused(),
            "texts": array_of(text),
            "models": unused(),
        }),
    );
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        json!({
            "timestamp": time_schema("time", "Only matching entities earlier than this are deleted"),
            "type": { "oneOf": [{ "title": "MATCHING_ID", "const": 0 }, { "title": "ALL", "const": 1 }] },
            "id": { "type": "string" },
        }),
    );
    object(
        "foxglove.SceneUpdate",
        "An update to the entities displayed in a 3D scene",
        json!({ "deletions": array_of(deletion), "entities": array_of(entity) }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rotates `p` by the unit quaternion `q` (x, y, z, w): p' = q p q*.
    fn rotate(q: Quaternion, p: [f64; 3]) -> [f64; 3] {
        let u = [q.x, q.y, q.z];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let t = cross(u, p).map(|c| 2.0 * c);
        let ut = cross(u, t);
        [0, 1, 2].map(|i| p[i] + q.w * t[i] + ut[i])
    }

    #[test]
    fn ned_in_enu_maps_north_east_down_to_east_north_up() {
        let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        // North is ENU's +y, east its +x, down its −z.
        assert!(close(rotate(NED_IN_ENU, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        assert!(close(rotate(NED_IN_ENU, [0.0, 1.0, 0.0]), [1.0, 0.0, 0.0]));
        assert!(close(rotate(NED_IN_ENU, [0.0, 0.0, 1.0]), [0.0, 0.0, -1.0]));
        // A vehicle 10 m up (z = −10 in NED) is at +10 m in the z-up view.
        assert!(close(
            rotate(NED_IN_ENU, [5.0, 2.0, -10.0]),
            [2.0, 5.0, 10.0]
        ));
    }

    #[test]
    fn time_splits_nanoseconds() {
        let t = Time::from_ns(12_345_678_901);
        assert_eq!((t.sec, t.nsec), (12, 345_678_901));
    }
}

//! The native scene file format, version `godhs-scene/1`: raw serde types, exactly as written.
//!
//! These types only say what the JSON looks like; [`mod@crate::validate`] turns them into the model
//! and checks every invariant. Every struct denies unknown fields, so a misspelt key is an error,
//! not a silently ignored value. `godhs scene schema` prints the JSON Schema generated from these
//! types; the copy committed at `schema/scene.schema.json` is checked against the code by a test.
//!
//! Units: metres and radians; right-handed frame, z up, the floor at z = 0. Points on the floor
//! are `[x, y]`, points in space `[x, y, z]`, poses `{x, y, yaw_rad}` with the yaw
//! counter-clockwise from +x.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::model::{DoorKind, Feature};

/// The format tag every file carries.
pub const FORMAT: &str = "godhs-scene/1";

/// A whole scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    /// Always `"godhs-scene/1"`.
    pub format: String,
    /// A short name for the scene.
    pub name: String,
    /// Where the scene came from (free text, for example an import's source and index).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Where the robot's base starts.
    pub robot_start: RawPose,
    /// Rooms with their ground-truth types and floor polygons.
    pub rooms: Vec<RawRoom>,
    /// Wall segments. When absent, walls are derived from the room polygons: every polygon edge
    /// becomes a wall, edges shared by two rooms become one wall between them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub walls: Option<Vec<RawWall>>,
    /// Doors and open passages; each lies on a wall that borders the rooms it joins.
    #[serde(default)]
    pub doors: Vec<RawDoor>,
    /// Furniture and appliances.
    pub carriers: Vec<RawCarrier>,
    /// Small objects on or in carriers (ground truth).
    #[serde(default)]
    pub items: Vec<RawItem>,
}

/// A planar pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPose {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Yaw in radians, counter-clockwise from +x.
    pub yaw_rad: f64,
}

/// A room.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRoom {
    /// Unique room id.
    pub id: String,
    /// Ground-truth room type, for example `kitchen` or `LivingRoom`.
    #[serde(rename = "type")]
    pub room_type: String,
    /// Floor polygon `[[x, y], ...]`, either orientation, not closed (the last vertex is joined
    /// to the first), simple, at least 3 vertices.
    pub polygon: Vec<[f64; 2]>,
}

/// Wall thickness when a file gives none, in metres.
pub const DEFAULT_WALL_THICKNESS_M: f64 = 0.1;
/// Wall height when a file gives none, in metres.
pub const DEFAULT_WALL_HEIGHT_M: f64 = 2.5;

fn default_wall_thickness() -> f64 {
    DEFAULT_WALL_THICKNESS_M
}

fn default_wall_height() -> f64 {
    DEFAULT_WALL_HEIGHT_M
}

/// A wall segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawWall {
    /// Unique wall id.
    pub id: String,
    /// One end of the centre line `[x, y]`.
    pub start: [f64; 2],
    /// The other end `[x, y]`.
    pub end: [f64; 2],
    /// Thickness in metres (default 0.1).
    #[serde(default = "default_wall_thickness")]
    pub thickness_m: f64,
    /// Height in metres (default 2.5).
    #[serde(default = "default_wall_height")]
    pub height_m: f64,
}

fn default_door_kind() -> DoorKind {
    DoorKind::Doorway
}

/// A door or open passage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawDoor {
    /// Unique door id.
    pub id: String,
    /// The rooms it joins: one id for a door to the outside, two otherwise.
    pub rooms: Vec<String>,
    /// Centre of the opening `[x, y]`, on a wall.
    pub center: [f64; 2],
    /// Clear width in metres.
    pub width_m: f64,
    /// `doorway` (default) or `open_passage`.
    #[serde(default = "default_door_kind")]
    pub kind: DoorKind,
}

/// A carrier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCarrier {
    /// Unique carrier id.
    pub id: String,
    /// The label a detector reports, for example `fridge`.
    pub label: String,
    /// The room it stands in.
    pub room: String,
    /// Footprint centre and yaw; local +x points out of the front.
    pub pose: RawPose,
    /// `[depth along local x, width along local y, height]` in metres.
    pub size_m: [f64; 3],
    /// Height of the box's underside above the floor in metres (default 0).
    #[serde(default)]
    pub elevation_m: f64,
    /// Whether doors or drawers hide the inside until opened.
    pub openable: bool,
    /// The regions it has: any of `top`, `bottom`, `sides`, `inside`, each at most once.
    pub features: Vec<Feature>,
}

/// An item.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawItem {
    /// Unique item id.
    pub id: String,
    /// Type label, for example `orange`.
    pub label: String,
    /// The carrier it rests on or in.
    pub carrier: String,
    /// The carrier's region it is in; one of the carrier's features.
    pub feature: Feature,
    /// Centre `[x, y, z]` in metres.
    pub position: [f64; 3],
    /// Axis-aligned size `[x, y, z]` in metres (default 0.1 on each axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_m: Option<[f64; 3]>,
}

/// The JSON Schema of the scene file format, pretty-printed, with a trailing newline.
pub fn scene_schema_json() -> String {
    let schema = schemars::schema_for!(RawScene);
    let mut s = serde_json::to_string_pretty(&schema).unwrap_or_default();
    s.push('\n');
    s
}

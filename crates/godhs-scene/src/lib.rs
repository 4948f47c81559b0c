//! # godhs-scene: the household scene model of GODHS
//!
//! Every part of godhs stands on one model of a household scene that follows the paper's
//! hierarchy, scene -> room -> carrier -> feature -> item (GODHS paper, Sec. III):
//!
//! - `model`: the validated domain types. A [`Scene`] splits, by type, into its [`Layout`]
//!   (what exists and may be sensed) and its [`GroundTruth`] (room types, item placements: what a
//!   searcher must never read).
//! - `raw`: the native JSON file format (`godhs-scene/1`) as serde types, with a JSON Schema.
//! - `validate`: raw -> model, collecting every problem with its file, JSON path and fix.
//! - `procthor`: import of real ProcTHOR houses.
//! - `generate`: a seeded generator of varied, valid flats.
//! - `geom`: the planar geometry validation needs. Units are metres and radians, the frame
//!   right-handed with z up.
//!
//! ```
//! use godhs_scene::{scene_from_str, Feature};
//!
//! let text = r#"{
//!   "format": "godhs-scene/1", "name": "one room",
//!   "robot_start": {"x": 1.0, "y": 1.0, "yaw_rad": 0.0},
//!   "rooms": [{"id": "k", "type": "kitchen", "polygon": [[0,0],[4,0],[4,3],[0,3]]}],
//!   "carriers": [{"id": "fridge", "label": "fridge", "room": "k",
//!                 "pose": {"x": 3.6, "y": 1.5, "yaw_rad": 3.14159},
//!                 "size_m": [0.7, 0.8, 1.8], "openable": true,
//!                 "features": ["top", "sides", "inside"]}],
//!   "items": [{"id": "orange", "label": "orange", "carrier": "fridge",
//!              "feature": "inside", "position": [3.6, 1.5, 1.0]}]
//! }"#;
//! let scene = scene_from_str(text, "example.json").unwrap();
//! assert_eq!(scene.layout().rooms.len(), 1);
//! assert_eq!(scene.layout().walls.len(), 4); // derived from the polygon
//! assert_eq!(scene.ground_truth().items[0].feature, Feature::Inside);
//! ```

mod error;
mod generate;
mod geom;
mod load;
mod model;
mod procthor;
mod raw;
mod validate;
mod walls;

pub use error::{Issue, SceneError};
pub use geom::{Point2, Point3, Pose2};
pub use load::{load_scene, parse_raw, raw_to_json, scene_from_str, to_raw};
pub use model::{
    Carrier, CarrierId, Door, DoorId, DoorKind, Feature, FeatureSet, GroundTruth, Item, ItemId,
    Layout, Room, RoomId, Scene, Wall, WallId,
};
pub use raw::{scene_schema_json, RawScene, FORMAT};
pub use validate::validate;

pub use error::pointer;
pub use generate::{generate_raw, GenerateConfig};
pub use geom::{
    distance_to_boundary, distance_to_segment, first_self_intersection, normalize_angle,
    point_in_polygon, polygon_area, polygon_centroid, segments_intersect, signed_area2,
    signed_distance, simplify_polygon,
};
pub use load::read_text;
pub use procthor::{
    feature_of, house_to_raw, import_house, read_house_line, structural_features, unit_for,
    AssetDatabase, AssetInfo, ImportReport, PtVec3, SizeRule, BUILT_IN_DRAWERS, FOOTPRINT_SLACK_M,
    OPENABLE_WORDS, OPEN_INTERIORS, SEATS_AND_BEDS,
};
pub use raw::{
    RawCarrier, RawDoor, RawItem, RawPose, RawRoom, RawWall, DEFAULT_WALL_HEIGHT_M,
    DEFAULT_WALL_THICKNESS_M,
};
pub use validate::limits;
pub use walls::{derive_walls, DerivedWall};

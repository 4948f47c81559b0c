//! The validated scene model: the five levels of the GODHS hierarchy (scene -> room -> carrier ->
//! feature -> item, paper Sec. III).
//!
//! A [`Scene`] has two halves, split by type so that code cannot read hidden state by accident:
//!
//! - [`Layout`]: what exists physically and what sensors may reveal: room floor polygons (without
//!   their types), walls, doors, carriers (furniture and appliances, with the label a detector
//!   would give them), and the robot's start pose.
//! - [`GroundTruth`]: what a searcher must never read: the room types and every item with its
//!   carrier, feature and position. Only the simulator (to render sensor data) and the evaluation
//!   (to score a search) take it, through [`Scene::ground_truth`].
//!
//! Every value here has been validated (see [`mod@crate::validate`]): numbers are finite, ids are
//! unique, references resolve, polygons are simple and counter-clockwise, carriers stand in their
//! room, items rest on or in their carrier.

use std::collections::BTreeMap;
use std::fmt;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::geom::{Point2, Point3, Pose2};

macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub String);

        impl $name {
            /// The id as written in the scene file.
            pub fn as_str(&self) -> &str {
                &self.0
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(&self.0)
            }
        }

        impl From<&str> for $name {
            fn from(s: &str) -> Self {
                Self(s.to_owned())
            }
        }
    };
}

id_type!(
    /// Identifies a room within a scene.
    RoomId
);
id_type!(
    /// Identifies a wall within a scene.
    WallId
);
id_type!(
    /// Identifies a door (or an open passage) within a scene.
    DoorId
);
id_type!(
    /// Identifies a carrier within a scene.
    CarrierId
);
id_type!(
    /// Identifies an item within a scene.
    ItemId
);

/// A searchable region of a carrier (paper Sec. III-A: F = {top, bottom, sides, inside}).
///
/// - `Top`: the upper, upward-facing surfaces (a table top, a bed's mattress, a sofa's seat).
/// - `Bottom`: the floor area under the carrier and its lowest, open shelf (paper eq. 6).
/// - `Sides`: the vertical faces and whatever hangs on them (eq. 5).
/// - `Inside`: the interior: behind a door or in a drawer when the carrier is openable, an open
///   compartment (a shelf between the top and the bottom) otherwise.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Feature {
    /// Upward-facing surfaces.
    Top,
    /// Under the carrier and its lowest open shelf.
    Bottom,
    /// Vertical faces.
    Sides,
    /// The interior.
    Inside,
}

impl Feature {
    /// All features in the paper's order.
    pub const ALL: [Feature; 4] = [Feature::Top, Feature::Bottom, Feature::Sides, Feature::Inside];

    /// The lowercase name used in files, prompts and traces.
    pub const fn as_str(self) -> &'static str {
        match self {
            Feature::Top => "top",
            Feature::Bottom => "bottom",
            Feature::Sides => "sides",
            Feature::Inside => "inside",
        }
    }

    /// Parses the lowercase name.
    pub fn parse(s: &str) -> Option<Feature> {
        Feature::ALL.into_iter().find(|f| f.as_str() == s)
    }

    const fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

impl fmt::Display for Feature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A set of features, iterated in the paper's order (top, bottom, sides, inside).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct FeatureSet(u8);

impl FeatureSet {
    /// The empty set.
    pub const EMPTY: FeatureSet = FeatureSet(0);

    /// Whether `f` is in the set.
    pub const fn contains(self, f: Feature) -> bool {
        self.0 & f.bit() != 0
    }

    /// Adds `f`.
    pub fn insert(&mut self, f: Feature) {
        self.0 |= f.bit();
    }

    /// The number of features in the set.
    pub const fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether the set is empty.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The features in the paper's order.
    pub fn iter(self) -> impl Iterator<Item = Feature> {
        Feature::ALL.into_iter().filter(move |f| self.contains(*f))
    }
}

impl FromIterator<Feature> for FeatureSet {
    fn from_iter<T: IntoIterator<Item = Feature>>(iter: T) -> Self {
        let mut s = FeatureSet::EMPTY;
        for f in iter {
            s.insert(f);
        }
        s
    }
}

/// A room: an area of floor bounded by a simple polygon. Its type is ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    /// The room's id.
    pub id: RoomId,
    /// Floor polygon, counter-clockwise, in metres; simple and of positive area.
    pub polygon: Vec<Point2>,
}

/// A straight wall segment; carriers and the robot cannot pass it except through its doors.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// The wall's id.
    pub id: WallId,
    /// One end of the wall's centre line.
    pub start: Point2,
    /// The other end.
    pub end: Point2,
    /// Thickness in metres, centred on the segment.
    pub thickness_m: f64,
    /// Height in metres.
    pub height_m: f64,
    /// The rooms whose boundary the wall lies on (one for an outside wall, two between rooms),
    /// sorted.
    pub rooms: Vec<RoomId>,
}

impl Wall {
    /// Length of the centre line in metres.
    pub fn length_m(&self) -> f64 {
        self.start.distance(self.end)
    }
}

/// What kind of opening a door is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DoorKind {
    /// A doorway or door leaf that the robot passes (modelled as always open).
    Doorway,
    /// A wall-less boundary between two rooms of an open floor plan, as wide as the wall.
    OpenPassage,
}

/// A gap in a wall through which the robot can pass.
#[derive(Debug, Clone, PartialEq)]
pub struct Door {
    /// The door's id.
    pub id: DoorId,
    /// What kind of opening it is.
    pub kind: DoorKind,
    /// The wall the door is cut into.
    pub wall: WallId,
    /// Centre of the opening on the wall's centre line.
    pub center: Point2,
    /// Clear width in metres.
    pub width_m: f64,
    /// The rooms it joins: one room for a door to the outside, two otherwise, sorted.
    pub rooms: Vec<RoomId>,
}

/// A carrier: furniture or an appliance that can hold items (paper's "carrier" level).
///
/// Geometry is an oriented box: `pose` places the centre of its footprint and its yaw; the local
/// +x axis points out of the carrier's front (where its doors and drawers open), `size_m` is
/// `[depth along local x, width along local y, height]`, and the box spans heights
/// `elevation_m ..= elevation_m + size_m[2]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Carrier {
    /// The carrier's id.
    pub id: CarrierId,
    /// The object label a detector reports (for example `Fridge`, `coffee table`).
    pub label: String,
    /// The room it stands in.
    pub room: RoomId,
    /// Footprint centre and orientation.
    pub pose: Pose2,
    /// `[depth, width, height]` in metres.
    pub size_m: [f64; 3],
    /// Height of the box's underside above the floor, in metres (0 for things on the floor).
    pub elevation_m: f64,
    /// Whether it has doors or drawers that hide its inside until opened.
    pub openable: bool,
    /// The regions it physically has.
    pub features: FeatureSet,
}

impl Carrier {
    /// Height of the top of the box above the floor, in metres.
    pub fn top_z_m(&self) -> f64 {
        self.elevation_m + self.size_m[2]
    }

    /// The four corners of the footprint, counter-clockwise.
    pub fn footprint(&self) -> [Point2; 4] {
        let (hx, hy) = (self.size_m[0] / 2.0, self.size_m[1] / 2.0);
        [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
            .map(|(x, y)| self.pose.transform(Point2::new(x, y)))
    }

    /// A point in the carrier's local frame (origin at the footprint centre on the floor).
    pub fn to_local(&self, p: Point3) -> Point3 {
        let l = self.pose.inverse_transform(p.xy());
        Point3::new(l.x, l.y, p.z)
    }
}

/// An item: a small object resting on or in a carrier. All of it is ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// The item's id.
    pub id: ItemId,
    /// Its type label (for example `orange`, `CellPhone`, `ObjaAvocado`).
    pub label: String,
    /// The carrier it rests on or in.
    pub carrier: CarrierId,
    /// The region of the carrier it is in.
    pub feature: Feature,
    /// Centre of the item, in metres.
    pub position: Point3,
    /// Axis-aligned size `[x, y, z]` in metres.
    pub size_m: [f64; 3],
}

/// What exists physically and may be revealed by sensors.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Rooms, in file order.
    pub rooms: Vec<Room>,
    /// Walls, in file order (or derived from the room polygons).
    pub walls: Vec<Wall>,
    /// Doors and open passages.
    pub doors: Vec<Door>,
    /// Carriers.
    pub carriers: Vec<Carrier>,
    /// Where the robot's base starts.
    pub robot_start: Pose2,
}

impl Layout {
    /// The room with this id.
    pub fn room(&self, id: &RoomId) -> Option<&Room> {
        self.rooms.iter().find(|r| &r.id == id)
    }

    /// The carrier with this id.
    pub fn carrier(&self, id: &CarrierId) -> Option<&Carrier> {
        self.carriers.iter().find(|c| &c.id == id)
    }

    /// The carriers standing in a room, in file order.
    pub fn carriers_in<'a>(&'a self, room: &'a RoomId) -> impl Iterator<Item = &'a Carrier> + 'a {
        self.carriers.iter().filter(move |c| &c.room == room)
    }

    /// The number of searchable (carrier, feature) regions: the item-level search units.
    pub fn feature_count(&self) -> usize {
        self.carriers.iter().map(|c| c.features.len()).sum()
    }
}

/// Hidden state: what a searcher must find out, never read.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruth {
    /// The true type of every room (for example `Kitchen`).
    pub room_types: BTreeMap<RoomId, String>,
    /// Every item.
    pub items: Vec<Item>,
}

impl GroundTruth {
    /// The items of a given label (exact match).
    pub fn items_labelled<'a>(&'a self, label: &'a str) -> impl Iterator<Item = &'a Item> + 'a {
        self.items.iter().filter(move |i| i.label == label)
    }
}

/// A validated household scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    name: String,
    layout: Layout,
    truth: GroundTruth,
}

impl Scene {
    /// Assembles a scene. Crate-private: scenes come out of validation only.
    pub(crate) fn from_parts(name: String, layout: Layout, truth: GroundTruth) -> Self {
        Self { name, layout, truth }
    }

    /// The scene's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// What exists physically and may be sensed.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Hidden state: room types and item placements. Only the simulator and the evaluation call
    /// this; a searcher that does is cheating.
    pub fn ground_truth(&self) -> &GroundTruth {
        &self.truth
    }
}

//! Import of real ProcTHOR houses (raw AI2-THOR house JSON, one house per line of a JSONL file).
//!
//! ProcTHOR is y-up and left-handed (Unity): the floor spans x and z. We map a ProcTHOR point
//! `(x, y, z)` to `(x, z, y)`, which is right-handed with z up. A ProcTHOR yaw of `theta` degrees
//! about +y turns the object's local +z (its front) towards world `(sin theta, cos theta)` in our
//! x/y, so our yaw, whose local +x is the front, is `pi/2 - theta` (the same for the agent).
//!
//! What becomes what:
//! - `rooms[*].floorPolygon` -> room polygons; `roomType` -> ground-truth room type.
//! - `walls` -> walls: the bottom edge of each wall polygon; the copies ProcTHOR keeps for each
//!   side of a shared wall are merged. Walls marked `empty` (open floor plans) stay walls for
//!   mapping purposes but get an [`DoorKind::OpenPassage`] as wide as the wall.
//! - `doors` -> doorways: `holePolygon[0..2].x` are offsets along `wall0` from its first polygon
//!   vertex; the centre is their mean, the width their difference; `room0 == room1` marks a door
//!   to the outside.
//! - top-level `objects` -> carriers: label `objectType`, room = the room polygon containing the
//!   centre (nearest room otherwise), box from the asset database (ProcTHOR positions are box
//!   centres, so the underside is at `y - height / 2`). See [`SizeRule`] for assets that the
//!   database lacks (all Objaverse `Obja*` assets).
//! - `children` -> items, with the feature from [`feature_of`].
//! - `metadata.agent` -> the robot's start pose.
//!
//! Openable: the asset database's `CanOpen`, or a type whose ProcTHOR asset has built-in drawers
//! or doors though the database does not say so ([`BUILT_IN_DRAWERS`]), or, for assets missing
//! from the database, a label naming a cabinet-like thing ([`OPENABLE_WORDS`]).
//!
//! These rules describe ground-truth geometry only; no reasoner may use them as knowledge.

use std::collections::BTreeMap;
use std::io::BufRead;
use std::path::Path;

use serde::Deserialize;

use crate::error::SceneError;
use crate::geom::{point_in_polygon, signed_distance, simplify_polygon, Point2, Pose2};
use crate::model::{DoorKind, Feature, FeatureSet, Scene};
use crate::raw::{RawCarrier, RawDoor, RawItem, RawPose, RawRoom, RawScene, RawWall, FORMAT};
use crate::validate::validate;

/// A vector as ProcTHOR writes it.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct PtVec3 {
    /// x.
    pub x: f64,
    /// y (up).
    pub y: f64,
    /// z.
    pub z: f64,
}

impl PtVec3 {
    fn floor(self) -> Point2 {
        Point2::new(self.x, self.z)
    }
}

#[derive(Debug, Deserialize)]
struct PtHouse {
    rooms: Vec<PtRoom>,
    #[serde(default)]
    doors: Vec<PtDoor>,
    #[serde(default)]
    walls: Vec<PtWall>,
    #[serde(default)]
    objects: Vec<PtObject>,
    metadata: PtMetadata,
}

#[derive(Debug, Deserialize)]
struct PtRoom {
    id: String,
    #[serde(rename = "roomType")]
    room_type: String,
    #[serde(rename = "floorPolygon")]
    floor_polygon: Vec<PtVec3>,
}

#[derive(Debug, Deserialize)]
struct PtWall {
    id: String,
    polygon: Vec<PtVec3>,
    #[serde(default)]
    empty: bool,
}

#[derive(Debug, Deserialize)]
struct PtDoor {
    id: String,
    room0: String,
    room1: String,
    wall0: String,
    #[serde(rename = "holePolygon")]
    hole_polygon: Vec<PtVec3>,
}

#[derive(Debug, Deserialize)]
struct PtObject {
    id: String,
    #[serde(rename = "assetId")]
    asset_id: String,
    #[serde(rename = "objectType")]
    object_type: String,
    position: PtVec3,
    rotation: PtVec3,
    #[serde(default, deserialize_with = "null_as_empty")]
    children: Vec<PtObject>,
}

fn null_as_empty<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<PtObject>, D::Error> {
    Ok(Option::<Vec<PtObject>>::deserialize(d)?.unwrap_or_default())
}

#[derive(Debug, Deserialize)]
struct PtMetadata {
    agent: PtAgent,
}

#[derive(Debug, Deserialize)]
struct PtAgent {
    position: PtVec3,
    rotation: PtVec3,
}

#[derive(Debug, Deserialize)]
struct PtAsset {
    #[serde(rename = "assetId")]
    asset_id: String,
    #[serde(rename = "boundingBox")]
    bounding_box: PtVec3,
    #[serde(default, rename = "secondaryProperties")]
    secondary_properties: Vec<String>,
}

/// What the importer needs of one asset: its box (ProcTHOR axes) and whether it opens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssetInfo {
    /// Bounding box size in ProcTHOR axes (x, y up, z).
    pub size: PtVec3,
    /// Whether the database lists `CanOpen`.
    pub can_open: bool,
}

/// The ProcTHOR asset database: box size and openability by asset id.
#[derive(Debug, Clone, Default)]
pub struct AssetDatabase {
    assets: BTreeMap<String, AssetInfo>,
}

impl AssetDatabase {
    /// Parses the database JSON (`{objectType: [{assetId, boundingBox, ...}, ...], ...}`).
    pub fn from_json(text: &str, file: &str) -> Result<Self, SceneError> {
        let mut de = serde_json::Deserializer::from_str(text);
        let parsed: BTreeMap<String, Vec<PtAsset>> = serde_path_to_error::deserialize(&mut de)
            .map_err(|e| {
                pt_parse_error(file, 0, crate::load::json_pointer_of(e.path()), e.inner())
            })?;
        let mut assets = BTreeMap::new();
        for list in parsed.into_values() {
            for a in list {
                let b = a.bounding_box;
                if ![b.x, b.y, b.z].iter().all(|v| v.is_finite() && *v >= 0.0) {
                    continue;
                }
                assets.insert(
                    a.asset_id,
                    AssetInfo {
                        size: b,
                        can_open: a.secondary_properties.iter().any(|p| p == "CanOpen"),
                    },
                );
            }
        }
        Ok(Self { assets })
    }

    /// Reads the database file.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let text = crate::load::read_text(path)?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// The asset with this id.
    pub fn get(&self, asset_id: &str) -> Option<AssetInfo> {
        self.assets.get(asset_id).copied()
    }

    /// The number of assets.
    pub fn len(&self) -> usize {
        self.assets.len()
    }

    /// Whether the database is empty.
    pub fn is_empty(&self) -> bool {
        self.assets.is_empty()
    }
}

/// Types whose ProcTHOR assets have drawers or doors built in, though the asset database does
/// not list `CanOpen` for them.
pub const BUILT_IN_DRAWERS: &[&str] = &["Dresser"];

/// Words that, in the label of an asset missing from the database, mark it as openable.
pub const OPENABLE_WORDS: &[&str] = &[
    "cabinet",
    "cupboard",
    "closet",
    "wardrobe",
    "drawer",
    "dresser",
    "bureau",
    "commode",
    "chest",
    "locker",
    "refrigerator",
    "fridge",
    "safe",
    "trunk",
    "suitcase",
    "toolbox",
    "cooler",
    "washer",
    "microwave",
    "oven",
];

/// Labels of carriers whose support surface lies inside their box (a mattress below a
/// headboard, a seat below a backrest): items resting there count as on `top`.
pub const SEATS_AND_BEDS: &[&str] = &["Bed", "Sofa", "ArmChair", "Chair", "Stool", "DogBed"];

/// Labels of carriers with an open interior reachable without opening anything (a basin, a
/// bin, shelves): items below their top count as `inside`.
pub const OPEN_INTERIORS: &[&str] =
    &["Sink", "Bathtub", "GarbageCan", "LaundryHamper", "Box", "ShelvingUnit", "Shelf", "TVStand"];

/// How the box of an asset missing from the database is chosen (documented rule).
///
/// ProcTHOR places a floor-standing object with its centre at half its height, so an object whose
/// centre is below [`SizeRule::WALL_MOUNT_Y_M`] is taken to stand on the floor: its height is
/// twice the centre height (within 0.05 to 2.0 m) and its footprint a square with side equal to
/// the height (within 0.3 to 1.0 m). An object centred higher is taken to hang on a wall (the
/// paintings, posters and clocks among the Obja assets): a panel of
/// [`SizeRule::PANEL_M`] (depth, width, height) centred on its position. ProcTHOR places every
/// object inside its room, so a floor-standing footprint is then shrunk (both sides alike, to no
/// less than 20%) until it lies inside the room polygon with 1 cm to spare.
#[derive(Debug, Clone, Copy)]
pub struct SizeRule;

impl SizeRule {
    /// Centre height above which an unknown asset is taken to hang on a wall.
    pub const WALL_MOUNT_Y_M: f64 = 1.0;
    /// The panel size of a wall-mounted unknown asset.
    pub const PANEL_M: [f64; 3] = [0.08, 0.6, 0.6];
    /// Default size of an unknown item that does not rest on a top surface.
    pub const ITEM_M: f64 = 0.15;

    /// `(size_m [depth, width, height], elevation_m)` for an unknown carrier centred at `y_up`.
    pub fn carrier(y_up: f64) -> ([f64; 3], f64) {
        if y_up < Self::WALL_MOUNT_Y_M {
            let h = (2.0 * y_up).clamp(0.05, 2.0);
            let side = h.clamp(0.3, 1.0);
            ([side, side, h], 0.0)
        } else {
            let p = Self::PANEL_M;
            (p, (y_up - p[2] / 2.0).max(0.0))
        }
    }
}

/// Lateral slack, in metres, within which an item still counts as over its carrier's footprint.
pub const FOOTPRINT_SLACK_M: f64 = 0.02;

/// The feature of an item relative to its carrier (documented rule, applied in this order):
///
/// 1. centre more than [`FOOTPRINT_SLACK_M`] outside the footprint: `sides`;
/// 2. centre at or above the box top (less the slack): `top`;
/// 3. a seat or bed ([`SEATS_AND_BEDS`]) with the centre in the upper 70% of the box: `top`;
/// 4. an openable carrier, or one with an open interior ([`OPEN_INTERIORS`]): `inside`;
/// 5. centre within the lowest quarter of the box (at least 0.15 m): `bottom`;
/// 6. otherwise: `inside` (an open compartment between top and bottom).
pub fn feature_of(
    local_xy: Point2,
    z: f64,
    half_extent: (f64, f64),
    elevation_m: f64,
    height_m: f64,
    label: &str,
    openable: bool,
) -> Feature {
    let out = (local_xy.x.abs() - half_extent.0).max(local_xy.y.abs() - half_extent.1);
    let top = elevation_m + height_m;
    if out > FOOTPRINT_SLACK_M {
        Feature::Sides
    } else if z >= top - FOOTPRINT_SLACK_M
        || (SEATS_AND_BEDS.contains(&label) && z >= elevation_m + 0.3 * height_m)
    {
        Feature::Top
    } else if openable || OPEN_INTERIORS.contains(&label) {
        Feature::Inside
    } else if z - elevation_m < (0.25 * height_m).max(0.15) {
        Feature::Bottom
    } else {
        Feature::Inside
    }
}

/// Counts of one import, for reports.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ImportReport {
    /// Rooms imported.
    pub rooms: usize,
    /// Carriers imported (top-level objects).
    pub carriers: usize,
    /// Items imported (children).
    pub items: usize,
    /// Carriers sized by [`SizeRule`] because the database lacks their asset.
    pub carriers_sized_by_rule: usize,
    /// Items sized by default because the database lacks their asset.
    pub items_sized_by_rule: usize,
    /// Items per feature, in the paper's order (after [`unit_for`]).
    pub items_per_feature: BTreeMap<Feature, usize>,
    /// Items whose place by [`feature_of`] is a feature their carrier's structure does not offer,
    /// given the nearest one it does ([`unit_for`]).
    pub items_off_unit: usize,
    /// Carriers holding such items: the carriers whose feature list an importer that took
    /// features from the items would have extended.
    pub carriers_with_items_off_unit: usize,
    /// Doors (doorways and open passages).
    pub doors: usize,
}

/// The features a carrier offers by its structure alone, never by what lies on it (a searcher's
/// detector can know these; where items lie it cannot): `sides` always; `top` when its
/// underside is below 0.25 m (a surface within reach from above); `bottom` when it stands on the
/// floor (below 0.05 m: the floor under and around it); `inside` when it opens or has an open
/// interior ([`OPEN_INTERIORS`]).
pub fn structural_features(elevation_m: f64, openable: bool, label: &str) -> FeatureSet {
    let mut features: FeatureSet = [Feature::Sides].into_iter().collect();
    if elevation_m < 0.25 {
        features.insert(Feature::Top);
    }
    if elevation_m < 0.05 {
        features.insert(Feature::Bottom);
    }
    if openable || OPEN_INTERIORS.contains(&label) {
        features.insert(Feature::Inside);
    }
    features
}

/// The search unit through which an item at `place` on a carrier offering `offered` is found:
/// `place` itself when offered, else the nearest offered place (documented rule): an item
/// between top and bottom of a carrier without an inside lies in the open space under its top
/// (`bottom`, else `top`); an item on top of a carrier without a top is seen from beside it
/// (`inside` if offered, else `sides`); an item low in a raised carrier likewise. `sides` is
/// always offered.
pub fn unit_for(place: Feature, offered: FeatureSet) -> Feature {
    if offered.contains(place) {
        return place;
    }
    let order: &[Feature] = match place {
        Feature::Inside => &[Feature::Bottom, Feature::Top],
        Feature::Top | Feature::Bottom => &[Feature::Inside],
        Feature::Sides => &[],
    };
    order.iter().copied().find(|f| offered.contains(*f)).unwrap_or(Feature::Sides)
}

fn pt_parse_error(file: &str, line: usize, path: String, e: &serde_json::Error) -> SceneError {
    let message = crate::load::serde_message(e);
    let fix = if e.is_eof() {
        "the line ends early: the house JSON is truncated; re-export the line".to_owned()
    } else {
        "the line is not a ProcTHOR house (rooms, doors, walls, objects, metadata.agent); check the file".to_owned()
    };
    SceneError::Parse { file: file.to_owned(), line, column: e.column(), path, message, fix }
}

/// Reads house `index` (0-based, blank lines skipped) of a JSONL file of houses: its 1-based
/// line number and text.
pub fn read_house_line(path: &Path, index: usize) -> Result<(usize, String), SceneError> {
    let io = |source| SceneError::Io { path: path.to_owned(), source };
    let file = std::fs::File::open(path).map_err(io)?;
    let reader = std::io::BufReader::new(file);
    let mut count = 0;
    for (no, line) in reader.lines().enumerate() {
        let line = line.map_err(io)?;
        if line.trim().is_empty() {
            continue;
        }
        if count == index {
            return Ok((no + 1, line));
        }
        count += 1;
    }
    Err(SceneError::Parse {
        file: path.display().to_string(),
        line: 0,
        column: 0,
        path: "/".into(),
        message: format!("there is no house at index {index}: the file holds {count} houses"),
        fix: format!("use an --index from 0 to {}", count.saturating_sub(1)),
    })
}

/// Converts one ProcTHOR house (the JSON of one line) into a raw native scene.
pub fn house_to_raw(
    line: &str,
    assets: &AssetDatabase,
    name: &str,
    file: &str,
    line_no: usize,
) -> Result<(RawScene, ImportReport), SceneError> {
    let mut de = serde_json::Deserializer::from_str(line);
    let house: PtHouse = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        pt_parse_error(file, line_no, crate::load::json_pointer_of(e.path()), e.inner())
    })?;
    let mut report = ImportReport::default();

    let rooms: Vec<RawRoom> = house
        .rooms
        .iter()
        .map(|r| {
            let pts: Vec<Point2> = r.floor_polygon.iter().map(|p| p.floor()).collect();
            let pts = simplify_polygon(&pts, 1e-6);
            RawRoom {
                id: r.id.clone(),
                room_type: r.room_type.clone(),
                polygon: pts.iter().map(|p| [p.x, p.y]).collect(),
            }
        })
        .collect();
    report.rooms = rooms.len();
    let polys: Vec<Vec<Point2>> =
        rooms.iter().map(|r| r.polygon.iter().map(|p| Point2::new(p[0], p[1])).collect()).collect();

    // Walls: bottom edges, merged across the two sides of shared walls.
    let mut walls: Vec<RawWall> = Vec::new();
    let mut wall_key: BTreeMap<crate::walls::SegmentKey, usize> = BTreeMap::new();
    let mut wall_start: BTreeMap<&str, (Point2, Point2)> = BTreeMap::new();
    let mut empty_walls: Vec<usize> = Vec::new();
    for w in &house.walls {
        let Some(min_y) = w.polygon.iter().map(|p| p.y).min_by(f64::total_cmp) else { continue };
        let max_y = w.polygon.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
        let base: Vec<Point2> =
            w.polygon.iter().filter(|p| (p.y - min_y).abs() < 1e-6).map(|p| p.floor()).collect();
        if base.len() < 2 {
            continue;
        }
        let (s, e) = (base[0], base[1]);
        wall_start.insert(w.id.as_str(), (s, e));
        let key = crate::walls::segment_key(s, e);
        let idx = *wall_key.entry(key).or_insert_with(|| {
            walls.push(RawWall {
                id: w.id.clone(),
                start: [s.x, s.y],
                end: [e.x, e.y],
                thickness_m: crate::raw::DEFAULT_WALL_THICKNESS_M,
                height_m: if max_y - min_y >= 0.1 {
                    max_y - min_y
                } else {
                    crate::raw::DEFAULT_WALL_HEIGHT_M
                },
            });
            walls.len() - 1
        });
        if w.empty && !empty_walls.contains(&idx) {
            empty_walls.push(idx);
        }
    }

    let mut doors: Vec<RawDoor> = Vec::new();
    for d in &house.doors {
        let Some(&(s, e)) = wall_start.get(d.wall0.as_str()) else {
            return Err(SceneError::Parse {
                file: file.to_owned(),
                line: line_no,
                column: 0,
                path: format!("/doors/{}", d.id),
                message: format!(
                    "door {:?} names wall {:?}, which the house does not have",
                    d.id, d.wall0
                ),
                fix: "the house is inconsistent; re-export it".into(),
            });
        };
        if d.hole_polygon.len() < 2 {
            continue;
        }
        let (a, b) = (d.hole_polygon[0].x, d.hole_polygon[1].x);
        let len = s.distance(e).max(1e-9);
        let mid = (a + b) / 2.0;
        let center = Point2::new(s.x + (e.x - s.x) * mid / len, s.y + (e.y - s.y) * mid / len);
        let mut rs = vec![d.room0.clone()];
        if d.room1 != d.room0 {
            rs.push(d.room1.clone());
        }
        doors.push(RawDoor {
            id: d.id.clone(),
            rooms: rs,
            center: [center.x, center.y],
            width_m: (b - a).abs(),
            kind: DoorKind::Doorway,
        });
    }
    for idx in empty_walls {
        let w = &walls[idx];
        let (s, e) = (Point2::new(w.start[0], w.start[1]), Point2::new(w.end[0], w.end[1]));
        let mid = Point2::new((s.x + e.x) / 2.0, (s.y + e.y) / 2.0);
        let mut rs: Vec<String> = rooms
            .iter()
            .zip(&polys)
            .filter(|(_, p)| crate::geom::distance_to_boundary(mid, p) < 0.05)
            .map(|(r, _)| r.id.clone())
            .collect();
        rs.sort();
        if rs.len() == 2 {
            doors.push(RawDoor {
                id: format!("open|{}", w.id),
                rooms: rs,
                center: [mid.x, mid.y],
                width_m: s.distance(e),
                kind: DoorKind::OpenPassage,
            });
        }
    }
    report.doors = doors.len();

    let room_of = |p: Point2| -> String {
        if let Some(i) = polys.iter().position(|poly| point_in_polygon(p, poly)) {
            return rooms[i].id.clone();
        }
        polys
            .iter()
            .enumerate()
            .map(|(i, poly)| (signed_distance(p, poly), i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, i)| rooms[i].id.clone())
            .unwrap_or_default()
    };

    let fit_in_room = |pose: Pose2, size: [f64; 3], room: &str| -> [f64; 3] {
        let Some(poly) = rooms.iter().position(|r| r.id == room).map(|i| &polys[i]) else {
            return size;
        };
        let fits = |s: f64| {
            let (hx, hy) = (size[0] * s / 2.0, size[1] * s / 2.0);
            [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
                .iter()
                .all(|&(x, y)| signed_distance(pose.transform(Point2::new(x, y)), poly) <= -0.01)
        };
        if fits(1.0) || !fits(0.2) {
            return size;
        }
        let (mut lo, mut hi) = (0.2, 1.0);
        for _ in 0..30 {
            let mid = (lo + hi) / 2.0;
            if fits(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        [size[0] * lo, size[1] * lo, size[2]]
    };
    let mut carriers = Vec::new();
    let mut items = Vec::new();
    for o in &house.objects {
        let yaw = std::f64::consts::FRAC_PI_2 - o.rotation.y.to_radians();
        let pose = Pose2::new(o.position.x, o.position.z, yaw);
        let asset = assets.get(&o.asset_id);
        let (size_m, elevation_m) = match asset {
            Some(a) => ([a.size.z, a.size.x, a.size.y], (o.position.y - a.size.y / 2.0).max(0.0)),
            None => {
                report.carriers_sized_by_rule += 1;
                let (size, elevation) = SizeRule::carrier(o.position.y);
                if elevation == 0.0 {
                    (fit_in_room(pose, size, &room_of(pose.position())), elevation)
                } else {
                    (size, elevation)
                }
            }
        };
        let size_m = size_m.map(|v| v.max(0.01));
        let label = o.object_type.clone();
        let openable = match asset {
            Some(a) => a.can_open || BUILT_IN_DRAWERS.contains(&label.as_str()),
            None => {
                let l = label.trim_start_matches("Obja").to_lowercase();
                OPENABLE_WORDS.iter().any(|w| l.contains(w))
            }
        };
        let features = structural_features(elevation_m, openable, &label);
        let mut off_unit = false;
        for c in &o.children {
            let local = pose.inverse_transform(c.position.floor());
            let f = feature_of(
                local,
                c.position.y,
                (size_m[0] / 2.0, size_m[1] / 2.0),
                elevation_m,
                size_m[2],
                &label,
                openable,
            );
            let place = f;
            let f = unit_for(place, features);
            if f != place {
                report.items_off_unit += 1;
                off_unit = true;
            }
            *report.items_per_feature.entry(f).or_default() += 1;
            let top = elevation_m + size_m[2];
            let size = match assets.get(&c.asset_id) {
                Some(a) => {
                    let (sn, cs) = yaw.sin_cos();
                    let (w, d) = (a.size.x, a.size.z);
                    [(cs * d).abs() + (sn * w).abs(), (sn * d).abs() + (cs * w).abs(), a.size.y]
                }
                None => {
                    report.items_sized_by_rule += 1;
                    let rest = c.position.y - top;
                    if place == Feature::Top && rest > 0.01 && rest < 0.5 {
                        let h = 2.0 * rest;
                        let s = h.clamp(0.05, 0.4);
                        [s, s, h]
                    } else {
                        [SizeRule::ITEM_M; 3]
                    }
                }
            };
            items.push(RawItem {
                id: c.id.clone(),
                label: c.object_type.clone(),
                carrier: o.id.clone(),
                feature: f,
                position: [c.position.x, c.position.z, c.position.y],
                size_m: Some(size.map(|v| v.clamp(0.005, 5.0))),
            });
            report.items += 1;
        }
        carriers.push(RawCarrier {
            id: o.id.clone(),
            label,
            room: room_of(pose.position()),
            pose: RawPose { x: pose.x, y: pose.y, yaw_rad: pose.yaw_rad },
            size_m,
            elevation_m,
            openable,
            features: features.iter().collect(),
        });
        report.carriers += 1;
        report.carriers_with_items_off_unit += usize::from(off_unit);
    }

    let a = &house.metadata.agent;
    let start = Pose2::new(
        a.position.x,
        a.position.z,
        std::f64::consts::FRAC_PI_2 - a.rotation.y.to_radians(),
    );
    let raw = RawScene {
        format: FORMAT.to_owned(),
        name: name.to_owned(),
        source: Some(format!("ProcTHOR house: {file}, line {line_no}")),
        robot_start: RawPose { x: start.x, y: start.y, yaw_rad: start.yaw_rad },
        rooms,
        walls: Some(walls),
        doors,
        carriers,
        items,
    };
    Ok((raw, report))
}

/// Imports house `index` (0-based, blank lines skipped) of a ProcTHOR JSONL file and validates it.
pub fn import_house(
    path: &Path,
    index: usize,
    assets: &AssetDatabase,
) -> Result<(Scene, RawScene, ImportReport), SceneError> {
    let (line_no, line) = read_house_line(path, index)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "houses".into());
    let file = path.display().to_string();
    let (raw, report) =
        house_to_raw(&line, assets, &format!("procthor-{stem}-{index}"), &file, line_no)?;
    let scene = validate(&raw, &format!("{file} (house {index})"))?;
    Ok((scene, raw, report))
}

//! Validation: a parsed [`RawScene`] becomes a [`Scene`] only when every invariant holds.
//!
//! All problems are collected (never only the first), each as an [`Issue`] with the file, the
//! JSON Pointer of the value, what is wrong and how to fix it. The rules, with the tolerances in
//! [`limits`]:
//!
//! - the format tag is `godhs-scene/1`; ids and labels are non-empty, bounded and printable; ids
//!   are unique within their kind;
//! - every number is finite, coordinates lie within +-[`limits::MAX_COORD_M`], sizes within their
//!   bounds, counts within theirs;
//! - room polygons have 3 to [`limits::MAX_POLYGON_VERTICES`] vertices, are simple (no edge
//!   touches a non-neighbouring edge) and have an area of at least [`limits::MIN_ROOM_AREA_M2`];
//! - every reference (carrier -> room, item -> carrier, door -> rooms) resolves;
//! - walls lie on the boundary of at least one room; a door lies on a wall that borders all of
//!   its rooms and fits within that wall;
//! - a carrier's footprint centre lies in its room (within [`limits::CARRIER_IN_ROOM_TOL_M`]);
//! - an item's centre lies within its carrier's box grown by [`limits::ITEM_LATERAL_TOL_M`]
//!   sideways, [`limits::ITEM_BELOW_TOL_M`] below and [`limits::ITEM_ABOVE_TOL_M`] above (an item
//!   on top has its centre half its height above the surface), and its feature is one of the
//!   carrier's features;
//! - the robot starts inside a room.

use std::collections::BTreeMap;

use crate::error::{pointer, Issue, SceneError};
use crate::geom::{
    distance_to_boundary, distance_to_segment, first_self_intersection, normalize_angle,
    polygon_area, signed_area2, signed_distance, simplify_polygon, Point2, Point3, Pose2,
};
use crate::model::{
    Carrier, CarrierId, Door, DoorId, FeatureSet, GroundTruth, Item, ItemId, Layout, Room, RoomId,
    Scene, Wall, WallId,
};
use crate::raw::{RawPose, RawScene, DEFAULT_WALL_HEIGHT_M, DEFAULT_WALL_THICKNESS_M, FORMAT};
use crate::walls::derive_walls;

/// Bounds and tolerances of validation.
pub mod limits {
    /// Largest scene file read, in bytes.
    pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;
    /// Largest absolute coordinate, in metres.
    pub const MAX_COORD_M: f64 = 1000.0;
    /// Most rooms in a scene.
    pub const MAX_ROOMS: usize = 1000;
    /// Most walls in a scene.
    pub const MAX_WALLS: usize = 100_000;
    /// Most doors in a scene.
    pub const MAX_DOORS: usize = 10_000;
    /// Most carriers in a scene.
    pub const MAX_CARRIERS: usize = 100_000;
    /// Most items in a scene.
    pub const MAX_ITEMS: usize = 1_000_000;
    /// Most vertices of a room polygon.
    pub const MAX_POLYGON_VERTICES: usize = 1000;
    /// Smallest room area, in square metres.
    pub const MIN_ROOM_AREA_M2: f64 = 0.1;
    /// Longest id or label, in characters.
    pub const MAX_NAME_CHARS: usize = 128;
    /// Carrier box dimensions, in metres.
    pub const CARRIER_SIZE_M: (f64, f64) = (0.01, 20.0);
    /// Carrier elevation above the floor, in metres.
    pub const CARRIER_ELEVATION_M: (f64, f64) = (0.0, 5.0);
    /// Item dimensions, in metres.
    pub const ITEM_SIZE_M: (f64, f64) = (0.001, 5.0);
    /// Item height of the centre, in metres.
    pub const ITEM_Z_M: (f64, f64) = (-0.1, 10.0);
    /// Wall thickness, in metres.
    pub const WALL_THICKNESS_M: (f64, f64) = (0.005, 1.0);
    /// Wall height, in metres.
    pub const WALL_HEIGHT_M: (f64, f64) = (0.1, 20.0);
    /// Shortest wall, in metres.
    pub const MIN_WALL_LENGTH_M: f64 = 0.01;
    /// Door width, in metres.
    pub const DOOR_WIDTH_M: (f64, f64) = (0.2, 100.0);
    /// How far a wall end or door centre may lie from the line it belongs on, in metres.
    pub const ON_LINE_TOL_M: f64 = 0.05;
    /// How far outside its room a carrier's footprint centre may lie, in metres.
    pub const CARRIER_IN_ROOM_TOL_M: f64 = 0.1;
    /// How far outside its carrier's footprint an item's centre may lie, in metres. Real houses
    /// need this much: ProcTHOR leans baseball bats against furniture up to 1.74 m from its box.
    pub const ITEM_LATERAL_TOL_M: f64 = 2.0;
    /// How far below its carrier's underside an item's centre may lie, in metres.
    pub const ITEM_BELOW_TOL_M: f64 = 0.05;
    /// How far above its carrier's top an item's centre may lie, in metres (tall items standing
    /// upright reach 0.9 m in ProcTHOR houses).
    pub const ITEM_ABOVE_TOL_M: f64 = 1.0;
    /// How far outside every room the robot may start, in metres.
    pub const START_IN_ROOM_TOL_M: f64 = 0.1;
    /// Default item size when a file gives none, in metres.
    pub const DEFAULT_ITEM_SIZE_M: f64 = 0.1;
}

use limits::*;

struct Checker<'a> {
    file: &'a str,
    issues: Vec<Issue>,
}

impl Checker<'_> {
    fn push(&mut self, path: String, problem: impl Into<String>, fix: impl Into<String>) {
        self.issues.push(Issue {
            file: self.file.to_owned(),
            path,
            problem: problem.into(),
            fix: fix.into(),
        });
    }

    fn finite(&mut self, path: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.push(
                path.to_owned(),
                format!("{v} is not a finite number"),
                "write a finite number in metres or radians",
            );
            false
        }
    }

    fn coord(&mut self, path: &str, v: f64) -> bool {
        if !self.finite(path, v) {
            return false;
        }
        if v.abs() > MAX_COORD_M {
            self.push(
                path.to_owned(),
                format!("coordinate {v} m is farther than {MAX_COORD_M} m from the origin"),
                "give coordinates in metres (not millimetres) near the origin",
            );
            return false;
        }
        true
    }

    fn point2(&mut self, path: &str, p: [f64; 2]) -> Option<Point2> {
        let ok = self.coord(&format!("{path}/0"), p[0]) & self.coord(&format!("{path}/1"), p[1]);
        ok.then(|| Point2::new(p[0], p[1]))
    }

    fn ranged(&mut self, path: &str, v: f64, (lo, hi): (f64, f64), what: &str) -> bool {
        if !self.finite(path, v) {
            return false;
        }
        if v < lo || v > hi {
            self.push(
                path.to_owned(),
                format!("{what} is {v}, outside the allowed range {lo} to {hi}"),
                format!("give the {what} in metres, between {lo} and {hi}"),
            );
            return false;
        }
        true
    }

    fn pose(&mut self, path: &str, p: &RawPose) -> Option<Pose2> {
        let ok = self.coord(&format!("{path}/x"), p.x)
            & self.coord(&format!("{path}/y"), p.y)
            & self.finite(&format!("{path}/yaw_rad"), p.yaw_rad);
        if ok && p.yaw_rad.abs() > 100.0 {
            self.push(
                format!("{path}/yaw_rad"),
                format!("yaw {} is implausibly large for radians", p.yaw_rad),
                "give the yaw in radians (degrees times pi/180)",
            );
            return None;
        }
        ok.then(|| Pose2::new(p.x, p.y, normalize_angle(p.yaw_rad)))
    }

    fn name(&mut self, path: &str, s: &str, what: &str, is_id: bool) -> bool {
        let bad_char = s.chars().find(|c| c.is_control() || (is_id && c.is_whitespace()));
        let problem = if s.trim().is_empty() {
            Some(format!("the {what} is empty"))
        } else if s.chars().count() > MAX_NAME_CHARS {
            Some(format!(
                "the {what} has {} characters, more than {MAX_NAME_CHARS}",
                s.chars().count()
            ))
        } else if let Some(c) = bad_char {
            Some(format!("the {what} contains the character {c:?}, which is not allowed"))
        } else if s.trim() != s {
            Some(format!("the {what} {s:?} has leading or trailing whitespace"))
        } else {
            None
        };
        match problem {
            Some(p) => {
                let fix = if is_id {
                    format!("use a short {what} of letters, digits and punctuation, without spaces or control characters")
                } else {
                    format!("use a short readable {what} without control characters")
                };
                self.push(path.to_owned(), p, fix);
                false
            }
            None => true,
        }
    }

    fn count(&mut self, path: &str, n: usize, max: usize, what: &str) {
        if n > max {
            self.push(
                path.to_owned(),
                format!("{n} {what}, more than the limit of {max}"),
                format!("split the scene; at most {max} {what} are supported"),
            );
        }
    }
}

fn choices<'a>(ids: impl Iterator<Item = &'a str>) -> String {
    let mut all: Vec<&str> = Vec::new();
    for id in ids {
        if !all.contains(&id) {
            all.push(id);
        }
    }
    let shown: Vec<&str> = all.iter().take(10).copied().collect();
    let more = if all.len() > shown.len() {
        format!(" (and {} more)", all.len() - shown.len())
    } else {
        String::new()
    };
    if shown.is_empty() {
        "none are defined".to_owned()
    } else {
        format!("one of {}{more}", shown.join(", "))
    }
}

fn unique<'a>(
    ck: &mut Checker<'_>,
    section: &str,
    ids: impl Iterator<Item = &'a str>,
    what: &str,
) -> BTreeMap<&'a str, usize> {
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    for (i, id) in ids.enumerate() {
        let path = pointer([section, &i.to_string(), "id"]);
        ck.name(&path, id, &format!("{what} id"), true);
        if let Some(first) = seen.get(id) {
            ck.push(
                path,
                format!("{what} id {id:?} is used again (first at /{section}/{first})"),
                format!("give every {what} its own id"),
            );
        } else {
            seen.insert(id, i);
        }
    }
    seen
}

/// Validates a parsed scene into the model, collecting every problem.
pub fn validate(raw: &RawScene, file: &str) -> Result<Scene, SceneError> {
    let mut ck = Checker { file, issues: Vec::new() };

    if raw.format != FORMAT {
        ck.push(
            "/format".into(),
            format!("format is {:?}, not {FORMAT:?}", raw.format),
            format!("set \"format\": \"{FORMAT}\" (this is the only version)"),
        );
    }
    ck.name("/name", &raw.name, "scene name", false);
    if let Some(src) = &raw.source {
        if src.chars().any(char::is_control) || src.len() > 4096 {
            ck.push(
                "/source".into(),
                "the source text has control characters or more than 4096 bytes",
                "shorten the source to one plain line",
            );
        }
    }
    ck.count("/rooms", raw.rooms.len(), MAX_ROOMS, "rooms");
    ck.count("/carriers", raw.carriers.len(), MAX_CARRIERS, "carriers");
    ck.count("/items", raw.items.len(), MAX_ITEMS, "items");
    ck.count("/doors", raw.doors.len(), MAX_DOORS, "doors");
    if let Some(w) = &raw.walls {
        ck.count("/walls", w.len(), MAX_WALLS, "walls");
    }
    if !ck.issues.is_empty() && ck.issues.iter().any(|i| i.problem.contains("more than the limit"))
    {
        return Err(SceneError::Invalid { file: file.to_owned(), issues: ck.issues });
    }
    if raw.rooms.is_empty() {
        ck.push(
            "/rooms".into(),
            "the scene has no rooms",
            "add at least one room with a floor polygon",
        );
    }

    // Rooms.
    let room_index = unique(&mut ck, "rooms", raw.rooms.iter().map(|r| r.id.as_str()), "room");
    let mut rooms: Vec<Option<Room>> = Vec::with_capacity(raw.rooms.len());
    let mut room_types = BTreeMap::new();
    for (i, r) in raw.rooms.iter().enumerate() {
        let base = format!("/rooms/{i}");
        ck.name(&format!("{base}/type"), &r.room_type, "room type", false);
        room_types.entry(RoomId(r.id.clone())).or_insert_with(|| r.room_type.clone());
        let poly = validate_polygon(&mut ck, &base, &r.polygon);
        let first = room_index.get(r.id.as_str()) == Some(&i);
        rooms
            .push(poly.filter(|_| first).map(|polygon| Room { id: RoomId(r.id.clone()), polygon }));
    }
    let room_ids = || raw.rooms.iter().map(|r| r.id.as_str());
    // Rooms whose polygon failed: checks that depend on their geometry are skipped, so that one
    // bad polygon does not cascade into a page of follow-on problems.
    let broken_geometry = rooms.iter().any(Option::is_none);
    let valid_polys: Vec<(usize, &[Point2])> = rooms
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.as_ref().map(|r| (i, r.polygon.as_slice())))
        .collect();

    // Walls: given, or derived from the polygons.
    let mut walls: Vec<Wall> = Vec::new();
    match &raw.walls {
        Some(raw_walls) => {
            unique(&mut ck, "walls", raw_walls.iter().map(|w| w.id.as_str()), "wall");
            for (i, w) in raw_walls.iter().enumerate() {
                let base = format!("/walls/{i}");
                let s = ck.point2(&format!("{base}/start"), w.start);
                let e = ck.point2(&format!("{base}/end"), w.end);
                let t = ck.ranged(
                    &format!("{base}/thickness_m"),
                    w.thickness_m,
                    WALL_THICKNESS_M,
                    "wall thickness",
                );
                let h = ck.ranged(
                    &format!("{base}/height_m"),
                    w.height_m,
                    WALL_HEIGHT_M,
                    "wall height",
                );
                let (Some(s), Some(e)) = (s, e) else { continue };
                if s.distance(e) < MIN_WALL_LENGTH_M {
                    ck.push(
                        base.clone(),
                        format!("the wall is {:.4} m long", s.distance(e)),
                        format!("remove the wall or make it at least {MIN_WALL_LENGTH_M} m long"),
                    );
                    continue;
                }
                let bordering: Vec<RoomId> = valid_polys
                    .iter()
                    .filter(|(_, poly)| {
                        distance_to_boundary(s, poly) <= ON_LINE_TOL_M
                            && distance_to_boundary(e, poly) <= ON_LINE_TOL_M
                            && distance_to_boundary(
                                Point2::new((s.x + e.x) / 2.0, (s.y + e.y) / 2.0),
                                poly,
                            ) <= ON_LINE_TOL_M
                    })
                    .map(|(ri, _)| RoomId(raw.rooms[*ri].id.clone()))
                    .collect();
                if bordering.is_empty() && !valid_polys.is_empty() {
                    ck.push(base.clone(), format!("the wall from ({:.3}, {:.3}) to ({:.3}, {:.3}) lies on no room's boundary", s.x, s.y, e.x, e.y), "move the wall onto a room polygon's edge, or remove it");
                }
                if t && h {
                    let mut bordering = bordering;
                    bordering.sort();
                    walls.push(Wall {
                        id: WallId(w.id.clone()),
                        start: s,
                        end: e,
                        thickness_m: w.thickness_m,
                        height_m: w.height_m,
                        rooms: bordering,
                    });
                }
            }
        }
        None => {
            let polys: Vec<Vec<Point2>> = valid_polys.iter().map(|(_, p)| p.to_vec()).collect();
            for (k, dw) in derive_walls(&polys).into_iter().enumerate() {
                let mut rooms_of: Vec<RoomId> = dw
                    .rooms
                    .iter()
                    .map(|&j| RoomId(raw.rooms[valid_polys[j].0].id.clone()))
                    .collect();
                rooms_of.sort();
                walls.push(Wall {
                    id: WallId(format!("wall-{k}")),
                    start: dw.start,
                    end: dw.end,
                    thickness_m: DEFAULT_WALL_THICKNESS_M,
                    height_m: DEFAULT_WALL_HEIGHT_M,
                    rooms: rooms_of,
                });
            }
        }
    }

    // Doors.
    unique(&mut ck, "doors", raw.doors.iter().map(|d| d.id.as_str()), "door");
    let mut doors = Vec::new();
    for (i, d) in raw.doors.iter().enumerate() {
        let base = format!("/doors/{i}");
        let c = ck.point2(&format!("{base}/center"), d.center);
        let w_ok = ck.ranged(&format!("{base}/width_m"), d.width_m, DOOR_WIDTH_M, "door width");
        let mut door_rooms: Vec<RoomId> = Vec::new();
        if d.rooms.is_empty() || d.rooms.len() > 2 {
            ck.push(
                format!("{base}/rooms"),
                format!("a door joins 1 or 2 rooms, this one lists {}", d.rooms.len()),
                "list the room on each side (one room for a door to the outside)",
            );
        }
        for (j, r) in d.rooms.iter().enumerate() {
            if !room_index.contains_key(r.as_str()) {
                ck.push(
                    format!("{base}/rooms/{j}"),
                    format!("room {r:?} does not exist"),
                    format!("use {}", choices(room_ids())),
                );
            } else if door_rooms.iter().any(|x| x.as_str() == r) {
                ck.push(
                    format!("{base}/rooms/{j}"),
                    format!("room {r:?} is listed twice"),
                    "list two different rooms, or one for a door to the outside",
                );
            } else {
                door_rooms.push(RoomId(r.clone()));
            }
        }
        door_rooms.sort();
        let (Some(c), true) = (c, w_ok) else { continue };
        if door_rooms.len() != d.rooms.len() || d.rooms.is_empty() || broken_geometry {
            continue;
        }
        let host = walls
            .iter()
            .filter(|w| distance_to_segment(c, w.start, w.end) <= ON_LINE_TOL_M)
            .find(|w| door_rooms.iter().all(|r| w.rooms.contains(r)));
        match host {
            None => ck.push(
                format!("{base}/center"),
                format!(
                    "no wall between {} passes within {ON_LINE_TOL_M} m of ({:.3}, {:.3})",
                    door_rooms.iter().map(RoomId::as_str).collect::<Vec<_>>().join(" and "),
                    c.x,
                    c.y
                ),
                "put the door's centre on the wall the rooms share",
            ),
            Some(w) => {
                let len = w.length_m();
                let t = ((c.x - w.start.x) * (w.end.x - w.start.x)
                    + (c.y - w.start.y) * (w.end.y - w.start.y))
                    / len;
                if t - d.width_m / 2.0 < -ON_LINE_TOL_M || t + d.width_m / 2.0 > len + ON_LINE_TOL_M
                {
                    ck.push(
                        format!("{base}/width_m"),
                        format!("the opening of {:.3} m does not fit on wall {} ({:.3} m long, centre {:.3} m from its start)", d.width_m, w.id, len, t),
                        "make the door narrower or move its centre along the wall",
                    );
                } else {
                    doors.push(Door {
                        id: DoorId(d.id.clone()),
                        kind: d.kind,
                        wall: w.id.clone(),
                        center: c,
                        width_m: d.width_m,
                        rooms: door_rooms,
                    });
                }
            }
        }
    }

    // Carriers.
    let carrier_index =
        unique(&mut ck, "carriers", raw.carriers.iter().map(|c| c.id.as_str()), "carrier");
    let mut carriers = Vec::new();
    for (i, c) in raw.carriers.iter().enumerate() {
        let base = format!("/carriers/{i}");
        ck.name(&format!("{base}/label"), &c.label, "carrier label", false);
        let pose = ck.pose(&format!("{base}/pose"), &c.pose);
        let mut ok = true;
        for (k, what) in ["depth", "width", "height"].iter().enumerate() {
            ok &= ck.ranged(
                &format!("{base}/size_m/{k}"),
                c.size_m[k],
                CARRIER_SIZE_M,
                &format!("carrier {what}"),
            );
        }
        ok &= ck.ranged(
            &format!("{base}/elevation_m"),
            c.elevation_m,
            CARRIER_ELEVATION_M,
            "elevation",
        );
        let mut features = FeatureSet::EMPTY;
        for (k, f) in c.features.iter().enumerate() {
            if features.contains(*f) {
                ck.push(
                    format!("{base}/features/{k}"),
                    format!("feature {f} is listed twice"),
                    "list each feature once",
                );
            }
            features.insert(*f);
        }
        if features.is_empty() {
            ck.push(
                format!("{base}/features"),
                "the carrier has no features",
                "list the regions it has: top, bottom, sides, inside",
            );
            ok = false;
        }
        let room_i = room_index.get(c.room.as_str()).copied();
        if room_i.is_none() {
            ck.push(
                format!("{base}/room"),
                format!("room {:?} does not exist", c.room),
                format!("use {}", choices(room_ids())),
            );
        }
        let Some(pose) = pose else { continue };
        if let Some(Some(room)) = room_i.map(|ri| rooms[ri].as_ref()) {
            let d = signed_distance(pose.position(), &room.polygon);
            if d > CARRIER_IN_ROOM_TOL_M {
                ck.push(
                    format!("{base}/pose"),
                    format!(
                        "the carrier's centre ({:.3}, {:.3}) is {d:.3} m outside its room {:?}",
                        pose.x, pose.y, c.room
                    ),
                    "move the carrier into its room or assign it to the room it stands in",
                );
                ok = false;
            }
        }
        let first = carrier_index.get(c.id.as_str()) == Some(&i);
        if ok && first && room_i.is_some() {
            carriers.push(Carrier {
                id: CarrierId(c.id.clone()),
                label: c.label.clone(),
                room: RoomId(c.room.clone()),
                pose,
                size_m: c.size_m,
                elevation_m: c.elevation_m,
                openable: c.openable,
                features,
            });
        }
    }

    // Items.
    let item_ids = unique(&mut ck, "items", raw.items.iter().map(|t| t.id.as_str()), "item");
    drop(item_ids);
    let valid_carriers: BTreeMap<&str, &Carrier> =
        carriers.iter().map(|c| (c.id.as_str(), c)).collect();
    let mut items = Vec::new();
    for (i, it) in raw.items.iter().enumerate() {
        let base = format!("/items/{i}");
        ck.name(&format!("{base}/label"), &it.label, "item label", false);
        let mut ok = ck.coord(&format!("{base}/position/0"), it.position[0])
            & ck.coord(&format!("{base}/position/1"), it.position[1])
            & ck.ranged(&format!("{base}/position/2"), it.position[2], ITEM_Z_M, "item height");
        let size = it.size_m.unwrap_or([DEFAULT_ITEM_SIZE_M; 3]);
        for (k, v) in size.iter().enumerate() {
            ok &= ck.ranged(&format!("{base}/size_m/{k}"), *v, ITEM_SIZE_M, "item size");
        }
        if !carrier_index.contains_key(it.carrier.as_str()) {
            ck.push(
                format!("{base}/carrier"),
                format!("carrier {:?} does not exist", it.carrier),
                format!("use {}", choices(raw.carriers.iter().map(|c| c.id.as_str()))),
            );
            continue;
        }
        let Some(carrier) = valid_carriers.get(it.carrier.as_str()) else { continue };
        if !carrier.features.contains(it.feature) {
            ck.push(
                format!("{base}/feature"),
                format!(
                    "carrier {:?} has no {} (it has {})",
                    it.carrier,
                    it.feature,
                    carrier.features.iter().map(|f| f.as_str()).collect::<Vec<_>>().join(", ")
                ),
                "use one of the carrier's features, or add this feature to the carrier",
            );
            ok = false;
        }
        if !ok {
            continue;
        }
        let p = Point3::new(it.position[0], it.position[1], it.position[2]);
        let l = carrier.to_local(p);
        let (hx, hy) = (carrier.size_m[0] / 2.0, carrier.size_m[1] / 2.0);
        let out_x = (l.x.abs() - hx).max(0.0);
        let out_y = (l.y.abs() - hy).max(0.0);
        let lateral = out_x.hypot(out_y);
        if lateral > ITEM_LATERAL_TOL_M {
            ck.push(
                format!("{base}/position"),
                format!("the item is {lateral:.3} m beside the footprint of carrier {:?} (tolerance {ITEM_LATERAL_TOL_M} m)", it.carrier),
                "move the item onto or into its carrier, or assign it to the carrier it rests on",
            );
            continue;
        }
        if p.z > carrier.top_z_m() + ITEM_ABOVE_TOL_M {
            ck.push(
                format!("{base}/position/2"),
                format!("the item floats {:.3} m above the top of carrier {:?} (top at {:.3} m, tolerance {ITEM_ABOVE_TOL_M} m)", p.z - carrier.top_z_m(), it.carrier, carrier.top_z_m()),
                "lower the item onto its carrier: its centre sits half its height above the surface",
            );
            continue;
        }
        if p.z < carrier.elevation_m - ITEM_BELOW_TOL_M {
            ck.push(
                format!("{base}/position/2"),
                format!(
                    "the item is {:.3} m below the underside of carrier {:?}",
                    carrier.elevation_m - p.z,
                    it.carrier
                ),
                "raise the item onto or into its carrier",
            );
            continue;
        }
        items.push(Item {
            id: ItemId(it.id.clone()),
            label: it.label.clone(),
            carrier: carrier.id.clone(),
            feature: it.feature,
            position: p,
            size_m: size,
        });
    }

    // Robot start.
    let start = ck.pose("/robot_start", &raw.robot_start);
    if let Some(s) = start {
        let best = valid_polys
            .iter()
            .map(|(_, p)| signed_distance(s.position(), p))
            .fold(f64::INFINITY, f64::min);
        if best > START_IN_ROOM_TOL_M && !valid_polys.is_empty() && !broken_geometry {
            ck.push(
                "/robot_start".into(),
                format!(
                    "the robot starts at ({:.3}, {:.3}), {best:.3} m outside every room",
                    s.x, s.y
                ),
                "put the start pose inside a room",
            );
        }
    }

    if !ck.issues.is_empty() {
        return Err(SceneError::Invalid { file: file.to_owned(), issues: ck.issues });
    }
    let layout = Layout {
        rooms: rooms.into_iter().flatten().collect(),
        walls,
        doors,
        carriers,
        robot_start: start.unwrap_or(Pose2::new(0.0, 0.0, 0.0)),
    };
    let truth = GroundTruth { room_types, items };
    Ok(Scene::from_parts(raw.name.clone(), layout, truth))
}

fn validate_polygon(ck: &mut Checker<'_>, base: &str, raw: &[[f64; 2]]) -> Option<Vec<Point2>> {
    let path = format!("{base}/polygon");
    if raw.len() < 3 {
        ck.push(
            path,
            format!("the polygon has {} vertices", raw.len()),
            "give at least 3 corners [x, y] of the floor, in order around the room",
        );
        return None;
    }
    if raw.len() > MAX_POLYGON_VERTICES {
        ck.push(
            path,
            format!("the polygon has {} vertices, more than {MAX_POLYGON_VERTICES}", raw.len()),
            "simplify the outline",
        );
        return None;
    }
    let mut pts = Vec::with_capacity(raw.len());
    let mut ok = true;
    for (j, p) in raw.iter().enumerate() {
        match ck.point2(&format!("{path}/{j}"), *p) {
            Some(q) => pts.push(q),
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    let simple = simplify_polygon(&pts, 1e-6);
    if simple.len() < 3 {
        ck.push(
            path,
            "the polygon collapses to a line or a point",
            "give the corners of a room with a real floor area",
        );
        return None;
    }
    if let Some((a, b)) = first_self_intersection(&simple) {
        ck.push(
            path,
            format!("the polygon is not simple: edge {a} touches or crosses edge {b}"),
            "list the corners in order around the room, without crossing edges",
        );
        return None;
    }
    let area = polygon_area(&simple);
    if area < MIN_ROOM_AREA_M2 {
        ck.push(
            path,
            format!("the room's area is {area:.4} m2, less than {MIN_ROOM_AREA_M2} m2"),
            "check the corners: coordinates are in metres",
        );
        return None;
    }
    let mut poly = simple;
    if signed_area2(&poly) < 0.0 {
        poly.reverse();
    }
    Some(poly)
}

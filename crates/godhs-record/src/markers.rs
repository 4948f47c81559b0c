//! `/godhs/markers`: what a person needs to see why the search went where it went.
//!
//! Namespaces: `rooms` (each segmented room's floor, thinned to a tile every [`ROOM_TILE_M`]),
//! `room_labels` (its number and inferred type), `carriers` (each recognised carrier's box),
//! `carrier_labels` (its label and its rank in the last SortCarriers of its room), `chassis`
//! (an arrow per view: the base pose), `camera` (a sphere per view: the camera position),
//! `searched` (the units in the order they were searched), `find` (where the target was seen),
//! `route` (the base's path during the search), and `evaluation/rooms`,
//! `evaluation/room_labels` (the true rooms and types), `evaluation/segmented_room_types` (the
//! true type of the room each segmented room's centroid lies in): ground truth, drawn for
//! people only.
//! Markers are added as events arrive and never expire; one with a namespace and id already
//! drawn replaces it.

use std::collections::BTreeMap;

use godhs_msgs::{
    ColorRgba, Marker, MarkerArray, Point, Pose, Quaternion, Vector3, MARKER_ADD, MARKER_ARROW,
    MARKER_CUBE, MARKER_LINE_STRIP, MARKER_SPHERE, MARKER_TEXT_VIEW_FACING,
};
use godhs_plan::SensedWorld;
use godhs_robot::{segment_rooms, CarrierSighting, Referee, Robot};
use godhs_search::Event;

use crate::convert::{carrier_box, header};
use crate::MAP_FRAME;

/// Spacing of the floor tiles drawn for a segmented room, metres.
pub(crate) const ROOM_TILE_M: f64 = 0.2;

/// Marker type: a box at each of `points` (`CUBE_LIST`).
const MARKER_CUBE_LIST: i32 = 6;

const PALETTE: [[f32; 3]; 8] = [
    [0.89, 0.47, 0.76],
    [0.12, 0.47, 0.71],
    [1.0, 0.5, 0.05],
    [0.17, 0.63, 0.17],
    [0.84, 0.15, 0.16],
    [0.58, 0.4, 0.74],
    [0.55, 0.34, 0.29],
    [0.09, 0.75, 0.81],
];

fn rgba(c: [f32; 3], a: f32) -> ColorRgba {
    ColorRgba { r: c[0], g: c[1], b: c[2], a }
}

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose { position: Point { x, y, z }, orientation: Quaternion::default() }
}

fn marker(t_s: f64, ns: &str, id: usize, kind: i32) -> Marker {
    Marker {
        header: header(t_s, MAP_FRAME),
        ns: ns.to_owned(),
        id: i32::try_from(id).unwrap_or(i32::MAX),
        kind,
        action: MARKER_ADD,
        pose: Pose::default(),
        scale: Vector3 { x: 1.0, y: 1.0, z: 1.0 },
        color: rgba([1.0, 1.0, 1.0], 1.0),
        ..Marker::default()
    }
}

fn text(t_s: f64, ns: &str, id: usize, pose: Pose, words: String, color: ColorRgba) -> Marker {
    Marker {
        pose,
        scale: Vector3 { x: 0.0, y: 0.0, z: 0.2 },
        color,
        text: words,
        ..marker(t_s, ns, id, MARKER_TEXT_VIEW_FACING)
    }
}

/// What the markers remember between events: feed it the search's events in order
/// ([`Markers::on_event`]) and it gives the markers each one adds.
#[derive(Debug, Default)]
pub struct Markers {
    carriers: Vec<CarrierSighting>,
    rooms: BTreeMap<usize, ([f64; 2], String)>,
    ranks: BTreeMap<String, usize>,
    views: usize,
    units: Vec<(String, String)>,
    /// The true rooms and their types, where the caller handed over the referee (evaluation).
    pub(crate) truth: Vec<(Vec<godhs_scene::Point2>, String)>,
}

impl Markers {
    fn carrier_label(&self, t_s: f64, k: usize) -> Option<Marker> {
        let c = self.carriers.get(k)?;
        let words = match self.ranks.get(&c.track) {
            Some(r) => format!("#{} {}", r + 1, c.label),
            None => c.label.clone(),
        };
        let top = c.elevation_m + c.size_m[2] + 0.15;
        Some(text(
            t_s,
            "carrier_labels",
            k,
            at(c.position[0], c.position[1], top),
            words,
            rgba([1.0, 1.0, 1.0], 1.0),
        ))
    }

    fn room_label(&self, t_s: f64, room: usize) -> Option<Marker> {
        let (c, ty) = self.rooms.get(&room)?;
        let words =
            if ty.is_empty() { format!("room {room}") } else { format!("room {room}: {ty}") };
        Some(text(
            t_s,
            "room_labels",
            room,
            at(c[0], c[1], 0.3),
            words,
            rgba(PALETTE[room % 8], 1.0),
        ))
    }

    /// The markers an event adds or changes, if any.
    /// The markers `e` adds (drawn at `t` on the robot's clock), if any.
    pub fn on_event(&mut self, e: &Event, robot: &dyn Robot, t: f64) -> Option<MarkerArray> {
        let mut out = Vec::new();
        match e {
            Event::Explored { .. } => {
                let world = SensedWorld::of(robot);
                let seg =
                    segment_rooms(robot.map(), &world.navigable, &world.carriers, &robot.doors());
                let g = seg.geometry;
                let step = (ROOM_TILE_M / g.resolution_m).round().max(1.0) as i32;
                for room in &seg.rooms {
                    let mut m = marker(t, "rooms", room.id, MARKER_CUBE_LIST);
                    m.scale = Vector3 { x: ROOM_TILE_M, y: ROOM_TILE_M, z: 0.01 };
                    m.color = rgba(PALETTE[room.id % 8], 0.35);
                    for (idx, &l) in seg.labels.iter().enumerate() {
                        let cell = g.cell(idx);
                        if l as usize == room.id && cell.0 % step == 0 && cell.1 % step == 0 {
                            let p = g.center(cell);
                            m.points.push(Point { x: p.x, y: p.y, z: 0.0 });
                        }
                    }
                    out.push(m);
                    self.rooms.insert(room.id, (room.centroid, String::new()));
                    out.extend(self.room_label(t, room.id));
                    // Evaluation only: the true type of the room its centroid lies in.
                    let c = godhs_scene::Point2::new(room.centroid[0], room.centroid[1]);
                    let truth = self
                        .truth
                        .iter()
                        .find(|(poly, _)| godhs_scene::point_in_polygon(c, poly))
                        .map(|(_, ty)| ty.clone());
                    if let Some(ty) = truth {
                        out.push(text(
                            t,
                            "evaluation/segmented_room_types",
                            room.id,
                            at(c.x, c.y, 0.05),
                            format!("(true: {ty})"),
                            rgba([0.6, 0.6, 0.6], 1.0),
                        ));
                    }
                }
                self.carriers = world.carriers;
                for (k, c) in self.carriers.iter().enumerate() {
                    let b = carrier_box(c);
                    let mut m = marker(t, "carriers", k, MARKER_CUBE);
                    m.pose = b.center;
                    m.scale = b.size;
                    m.color = rgba([0.6, 0.6, 0.6], 0.5);
                    out.push(m);
                    out.extend(self.carrier_label(t, k));
                }
            }
            Event::Decision { record, .. } if record.query == "infer_room" => {
                let room = record
                    .about
                    .strip_prefix("room ")
                    .and_then(|r| r.split(':').next())
                    .and_then(|r| r.trim().parse::<usize>().ok())?;
                let ty = record.answer.first()?.clone();
                self.rooms.get_mut(&room)?.1 = ty;
                out.extend(self.room_label(t, room));
            }
            Event::Decision { record, .. } if record.query == "sort_carriers" => {
                for (r, track) in record.answer.iter().enumerate() {
                    self.ranks.insert(track.clone(), r);
                }
                for track in &record.answer {
                    if let Some(k) = self.carriers.iter().position(|c| &c.track == track) {
                        out.extend(self.carrier_label(t, k));
                    }
                }
            }
            Event::View { carrier, feature, camera, base, target_seen, .. } => {
                let k = self.views;
                self.views += 1;
                let mut arrow = marker(t, "chassis", k, MARKER_ARROW);
                arrow.pose = Pose {
                    position: Point { x: base[0], y: base[1], z: 0.05 },
                    orientation: Quaternion::from_yaw(base[2]),
                };
                arrow.scale = Vector3 { x: 0.35, y: 0.06, z: 0.06 };
                arrow.color = rgba([0.12, 0.47, 0.71], 1.0);
                out.push(arrow);
                let mut cam = marker(t, "camera", k, MARKER_SPHERE);
                cam.pose = at(camera[0], camera[1], camera[2]);
                cam.scale = Vector3 { x: 0.08, y: 0.08, z: 0.08 };
                cam.color = if *target_seen {
                    rgba([0.17, 0.63, 0.17], 1.0)
                } else {
                    rgba([1.0, 0.5, 0.05], 1.0)
                };
                out.push(cam);
                let unit = (carrier.clone(), feature.clone());
                if self.units.last() != Some(&unit) {
                    self.units.push(unit);
                    let n = self.units.len();
                    if let Some(c) = self.carriers.iter().find(|c| &c.track == carrier) {
                        let z = c.elevation_m + c.size_m[2] + 0.35 + 0.2 * (n % 3) as f64;
                        out.push(text(
                            t,
                            "searched",
                            n,
                            at(c.position[0], c.position[1], z),
                            format!("{n}. {carrier} {feature}"),
                            rgba([1.0, 0.5, 0.05], 1.0),
                        ));
                    }
                }
            }
            Event::Found { label, position, .. } => {
                let mut m = marker(t, "find", 0, MARKER_SPHERE);
                m.pose = at(position[0], position[1], position[2]);
                m.scale = Vector3 { x: 0.2, y: 0.2, z: 0.2 };
                m.color = rgba([0.17, 0.63, 0.17], 0.8);
                out.push(m);
                out.push(text(
                    t,
                    "find",
                    1,
                    at(position[0], position[1], position[2] + 0.3),
                    format!("found: {label}"),
                    rgba([0.17, 0.63, 0.17], 1.0),
                ));
            }
            Event::Route { points, .. } if points.len() >= 2 => {
                let mut m = marker(t, "route", 0, MARKER_LINE_STRIP);
                m.scale = Vector3 { x: 0.04, y: 0.0, z: 0.0 };
                m.color = rgba([0.84, 0.15, 0.16], 1.0);
                m.points = points.iter().map(|p| Point { x: p[0], y: p[1], z: 0.02 }).collect();
                out.push(m);
            }
            _ => {}
        }
        (!out.is_empty()).then_some(MarkerArray { markers: out })
    }
}

/// The true rooms (outlines and types): ground truth, under `evaluation/`.
pub(crate) fn true_rooms(referee: &Referee) -> MarkerArray {
    let layout = referee.scene.layout();
    let types = &referee.scene.ground_truth().room_types;
    let mut out = Vec::new();
    for (k, room) in layout.rooms.iter().enumerate() {
        let mut m = marker(0.0, "evaluation/rooms", k, MARKER_LINE_STRIP);
        m.scale = Vector3 { x: 0.03, y: 0.0, z: 0.0 };
        m.color = rgba([0.33, 0.33, 0.33], 1.0);
        m.points = room.polygon.iter().map(|p| Point { x: p.x, y: p.y, z: 0.01 }).collect();
        if let Some(first) = m.points.first().copied() {
            m.points.push(first);
        }
        out.push(m);
        let n = room.polygon.len().max(1) as f64;
        let cx = room.polygon.iter().map(|p| p.x).sum::<f64>() / n;
        let cy = room.polygon.iter().map(|p| p.y).sum::<f64>() / n;
        let ty = types.get(&room.id).cloned().unwrap_or_else(|| "?".into());
        out.push(text(
            0.0,
            "evaluation/room_labels",
            k,
            at(cx, cy, 0.6),
            format!("true: {ty}"),
            rgba([0.6, 0.6, 0.6], 1.0),
        ));
    }
    MarkerArray { markers: out }
}

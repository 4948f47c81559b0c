//! godhs's types and the ROS 2 messages of a robot's graph, both ways, with every message a
//! robot sends checked before the search sees it (sizes, finite numbers, frames).
//!
//! How perception is carried (the simulator sends it so; any detector may):
//! - the carriers and doors perception tracks are one `vision_msgs/msg/Detection3DArray` on the
//!   carriers topic: a carrier's `id` is its track, its first hypothesis its class, its box its
//!   estimated pose and size (the underside is the box's bottom); further hypotheses whose class
//!   starts with `godhs/` describe its structure: `godhs/openable`, `godhs/feature/top` (also
//!   `bottom`, `sides`, `inside`). A detection whose class is `door` or `open_passage`, with the
//!   id `door/N`, is a doorway (box centre, width along its x axis);
//! - a camera view is a `Detection3DArray` on the detections topic: a detection whose `id` names
//!   a tracked carrier is that carrier, every other one an item (its class the label, its box
//!   centre the position).

use godhs_msgs::{
    BoundingBox3D, Detection3D, Detection3DArray, Header, JointState, ObjectHypothesis,
    ObjectHypothesisWithPose, OccupancyGrid, Point, Pose, PoseWithCovariance, Quaternion,
    TfMessage, Time, Vector3,
};
use godhs_robot::{
    CameraPose, CarrierSighting, CellState, Detection, DetectionKind, DoorSighting, GridGeometry,
    OccupancyMap,
};
use godhs_scene::{Feature, Pose2};

/// Why a message from the robot was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{topic}: {detail}")]
pub struct BadMessage {
    /// Where it came from.
    pub topic: String,
    /// What is wrong with it.
    pub detail: String,
}

fn bad(topic: &str, detail: impl Into<String>) -> BadMessage {
    BadMessage { topic: topic.to_owned(), detail: detail.into() }
}

/// Seconds as a ROS time (negative or not finite: zero).
pub fn time_of(t_s: f64) -> Time {
    let ns =
        if t_s.is_finite() && t_s > 0.0 { (t_s * 1e9).round().min(u64::MAX as f64) } else { 0.0 };
    Time::from_nanos(ns as u64)
}

/// A ROS time as seconds.
pub fn seconds_of(t: Time) -> f64 {
    t.to_nanos() as f64 / 1e9
}

/// `header` at `t_s` in `frame`.
pub fn header(t_s: f64, frame: &str) -> Header {
    Header { stamp: time_of(t_s), frame_id: frame.to_owned() }
}

/// The robot's map as an `OccupancyGrid` in `frame`.
pub fn grid_of_map(t_s: f64, map: &OccupancyMap, frame: &str) -> OccupancyGrid {
    let mut grid = godhs_record::grid_message(t_s, map);
    grid.header.frame_id = frame.to_owned();
    grid
}

/// A map received on `topic` as the robot's map: checked for sizes, a finite positive
/// resolution, an unrotated origin and the map frame.
pub fn map_of_grid(
    grid: &OccupancyGrid,
    frame: &str,
    topic: &str,
) -> Result<OccupancyMap, BadMessage> {
    let info = &grid.info;
    if grid.header.frame_id != frame {
        return Err(bad(topic, format!("the map is in frame `{}`, not `{frame}`; fix: set ros2.map_frame or publish the map in it", grid.header.frame_id)));
    }
    let r = f64::from(info.resolution);
    if !(r.is_finite() && r > 0.0) {
        return Err(bad(topic, format!("resolution {r} is not a cell size")));
    }
    let n = info.width as usize * info.height as usize;
    if info.width == 0 || info.height == 0 || grid.data.len() != n {
        return Err(bad(
            topic,
            format!("{} x {} cells but {} values", info.width, info.height, grid.data.len()),
        ));
    }
    let o = &info.origin;
    let finite = [
        o.position.x,
        o.position.y,
        o.orientation.x,
        o.orientation.y,
        o.orientation.z,
        o.orientation.w,
    ]
    .iter()
    .all(|v| v.is_finite());
    if !finite {
        return Err(bad(topic, "the origin is not a finite pose"));
    }
    if o.orientation.yaw().abs() > 1e-6 {
        return Err(bad(
            topic,
            "the map's origin is rotated; fix: publish an axis-aligned map (yaw 0)",
        ));
    }
    let geometry = GridGeometry {
        x0: o.position.x,
        y0: o.position.y,
        resolution_m: r,
        width: info.width as usize,
        height: info.height as usize,
    };
    let states: Vec<CellState> = grid
        .data
        .iter()
        .map(|&v| match v {
            0..=19 => CellState::Free,
            65..=100 => CellState::Occupied,
            _ => CellState::Unknown,
        })
        .collect();
    Ok(OccupancyMap::from_states(geometry, &states))
}

/// The base's pose from a `/tf` message: the transform `map_frame -> base_frame`, where the
/// message has it. A transform that is not finite is refused.
pub fn base_of_tf(
    tf: &TfMessage,
    map_frame: &str,
    base_frame: &str,
    topic: &str,
) -> Result<Option<(f64, Pose2)>, BadMessage> {
    for t in &tf.transforms {
        if t.header.frame_id != map_frame || t.child_frame_id != base_frame {
            continue;
        }
        let (p, q) = (t.transform.translation, t.transform.rotation);
        if ![p.x, p.y, p.z, q.x, q.y, q.z, q.w].iter().all(|v| v.is_finite()) {
            return Err(bad(
                topic,
                format!("{map_frame} -> {base_frame} is not a finite transform"),
            ));
        }
        return Ok(Some((seconds_of(t.header.stamp), Pose2::new(p.x, p.y, q.yaw()))));
    }
    Ok(None)
}

/// The arm's joints from a `JointState` naming them (in any order), where it names all seven.
pub fn joints_of(
    js: &JointState,
    names: &[String; 7],
    topic: &str,
) -> Result<Option<[f64; 7]>, BadMessage> {
    if js.position.len() != js.name.len() {
        return Err(bad(
            topic,
            format!("{} names but {} positions", js.name.len(), js.position.len()),
        ));
    }
    let mut q = [0.0; 7];
    for (k, n) in names.iter().enumerate() {
        let Some(i) = js.name.iter().position(|m| m == n) else { return Ok(None) };
        let v = js.position[i];
        if !v.is_finite() {
            return Err(bad(topic, format!("joint `{n}` at {v}")));
        }
        q[k] = v;
    }
    Ok(Some(q))
}

/// The joint state of the arm at `t_s`.
pub fn joint_state(t_s: f64, names: &[String; 7], q: &[f64; 7]) -> JointState {
    JointState {
        header: header(t_s, ""),
        name: names.to_vec(),
        position: q.to_vec(),
        velocity: Vec::new(),
        effort: Vec::new(),
    }
}

fn hypothesis(class: &str, pose: Pose) -> ObjectHypothesisWithPose {
    ObjectHypothesisWithPose {
        hypothesis: ObjectHypothesis { class_id: class.to_owned(), score: 1.0 },
        pose: PoseWithCovariance { pose, covariance: Default::default() },
    }
}

const OPENABLE: &str = "godhs/openable";
const FEATURE: &str = "godhs/feature/";

/// The tracked carriers and doors as one message (module docs).
pub fn carriers_message(
    t_s: f64,
    frame: &str,
    carriers: &[CarrierSighting],
    doors: &[DoorSighting],
) -> Detection3DArray {
    let mut out: Vec<Detection3D> = Vec::new();
    for c in carriers {
        let bbox = godhs_record::carrier_box(c);
        let mut results = vec![hypothesis(&c.label, bbox.center)];
        if c.openable {
            results.push(hypothesis(OPENABLE, bbox.center));
        }
        for f in &c.features {
            results.push(hypothesis(&format!("{FEATURE}{}", f.as_str()), bbox.center));
        }
        out.push(Detection3D { header: header(t_s, frame), results, bbox, id: c.track.clone() });
    }
    for d in doors {
        let yaw = d.along[1].atan2(d.along[0]);
        let bbox = BoundingBox3D {
            center: Pose {
                position: Point { x: d.center[0], y: d.center[1], z: 1.0 },
                orientation: Quaternion::from_yaw(yaw),
            },
            size: Vector3 { x: d.width_m, y: 0.1, z: 2.0 },
        };
        let class = if d.open_passage { "open_passage" } else { "door" };
        out.push(Detection3D {
            header: header(t_s, frame),
            results: vec![hypothesis(class, bbox.center)],
            bbox,
            id: format!("door/{}", d.index),
        });
    }
    Detection3DArray { header: header(t_s, frame), detections: out }
}

fn finite_box(b: &BoundingBox3D) -> bool {
    let (p, q, s) = (b.center.position, b.center.orientation, b.size);
    [p.x, p.y, p.z, q.x, q.y, q.z, q.w, s.x, s.y, s.z].iter().all(|v| v.is_finite())
        && s.x >= 0.0
        && s.y >= 0.0
        && s.z >= 0.0
}

/// The tracked carriers and doors of a carriers message (module docs); a detection in another
/// frame, with no class, or with a box that is not finite is refused.
pub fn sightings_of(
    msg: &Detection3DArray,
    frame: &str,
    topic: &str,
) -> Result<(Vec<CarrierSighting>, Vec<DoorSighting>), BadMessage> {
    let mut carriers = Vec::new();
    let mut doors = Vec::new();
    for (k, d) in msg.detections.iter().enumerate() {
        if d.header.frame_id != frame {
            return Err(bad(
                topic,
                format!("detection {k} is in frame `{}`, not `{frame}`", d.header.frame_id),
            ));
        }
        if !finite_box(&d.bbox) {
            return Err(bad(
                topic,
                format!(
                    "detection {k} (`{}`) has a box that is not finite or has a negative size",
                    d.id
                ),
            ));
        }
        let Some(first) = d.results.first() else {
            return Err(bad(topic, format!("detection {k} (`{}`) has no class hypothesis", d.id)));
        };
        let class = first.hypothesis.class_id.as_str();
        let c = d.bbox.center.position;
        let yaw = d.bbox.center.orientation.yaw();
        if class == "door" || class == "open_passage" {
            let index =
                d.id.strip_prefix("door/").and_then(|n| n.parse().ok()).ok_or_else(|| {
                    bad(topic, format!("doorway {k} has id `{}`, not door/N", d.id))
                })?;
            doors.push(DoorSighting {
                index,
                center: [c.x, c.y],
                along: [yaw.cos(), yaw.sin()],
                width_m: d.bbox.size.x,
                open_passage: class == "open_passage",
            });
            continue;
        }
        if d.id.is_empty() {
            return Err(bad(topic, format!("carrier {k} (`{class}`) has no tracking id")));
        }
        let hints: Vec<&str> =
            d.results[1..].iter().map(|h| h.hypothesis.class_id.as_str()).collect();
        let mut features: Vec<Feature> =
            hints.iter().filter_map(|h| h.strip_prefix(FEATURE).and_then(Feature::parse)).collect();
        if features.is_empty() {
            features.push(Feature::Top);
        }
        let s = d.bbox.size;
        carriers.push(CarrierSighting {
            track: d.id.clone(),
            label: class.to_owned(),
            position: [c.x, c.y],
            yaw_rad: yaw,
            size_m: [s.x, s.y, s.z],
            elevation_m: c.z - s.z / 2.0,
            openable: hints.contains(&OPENABLE),
            features,
        });
    }
    Ok((carriers, doors))
}

/// The detections of one camera view, seen from `camera`: a detection whose id is in `tracked`
/// is that carrier, every other an item (module docs).
pub fn detections_of(
    msg: &Detection3DArray,
    frame: &str,
    camera: &CameraPose,
    tracked: &[CarrierSighting],
    topic: &str,
) -> Result<Vec<Detection>, BadMessage> {
    let mut out = Vec::new();
    for (k, d) in msg.detections.iter().enumerate() {
        if d.header.frame_id != frame {
            return Err(bad(
                topic,
                format!("detection {k} is in frame `{}`, not `{frame}`", d.header.frame_id),
            ));
        }
        let Some(first) = d.results.first() else {
            return Err(bad(topic, format!("detection {k} has no class hypothesis")));
        };
        let p = first.pose.pose.position;
        let b = d.bbox.center.position;
        let pos = if [p.x, p.y, p.z].iter().all(|v| v.is_finite())
            && (p.x, p.y, p.z) != (0.0, 0.0, 0.0)
        {
            [p.x, p.y, p.z]
        } else {
            [b.x, b.y, b.z]
        };
        if !pos.iter().all(|v| v.is_finite()) {
            return Err(bad(
                topic,
                format!(
                    "detection {k} (`{}`) is not at a finite position",
                    first.hypothesis.class_id
                ),
            ));
        }
        let c = camera.translation.vector;
        let distance_m =
            ((pos[0] - c.x).powi(2) + (pos[1] - c.y).powi(2) + (pos[2] - c.z).powi(2)).sqrt();
        let carrier = !d.id.is_empty() && tracked.iter().any(|t| t.track == d.id);
        out.push(Detection {
            kind: if carrier { DetectionKind::Carrier } else { DetectionKind::Item },
            label: first.hypothesis.class_id.clone(),
            position: pos,
            distance_m,
            track: carrier.then(|| d.id.clone()),
        });
    }
    Ok(out)
}

/// One camera view's detections as a message (godhs-record's layout, in `frame`).
pub fn view_message(
    t_s: f64,
    frame: &str,
    dets: &[Detection],
    carriers: &[CarrierSighting],
) -> Detection3DArray {
    let mut msg = godhs_record::detections_message(t_s, dets, carriers);
    msg.header.frame_id = frame.to_owned();
    for d in &mut msg.detections {
        d.header.frame_id = frame.to_owned();
    }
    msg
}

/// The points of `cloud` inside the box of carrier `c` grown by `pad_m`.
pub fn points_in_box(points: &[[f64; 3]], c: &CarrierSighting, pad_m: f64) -> Vec<[f64; 3]> {
    let pose = Pose2::new(c.position[0], c.position[1], c.yaw_rad);
    let (hx, hy) = (c.size_m[0] / 2.0 + pad_m, c.size_m[1] / 2.0 + pad_m);
    let (z0, z1) = (c.elevation_m - pad_m, c.elevation_m + c.size_m[2] + pad_m);
    points
        .iter()
        .filter(|p| {
            let l = pose.inverse_transform(godhs_scene::Point2::new(p[0], p[1]));
            l.x.abs() <= hx && l.y.abs() <= hy && p[2] >= z0 && p[2] <= z1
        })
        .copied()
        .collect()
}

/// A carrier's box as surface points (its top and four sides, `step_m` apart): what a focused
/// scan reports where the robot gives no point cloud.
pub fn box_surface(c: &CarrierSighting, step_m: f64) -> Vec<[f64; 3]> {
    let pose = Pose2::new(c.position[0], c.position[1], c.yaw_rad);
    let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
    let (z0, z1) = (c.elevation_m, c.elevation_m + c.size_m[2]);
    let n = |len: f64| ((len / step_m).ceil() as usize).clamp(1, 400);
    let lerp = |a: f64, b: f64, k: usize, m: usize| a + (b - a) * k as f64 / m as f64;
    let mut local: Vec<[f64; 3]> = Vec::new();
    let (nx, ny, nz) = (n(2.0 * hx), n(2.0 * hy), n(z1 - z0));
    for a in 0..=nx {
        for b in 0..=ny {
            local.push([lerp(-hx, hx, a, nx), lerp(-hy, hy, b, ny), z1]);
        }
    }
    for k in 0..=nz {
        let z = lerp(z0, z1, k, nz);
        for a in 0..=nx {
            local.push([lerp(-hx, hx, a, nx), -hy, z]);
            local.push([lerp(-hx, hx, a, nx), hy, z]);
        }
        for b in 0..=ny {
            local.push([-hx, lerp(-hy, hy, b, ny), z]);
            local.push([hx, lerp(-hy, hy, b, ny), z]);
        }
    }
    local
        .into_iter()
        .map(|[x, y, z]| {
            let w = pose.transform(godhs_scene::Point2::new(x, y));
            [w.x, w.y, z]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use godhs_scene::Point2;

    fn sighting() -> CarrierSighting {
        CarrierSighting {
            track: "fridge".into(),
            label: "fridge".into(),
            position: [1.0, 2.0],
            yaw_rad: 0.5,
            size_m: [0.7, 0.8, 1.8],
            elevation_m: 0.0,
            openable: true,
            features: vec![Feature::Top, Feature::Inside],
        }
    }

    #[test]
    fn a_map_survives_the_grid_both_ways() {
        let g = GridGeometry::covering(Point2::new(-1.0, 0.5), Point2::new(2.0, 2.0), 0.05);
        let mut m = OccupancyMap::new(g);
        m.integrate_beam(Point2::new(-0.9, 1.0), Point2::new(1.5, 1.2), true);
        let grid = grid_of_map(3.0, &m, "map");
        let back = map_of_grid(&grid, "map", "/map").unwrap();
        assert_eq!(back.states(), m.states());
        assert_eq!(back.geometry.width, g.width);
        assert!((back.geometry.x0 - g.x0).abs() < 1e-12);
    }

    #[test]
    fn bad_maps_are_refused_with_the_topic() {
        let g = GridGeometry::covering(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0), 0.1);
        let good = grid_of_map(0.0, &OccupancyMap::new(g), "map");
        let mut short = good.clone();
        short.data.pop();
        let mut nan = good.clone();
        nan.info.origin.position.x = f64::NAN;
        let mut rotated = good.clone();
        rotated.info.origin.orientation = Quaternion::from_yaw(0.3);
        let mut zero = good.clone();
        zero.info.resolution = 0.0;
        for (m, frame) in
            [(short, "map"), (nan, "map"), (rotated, "map"), (zero, "map"), (good, "odom")]
        {
            let e = map_of_grid(&m, frame, "/map").unwrap_err();
            assert_eq!(e.topic, "/map");
        }
    }

    #[test]
    fn carriers_and_doors_survive_their_message() {
        let door = DoorSighting {
            index: 3,
            center: [0.5, 0.5],
            along: [0.0, 1.0],
            width_m: 0.9,
            open_passage: false,
        };
        let msg = carriers_message(1.0, "map", &[sighting()], std::slice::from_ref(&door));
        let (cs, ds) = sightings_of(&msg, "map", "/c").unwrap();
        let c = &cs[0];
        assert_eq!((c.track.as_str(), c.label.as_str(), c.openable), ("fridge", "fridge", true));
        assert_eq!(c.features, vec![Feature::Top, Feature::Inside]);
        assert!((c.yaw_rad - 0.5).abs() < 1e-12 && c.elevation_m.abs() < 1e-12);
        assert_eq!(ds[0].index, 3);
        assert!((ds[0].along[1] - 1.0).abs() < 1e-12 && (ds[0].width_m - 0.9).abs() < 1e-12);
    }

    #[test]
    fn malformed_detections_are_refused() {
        let good = carriers_message(1.0, "map", &[sighting()], &[]);
        let mut nan = good.clone();
        nan.detections[0].bbox.size.x = f64::NAN;
        let mut no_class = good.clone();
        no_class.detections[0].results.clear();
        let mut no_id = good.clone();
        no_id.detections[0].id.clear();
        let mut frame = good.clone();
        frame.detections[0].header.frame_id = "odom".into();
        for m in [nan, no_class, no_id, frame] {
            assert!(sightings_of(&m, "map", "/godhs/carriers").is_err());
        }
    }

    #[test]
    fn tf_gives_the_base_and_refuses_nan() {
        let mut tf = godhs_record::tf_message(2.5, Pose2::new(1.0, -2.0, 0.7), None);
        let (t, p) = base_of_tf(&tf, "map", "base_link", "/tf").unwrap().unwrap();
        assert!((t - 2.5).abs() < 1e-9 && (p.yaw_rad - 0.7).abs() < 1e-12 && p.x == 1.0);
        assert_eq!(base_of_tf(&tf, "map", "base_footprint", "/tf").unwrap(), None);
        tf.transforms[0].transform.translation.x = f64::NAN;
        assert!(base_of_tf(&tf, "map", "base_link", "/tf").is_err());
    }

    #[test]
    fn joints_by_name_in_any_order() {
        let names: [String; 7] = std::array::from_fn(|i| format!("j{i}"));
        let mut js = joint_state(0.0, &names, &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
        js.name.reverse();
        js.position.reverse();
        assert_eq!(
            joints_of(&js, &names, "/js").unwrap(),
            Some([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
        );
        js.position.pop();
        assert!(joints_of(&js, &names, "/js").is_err());
    }

    #[test]
    fn box_surface_lies_on_the_box() {
        let c = sighting();
        let pts = box_surface(&c, 0.05);
        assert!(pts.len() > 100);
        assert_eq!(points_in_box(&pts, &c, 1e-9).len(), pts.len());
    }
}

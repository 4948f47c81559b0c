//! godhs's types as ROS 2 messages.

use godhs_msgs::{
    BoundingBox3D, Detection3D, Detection3DArray, Header, MapMetaData, ObjectHypothesis,
    ObjectHypothesisWithPose, OccupancyGrid, Point, Pose, PoseWithCovariance, Quaternion,
    TfMessage, Time, Transform, TransformStamped, Vector3,
};
use godhs_robot::{CameraPose, CarrierSighting, CellState, Detection, OccupancyMap};
use godhs_scene::Pose2;

use crate::{BASE_FRAME, CAMERA_FRAME, MAP_FRAME};

/// Simulated seconds as a ROS time (negative or not finite: zero).
pub(crate) fn time_of(t_s: f64) -> Time {
    Time::from_nanos(nanos(t_s))
}

/// Simulated seconds as nanoseconds (negative or not finite: zero).
pub(crate) fn nanos(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e9).round().min(u64::MAX as f64) as u64
    } else {
        0
    }
}

pub(crate) fn header(t_s: f64, frame: &str) -> Header {
    Header { stamp: time_of(t_s), frame_id: frame.to_owned() }
}

fn stamped(t_s: f64, parent: &str, child: &str, transform: Transform) -> TransformStamped {
    TransformStamped { header: header(t_s, parent), child_frame_id: child.to_owned(), transform }
}

/// The base's pose as the transform map -> base_link.
fn base_transform(base: Pose2) -> Transform {
    Transform {
        translation: Vector3 { x: base.x, y: base.y, z: 0.0 },
        rotation: Quaternion::from_yaw(base.yaw_rad),
    }
}

/// The camera's pose relative to the base: base_link -> camera.
pub fn camera_transform(base: Pose2, camera: &CameraPose) -> Transform {
    let base_iso = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(base.x, base.y, 0.0),
        nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), base.yaw_rad),
    );
    let rel = base_iso.inverse() * camera;
    let q = rel.rotation.quaternion();
    Transform {
        translation: Vector3 { x: rel.translation.x, y: rel.translation.y, z: rel.translation.z },
        rotation: Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
    }
}

/// `/tf` at `t_s`: map -> base_link, and base_link -> camera where the camera's pose is given.
pub fn tf_message(t_s: f64, base: Pose2, camera: Option<&CameraPose>) -> TfMessage {
    let mut transforms = vec![stamped(t_s, MAP_FRAME, BASE_FRAME, base_transform(base))];
    if let Some(c) = camera {
        transforms.push(stamped(t_s, BASE_FRAME, CAMERA_FRAME, camera_transform(base, c)));
    }
    TfMessage { transforms }
}

/// The robot's occupancy map as `nav_msgs/msg/OccupancyGrid` (0 free, 100 occupied, -1 unknown;
/// row-major from the lower-left cell, as both grids are laid out).
pub fn grid_message(t_s: f64, map: &OccupancyMap) -> OccupancyGrid {
    let g = map.geometry;
    let data = (0..g.len())
        .map(|i| match map.state(i) {
            CellState::Unknown => -1,
            CellState::Free => 0,
            CellState::Occupied => 100,
        })
        .collect();
    OccupancyGrid {
        header: header(t_s, MAP_FRAME),
        info: MapMetaData {
            map_load_time: time_of(t_s),
            resolution: g.resolution_m as f32,
            width: u32::try_from(g.width).unwrap_or(u32::MAX),
            height: u32::try_from(g.height).unwrap_or(u32::MAX),
            origin: Pose {
                position: Point { x: g.x0, y: g.y0, z: 0.0 },
                orientation: Quaternion::default(),
            },
        },
        data,
    }
}

/// The size given to an item's box: the detector reports a centre, not an extent.
pub(crate) const ITEM_BOX_M: f64 = 0.1;

fn hypothesis(label: &str, pose: Pose) -> ObjectHypothesisWithPose {
    ObjectHypothesisWithPose {
        hypothesis: ObjectHypothesis { class_id: label.to_owned(), score: 1.0 },
        pose: PoseWithCovariance { pose, covariance: Default::default() },
    }
}

/// A carrier's box as the detector estimated it (the box's bottom is its underside).
pub fn carrier_box(c: &CarrierSighting) -> BoundingBox3D {
    BoundingBox3D {
        center: Pose {
            position: Point {
                x: c.position[0],
                y: c.position[1],
                z: c.elevation_m + c.size_m[2] / 2.0,
            },
            orientation: Quaternion::from_yaw(c.yaw_rad),
        },
        size: Vector3 { x: c.size_m[0], y: c.size_m[1], z: c.size_m[2] },
    }
}

/// One view's detections (items: a 0.1 m box at the reported centre, score 1, no id;
/// carriers: their tracked box where `carriers` has it, with the track as id).
pub fn detections_message(
    t_s: f64,
    detections: &[Detection],
    carriers: &[CarrierSighting],
) -> Detection3DArray {
    let out = detections
        .iter()
        .map(|d| {
            let [x, y, z] = d.position;
            let pose = Pose { position: Point { x, y, z }, orientation: Quaternion::default() };
            let tracked = d.track.as_deref().and_then(|t| carriers.iter().find(|c| c.track == t));
            let bbox = tracked.map(carrier_box).unwrap_or(BoundingBox3D {
                center: pose,
                size: Vector3 { x: ITEM_BOX_M, y: ITEM_BOX_M, z: ITEM_BOX_M },
            });
            Detection3D {
                header: header(t_s, MAP_FRAME),
                results: vec![hypothesis(&d.label, pose)],
                bbox,
                id: d.track.clone().unwrap_or_default(),
            }
        })
        .collect();
    Detection3DArray { header: header(t_s, MAP_FRAME), detections: out }
}

/// A focused scan as one detection: the scanned carrier's box, its track as id.
pub(crate) fn scan_message(t_s: f64, carrier: &CarrierSighting) -> Detection3DArray {
    let bbox = carrier_box(carrier);
    Detection3DArray {
        header: header(t_s, MAP_FRAME),
        detections: vec![Detection3D {
            header: header(t_s, MAP_FRAME),
            results: vec![hypothesis(&carrier.label, bbox.center)],
            bbox,
            id: carrier.track.clone(),
        }],
    }
}

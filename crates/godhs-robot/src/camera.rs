//! The hand camera: frustum, range and occlusion tests, and what a detector reports.
//!
//! An object is seen when at least one of 15 sample points of its box (its centre, its corners
//! pulled 20% towards the centre, its face centres pulled 10% in) lies inside the frustum, within
//! `near_m..=far_m`, and the straight ray to it reaches it without striking another solid of the
//! optical world (see the simulator's world or the robot's sensed occluders). A detection carries a label and a position, as a
//! detector would give them; for items it never carries the scene's id.

use godhs_scene::{Point3, Pose2};
use nalgebra::{Isometry3, Point3 as NPoint3, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::solid::{Owner, SolidSet};
use crate::spec::CameraConfig;

/// A camera pose: looks along its local +x with +z up.
pub type CameraPose = Isometry3<f64>;

/// A camera pose from a position, a yaw about +z and a pitch (positive looks down).
pub fn camera_looking(position: Point3, yaw_rad: f64, pitch_down_rad: f64) -> CameraPose {
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch_down_rad);
    Isometry3::from_parts(nalgebra::Translation3::new(position.x, position.y, position.z), r)
}

/// A camera at `position` looking at `target` (with +z kept up where possible).
pub fn camera_looking_at(position: Point3, target: Point3) -> CameraPose {
    let (dx, dy, dz) = (target.x - position.x, target.y - position.y, target.z - position.z);
    let yaw = dy.atan2(dx);
    let pitch = (-dz).atan2(dx.hypot(dy));
    camera_looking(position, yaw, pitch)
}

/// An oriented box to be seen: centre, half extents, yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Box centre.
    pub center: Point3,
    /// Half extents along the box's local axes.
    pub half: [f64; 3],
    /// Yaw of the box.
    pub yaw_rad: f64,
}

impl Target {
    /// The 15 sample points of the box.
    pub fn samples(&self) -> Vec<Point3> {
        let pose = Pose2::new(self.center.x, self.center.y, self.yaw_rad);
        let mut local: Vec<[f64; 3]> = vec![[0.0, 0.0, 0.0]];
        for sx in [-0.8, 0.8] {
            for sy in [-0.8, 0.8] {
                for sz in [-0.8, 0.8] {
                    local.push([sx, sy, sz]);
                }
            }
        }
        for (a, s) in [(0, 0.9), (0, -0.9), (1, 0.9), (1, -0.9), (2, 0.9), (2, -0.9)] {
            let mut v = [0.0; 3];
            v[a] = s;
            local.push(v);
        }
        local
            .into_iter()
            .map(|[x, y, z]| {
                let p =
                    pose.transform(godhs_scene::Point2::new(x * self.half[0], y * self.half[1]));
                Point3::new(p.x, p.y, self.center.z + z * self.half[2])
            })
            .collect()
    }
}

/// Whether `p` lies in the camera's frustum and range; returns its distance if so.
pub fn in_frustum(cfg: &CameraConfig, camera: &CameraPose, p: Point3) -> Option<f64> {
    let local = camera.inverse_transform_point(&NPoint3::new(p.x, p.y, p.z));
    let d = local.coords.norm();
    if local.x <= 0.0 || d < cfg.near_m || d > cfg.far_m {
        return None;
    }
    let h = local.y.atan2(local.x).abs();
    let v = local.z.atan2(local.x).abs();
    (h <= cfg.hfov_rad / 2.0 && v <= cfg.vfov_rad / 2.0).then_some(d)
}

/// The distance to the nearest visible sample point of `target`, if any is visible.
pub fn visible(
    cfg: &CameraConfig,
    camera: &CameraPose,
    target: &Target,
    occluders: &SolidSet,
    own: Option<Owner>,
) -> Option<f64> {
    let eye = camera.translation.vector;
    let from = [eye.x, eye.y, eye.z];
    let mut best: Option<f64> = None;
    for p in target.samples() {
        let Some(d) = in_frustum(cfg, camera, p) else { continue };
        if best.is_some_and(|b| b <= d) {
            continue;
        }
        if occluders.line_of_sight(from, [p.x, p.y, p.z], 0.01, own) {
            best = Some(d);
        }
    }
    best
}

/// How much of a target a camera sees: the nearest visible sample's distance and point, and the
/// share of its sample points hidden (out of the frame, out of range or behind a solid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Visibility {
    /// Distance to the nearest visible sample point, metres.
    pub distance_m: f64,
    /// That sample point.
    pub nearest: Point3,
    /// Share of the target's sample points not visible, in `[0, 1)`.
    pub hidden_share: f64,
}

/// Like [`visible`], with the hidden share of the target's samples (every sample's line of
/// sight is traced, so this costs more).
pub fn visibility(
    cfg: &CameraConfig,
    camera: &CameraPose,
    target: &Target,
    occluders: &SolidSet,
    own: Option<Owner>,
) -> Option<Visibility> {
    let eye = camera.translation.vector;
    let from = [eye.x, eye.y, eye.z];
    let samples = target.samples();
    let mut best: Option<(f64, Point3)> = None;
    let mut seen = 0usize;
    for p in &samples {
        let Some(d) = in_frustum(cfg, camera, *p) else { continue };
        if occluders.line_of_sight(from, [p.x, p.y, p.z], 0.01, own) {
            seen += 1;
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, *p));
            }
        }
    }
    best.map(|(distance_m, nearest)| Visibility {
        distance_m,
        nearest,
        hidden_share: 1.0 - seen as f64 / samples.len().max(1) as f64,
    })
}

/// What the detector reports for one object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Detection {
    /// Item or carrier.
    pub kind: DetectionKind,
    /// The label the detector gives.
    pub label: String,
    /// Estimated centre of the object.
    pub position: [f64; 3],
    /// Distance from the camera, metres.
    pub distance_m: f64,
    /// For carriers: the id under which the perception tracks it (carriers are visible
    /// furniture, not hidden state). Items carry none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track: Option<String>,
}

/// The kind of a detected object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DetectionKind {
    /// A small object.
    Item,
    /// Furniture or an appliance.
    Carrier,
}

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
    let (tan_h, tan_v) = half_tangents(cfg);
    (within_half_angle(local.y, local.x, cfg.hfov_rad / 2.0, tan_h)
        && within_half_angle(local.z, local.x, cfg.vfov_rad / 2.0, tan_v))
    .then_some(d)
}

/// Half angles up to this take the tangent test of [`within_half_angle`] (wider ones, near a
/// right angle, always take the arc tangent).
const TANGENT_TEST_MAX_RAD: f64 = 1.4;

/// Relative band around the frustum's edge inside which [`within_half_angle`] takes the arc
/// tangent: far wider than the tangent's and the product's rounding (a few units in the last
/// place, about 1e-15), and narrow enough that almost every point is decided without it.
const EDGE_BAND: f64 = 1e-9;

/// `atan2(a, x).abs() <= half` for `x > 0`, the same answer to the bit, mostly without the arc
/// tangent: for `0 < half <= 1.4` it is `|a| <= x tan(half)`, and a point clearly inside or
/// outside that (by [`EDGE_BAND`] of it) is decided by the comparison; one in the band, and
/// every point of a wider or degenerate half angle, by the arc tangent as before. (Within the
/// band's margin the arc tangent, correct to an ulp or so, cannot disagree with the exact
/// comparison: at a half angle `h` the band moves the angle by about `1e-9 sin h cos h`,
/// millions of ulps of `h` for every `h` up to 1.4.)
fn within_half_angle(a: f64, x: f64, half: f64, tan_half: f64) -> bool {
    if half > 0.0 && half <= TANGENT_TEST_MAX_RAD {
        let edge = x * tan_half;
        if edge.is_normal() {
            let s = a.abs();
            if s <= edge * (1.0 - EDGE_BAND) {
                return true;
            }
            if s >= edge * (1.0 + EDGE_BAND) {
                return false;
            }
        }
    }
    a.atan2(x).abs() <= half
}

/// `tan(hfov / 2)` and `tan(vfov / 2)` of `cfg`, computed once per thread for the last fields
/// of view asked (every camera of a run has the same).
fn half_tangents(cfg: &CameraConfig) -> (f64, f64) {
    use std::cell::Cell;
    /// The fields of view's bits and their half tangents.
    type Memo = Option<([u64; 2], (f64, f64))>;
    thread_local! {
        static LAST: Cell<Memo> = const { Cell::new(None) };
    }
    let key = [cfg.hfov_rad.to_bits(), cfg.vfov_rad.to_bits()];
    LAST.with(|last| match last.get() {
        Some((k, t)) if k == key => t,
        _ => {
            let t = ((cfg.hfov_rad / 2.0).tan(), (cfg.vfov_rad / 2.0).tan());
            last.set(Some((key, t)));
            t
        }
    })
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

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    #[test]
    fn the_tangent_test_answers_as_the_arc_tangent_does_on_and_near_the_edge() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut checked = 0;
        for _ in 0..20_000 {
            let half = match rng.random_range(0..4) {
                0 => rng.random_range(1e-6..0.1),
                1 => rng.random_range(0.1..1.4),
                2 => rng.random_range(1.4..3.2),
                _ => [0.0, -0.5, std::f64::consts::FRAC_PI_2, 30f64.to_radians()]
                    [rng.random_range(0..4)],
            };
            let x = 10f64.powf(rng.random_range(-4.0..2.0));
            let edge = x * half.tan();
            // Points on the edge, a few ulps either side, in the band and clearly off it.
            let rel = [
                0.0, 1e-16, -1e-16, 3e-16, -3e-16, 1e-12, -1e-12, 5e-10, -5e-10, 2e-9, -2e-9, 0.3,
                -0.3,
            ];
            for r in rel {
                for sign in [1.0, -1.0] {
                    let a = sign * edge * (1.0 + r);
                    let want = a.atan2(x).abs() <= half;
                    assert_eq!(
                        within_half_angle(a, x, half, half.tan()),
                        want,
                        "a {a} x {x} half {half}"
                    );
                    checked += 1;
                }
            }
            let a = rng.random_range(-100.0..100.0);
            assert_eq!(within_half_angle(a, x, half, half.tan()), a.atan2(x).abs() <= half);
        }
        assert!(checked > 100_000);
    }

    #[test]
    fn in_frustum_sees_ahead_and_not_beside_or_behind() {
        let cfg = CameraConfig::default();
        let cam = camera_looking(Point3::new(0.0, 0.0, 1.0), 0.0, 0.0);
        assert!(in_frustum(&cfg, &cam, Point3::new(1.0, 0.0, 1.0)).is_some());
        assert!(in_frustum(&cfg, &cam, Point3::new(-1.0, 0.0, 1.0)).is_none());
        let wide = (cfg.hfov_rad / 2.0 + 0.01).tan();
        assert!(in_frustum(&cfg, &cam, Point3::new(1.0, wide, 1.0)).is_none());
        let narrow = (cfg.hfov_rad / 2.0 - 0.01).tan();
        assert!(in_frustum(&cfg, &cam, Point3::new(1.0, narrow, 1.0)).is_some());
        // Another field of view on the same thread: the tangents follow it.
        let tight = CameraConfig { hfov_rad: 0.2, ..cfg };
        assert!(in_frustum(&tight, &cam, Point3::new(1.0, narrow, 1.0)).is_none());
        assert!(in_frustum(&cfg, &cam, Point3::new(1.0, narrow, 1.0)).is_some());
    }
}

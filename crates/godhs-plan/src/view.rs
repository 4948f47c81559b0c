//! End-effector (camera) poses and when one covers a feature point (paper Sec. III-B, stage 2).
//!
//! An EE pose is `(x, y, z, phi, theta, psi)`: position, roll about the optical axis, elevation
//! `theta` (positive looks up) and heading `psi`, so that the view direction is the paper's
//! `v_dir = (cos theta cos psi, cos theta sin psi, sin theta)`. The camera frame looks along its
//! local +x with +z up (as in `godhs_robot::camera`).
//!
//! A point is covered when:
//! 1. the paper's horizontal and vertical angle conditions hold: the angle between the view
//!    direction and the point, projected onto the camera's horizontal plane, is below
//!    FoV_h / 2, and projected onto its vertical plane, below FoV_v / 2. The paper writes the
//!    projections with world components; read in the camera's own frame, where they mean what
//!    the text says, they are exactly `godhs_robot::in_frustum`;
//! 2. it lies within the camera's range (`near_m..=far_m`);
//! 3. its surface faces the camera: the angle between its normal and the direction to the
//!    camera is at most [`ViewConfig::max_incidence_rad`] (a point seen edge-on shows nothing);
//! 4. nothing occludes it: the segment from the camera stops 1 cm short of the point without
//!    striking a solid of the scene near the carrier, or of the carrier's own shape (its shell
//!    when open, its top slab for a table; see `godhs_robot::carrier_optical_shape`);
//! 5. when [`ViewConfig::fit_target_m`] is above 0 (`--fit-target-m`, off by default), a target
//!    standing on the point fits in the frame and range: every sample point of a box of that
//!    edge resting on it, on its normal's side, is in the frustum (the samples the simulator's
//!    camera counts; what hides them behind a solid is not asked, the point itself being in
//!    sight). For a detector that misses what it sees only in part; one that sees a target from
//!    any part of it needs only the point.

use godhs_robot::CameraConfig;
use godhs_robot::{camera_looking, in_frustum, CameraPose, Target};
use godhs_robot::{Owner, Solid};
use godhs_scene::Point3;
use nalgebra::{UnitQuaternion, Vector3};
use parry3d::math::Vector;
use parry3d::query::{Ray, RayCast};
use serde::Serialize;

use crate::features::SurfacePoint;

/// A camera pose in the paper's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EePose {
    /// Position x, metres.
    pub x: f64,
    /// Position y, metres.
    pub y: f64,
    /// Position z, metres.
    pub z: f64,
    /// Roll about the optical axis (phi), radians.
    pub roll: f64,
    /// Elevation of the view direction (theta), radians, positive up.
    pub pitch: f64,
    /// Heading of the view direction (psi), radians.
    pub yaw: f64,
}

impl EePose {
    /// A pose at `from` looking at `at`, roll zero.
    pub fn looking_at(from: [f64; 3], at: [f64; 3]) -> Self {
        let (dx, dy, dz) = (at[0] - from[0], at[1] - from[1], at[2] - from[2]);
        Self {
            x: from[0],
            y: from[1],
            z: from[2],
            roll: 0.0,
            pitch: dz.atan2(dx.hypot(dy)),
            yaw: dy.atan2(dx),
        }
    }

    /// The same view rolled by `roll` radians about its optical axis.
    pub fn rolled(self, roll: f64) -> Self {
        Self { roll: godhs_scene::normalize_angle(self.roll + roll), ..self }
    }

    /// Position.
    pub fn position(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// The camera frame.
    pub fn camera(&self) -> CameraPose {
        let base = camera_looking(Point3::new(self.x, self.y, self.z), self.yaw, -self.pitch);
        base * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.roll)
    }

    /// The unit view direction (the paper's `v_dir`).
    pub fn direction(&self) -> [f64; 3] {
        let (sp, cp) = self.pitch.sin_cos();
        let (sy, cy) = self.yaw.sin_cos();
        [cp * cy, cp * sy, sp]
    }

    /// Straight-line distance between two poses' positions, metres.
    pub fn distance(&self, o: &EePose) -> f64 {
        ((self.x - o.x).powi(2) + (self.y - o.y).powi(2) + (self.z - o.z).powi(2)).sqrt()
    }
}

/// Coverage settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ViewConfig {
    /// Field of view and range.
    pub camera: CameraConfig,
    /// Largest angle between a point's normal and the direction to the camera, radians.
    pub max_incidence_rad: f64,
    /// Edge of the box that must fit in the frame, resting on a point, for a view to cover the
    /// point, metres; 0 (the default) asks only for the point. `--fit-target-m` sets it
    /// ([`FIT_TARGET_M`] is the size measured on train); at most [`MAX_FIT_TARGET_M`].
    pub fit_target_m: f64,
}

impl Default for ViewConfig {
    fn default() -> Self {
        Self {
            camera: CameraConfig::default(),
            max_incidence_rad: 80f64.to_radians(),
            fit_target_m: 0.0,
        }
    }
}

/// A [`ViewConfig::fit_target_m`] for a detector that misses what is partly out of view: 0.15 m,
/// between the median middle (0.13 m) and largest (0.17 m) dimension of the 46 targets of the
/// first 10 ProcTHOR **train** houses' episodes, not tuned. Most of what hides a target from the
/// simulator's camera in those episodes is the frame and range (of the hidden share of the
/// target's sightings, 0.130 of 0.168), and the set cover puts many covered points at the
/// frame's edge, where a target is cut. Measured on the 100 train houses (500 episodes,
/// `docs/experiments/noise.md`, eighth round): godhs-plus under `realistic` 96.6% -> 97.0%, OSR
/// 26.29% -> 24.59%; GODHS 94.4% -> 95.8%, OSR 36.37% -> 30.43%; under `harsh` both gain success
/// and OSR and false finds rise (godhs-plus 0.4% -> 1.6%). Not the default: on val it cost the
/// sweep's time and added false finds (the same round).
pub const FIT_TARGET_M: f64 = 0.15;

/// Largest [`ViewConfig::fit_target_m`] accepted: 1 m, a bound on input (larger than the
/// objects a search looks for), not a tuned value.
pub const MAX_FIT_TARGET_M: f64 = 1.0;

/// Checks a [`ViewConfig::fit_target_m`] given by a user: finite, in [0, [`MAX_FIT_TARGET_M`]].
pub fn check_fit_target_m(m: f64) -> Result<f64, String> {
    if m.is_finite() && (0.0..=MAX_FIT_TARGET_M).contains(&m) {
        Ok(m)
    } else {
        Err(format!(
            "{m} is not a target size in [0, {MAX_FIT_TARGET_M}] metres\n  fix: give the edge of the \
             box a view must fit in its frame, for example {FIT_TARGET_M}, or 0 for the point alone"
        ))
    }
}

/// Whether a box of edge `edge_m` resting on `sp` (on its normal's side) lies wholly in the
/// frame and range of `camera`.
fn fits_in_frame(cfg: &CameraConfig, camera: &CameraPose, sp: &SurfacePoint, edge_m: f64) -> bool {
    let h = edge_m / 2.0;
    // Lifted 5 mm off the surface, as an item rests on it.
    let lift = h + 0.005;
    let at = |k: usize| sp.p[k] + sp.n[k] * lift;
    let target = Target { center: Point3::new(at(0), at(1), at(2)), half: [h, h, h], yaw_rad: 0.0 };
    target.samples().into_iter().all(|q| in_frustum(cfg, camera, q).is_some())
}

/// The solids that can hide a carrier's points: the scene's solids near it (walls, other
/// carriers) and the carrier's own shape.
#[derive(Debug, Clone, Default)]
pub struct Occluders {
    solids: Vec<Solid>,
}

impl Occluders {
    /// Occluders from a list of solids.
    pub fn new(solids: Vec<Solid>) -> Self {
        Self { solids }
    }

    /// The solids of `scene_solids` whose bounding box overlaps `[min, max]` in the plane, except
    /// those of carrier `own`, plus `own_shape`.
    pub fn near(
        scene_solids: &[Solid],
        min: [f64; 2],
        max: [f64; 2],
        own: usize,
        own_shape: Vec<Solid>,
    ) -> Self {
        let mut solids: Vec<Solid> = scene_solids
            .iter()
            .filter(|s| s.owner != Owner::Carrier(own))
            .filter(|s| {
                (s.aabb.maxs.x as f64) >= min[0]
                    && (s.aabb.mins.x as f64) <= max[0]
                    && (s.aabb.maxs.y as f64) >= min[1]
                    && (s.aabb.mins.y as f64) <= max[1]
            })
            .cloned()
            .collect();
        solids.extend(own_shape);
        Self { solids }
    }

    /// The solids.
    pub fn into_solids(self) -> Vec<Solid> {
        self.solids
    }

    /// How many solids there are.
    pub fn len(&self) -> usize {
        self.solids.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.solids.is_empty()
    }

    /// Whether the segment from `a` to `b`, stopped `margin_m` short of `b`, strikes no solid.
    pub fn clear(&self, a: [f64; 3], b: [f64; 3], margin_m: f64) -> bool {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if len <= margin_m {
            return true;
        }
        let ray = Ray::new(
            Vector::new(a[0] as f32, a[1] as f32, a[2] as f32),
            Vector::new((d[0] / len) as f32, (d[1] / len) as f32, (d[2] / len) as f32),
        );
        let max = (len - margin_m) as f32;
        !self.solids.iter().any(|s| {
            s.aabb.intersects_local_ray(&ray, max) && s.shape.intersects_ray(&s.pose, &ray, max)
        })
    }

    /// Whether `p` lies inside a solid.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let v = Vector::new(p[0] as f32, p[1] as f32, p[2] as f32);
        self.solids.iter().any(|s| {
            let l = s.pose.inverse_transform_point(v);
            let h = s.shape.half_extents;
            l.x.abs() < h.x && l.y.abs() < h.y && l.z.abs() < h.z
        })
    }
}

/// Whether a camera at `pose` covers `sp` (the four conditions of the module docs).
pub fn covers(
    cfg: &ViewConfig,
    camera: &CameraPose,
    eye: [f64; 3],
    sp: &SurfacePoint,
    occluders: &Occluders,
) -> bool {
    let p = sp.p;
    let Some(d) = in_frustum(&cfg.camera, camera, Point3::new(p[0], p[1], p[2])) else {
        return false;
    };
    let to_eye = [(eye[0] - p[0]) / d, (eye[1] - p[1]) / d, (eye[2] - p[2]) / d];
    let cos = to_eye[0] * sp.n[0] + to_eye[1] * sp.n[1] + to_eye[2] * sp.n[2];
    if cos < cfg.max_incidence_rad.cos() {
        return false;
    }
    if cfg.fit_target_m > 0.0 && !fits_in_frame(&cfg.camera, camera, sp, cfg.fit_target_m) {
        return false;
    }
    occluders.clear(eye, p, 0.01)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_is_the_papers_v_dir_and_the_camera_axis() {
        let e = EePose { x: 0.0, y: 0.0, z: 1.0, roll: 0.3, pitch: -0.4, yaw: 2.0 };
        let d = e.direction();
        let fwd = e.camera().rotation * Vector3::x();
        for k in 0..3 {
            assert!((d[k] - fwd[k]).abs() < 1e-9, "{d:?} {fwd}");
        }
        let l = EePose::looking_at([0.0, 0.0, 1.0], [1.0, 1.0, 0.0]);
        let d = l.direction();
        let n = 3f64.sqrt();
        assert!((d[0] - 1.0 / n).abs() < 1e-9 && (d[2] + 1.0 / n).abs() < 1e-9);
    }

    #[test]
    fn a_point_straight_ahead_is_covered_and_one_behind_is_not() {
        let cfg = ViewConfig::default();
        let e = EePose::looking_at([0.0, 0.0, 1.0], [1.0, 0.0, 1.0]);
        let cam = e.camera();
        let ahead = SurfacePoint { p: [1.0, 0.0, 1.0], n: [-1.0, 0.0, 0.0] };
        let behind = SurfacePoint { p: [-1.0, 0.0, 1.0], n: [1.0, 0.0, 0.0] };
        let away = SurfacePoint { p: [1.0, 0.0, 1.0], n: [1.0, 0.0, 0.0] };
        let occ = Occluders::default();
        assert!(covers(&cfg, &cam, e.position(), &ahead, &occ));
        assert!(!covers(&cfg, &cam, e.position(), &behind, &occ));
        assert!(!covers(&cfg, &cam, e.position(), &away, &occ));
        // Just outside half the horizontal field of view (30 degrees).
        let side = SurfacePoint { p: [1.0, 0.6, 1.0], n: [-1.0, 0.0, 0.0] };
        assert!(!covers(&cfg, &cam, e.position(), &side, &occ));
        let inside = SurfacePoint { p: [1.0, 0.55, 1.0], n: [-1.0, 0.0, 0.0] };
        assert!(covers(&cfg, &cam, e.position(), &inside, &occ));
    }

    #[test]
    fn with_a_target_to_fit_a_point_at_the_frames_edge_is_not_covered() {
        let fit = ViewConfig { fit_target_m: FIT_TARGET_M, ..ViewConfig::default() };
        // Looking down at a table top 0.6 m below the camera.
        let e = EePose::looking_at([0.0, 0.0, 1.4], [0.0, 0.0, 0.8]);
        let cam = e.camera();
        let occ = Occluders::default();
        let up = [0.0, 0.0, 1.0];
        let middle = SurfacePoint { p: [0.0, 0.0, 0.8], n: up };
        assert!(covers(&fit, &cam, e.position(), &middle, &occ));
        // Inside the frame, but a box of 0.15 m standing on it sticks out of it: covered for
        // the point alone, not with the fit. (The frame spans 0.6 tan 30 = 0.35 m one way and
        // 0.6 tan 16.9 = 0.18 m the other from the middle; the box's top is nearer still.)
        let plain = ViewConfig::default();
        let edge = [[0.33, 0.0, 0.8], [0.0, 0.33, 0.8], [-0.33, 0.0, 0.8], [0.0, -0.33, 0.8]]
            .into_iter()
            .map(|p| SurfacePoint { p, n: up })
            .find(|sp| covers(&plain, &cam, e.position(), sp, &occ));
        let edge = edge.expect("a point near the frame's long edge is in view");
        assert!(!covers(&fit, &cam, e.position(), &edge, &occ));
        // A box too large for the frame at that distance is never covered, even in the middle.
        let huge = ViewConfig { fit_target_m: 0.5, ..ViewConfig::default() };
        assert!(!covers(&huge, &cam, e.position(), &middle, &occ));
    }
}

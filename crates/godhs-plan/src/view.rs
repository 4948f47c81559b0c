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
//!    when open, its top slab for a table; see `godhs_robot::carrier_optical_shape`).

use godhs_robot::CameraConfig;
use godhs_robot::{camera_looking, in_frustum, CameraPose};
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
}

impl Default for ViewConfig {
    fn default() -> Self {
        Self { camera: CameraConfig::default(), max_incidence_rad: 80f64.to_radians() }
    }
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
}

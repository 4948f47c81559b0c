//! Solids and ray casts: oriented boxes with an owner, sets of them answered by parry3d over a
//! bounding-volume hierarchy, and the optical shape of a carrier (what of it hides or shows what
//! it holds). The simulator builds its world from them; the planner builds its occluders from
//! what the robot sensed ([`crate::sensed`]).

use godhs_scene::{Point2, Pose2};
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::Cuboid;

/// What a solid belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Owner {
    /// Wall `i` (of the layout in the simulator; a run of occupied map cells in sensed
    /// occluders).
    Wall(usize),
    /// Carrier `i` (of the layout in the simulator; of the robot's tracked carriers in sensed
    /// occluders).
    Carrier(usize),
}
/// An oriented box.
#[derive(Debug, Clone)]
pub struct Solid {
    /// What it belongs to.
    pub owner: Owner,
    /// Half extents and shape.
    pub shape: Cuboid,
    /// Placement.
    pub pose: Pose,
    /// Bounding box.
    pub aabb: Aabb,
}

impl Solid {
    /// A box centred at `center` with half extents `half`, turned by `yaw_rad` about z.
    pub fn new(owner: Owner, center: [f64; 3], half: [f64; 3], yaw_rad: f64) -> Self {
        let shape = Cuboid::new(Vector::new(half[0] as f32, half[1] as f32, half[2] as f32));
        let pose = Pose::from_parts(
            Vector::new(center[0] as f32, center[1] as f32, center[2] as f32),
            parry3d::math::Rotation::from_rotation_z(yaw_rad as f32),
        );
        let aabb = shape.aabb(&pose);
        Self { owner, shape, pose, aabb }
    }
}

fn make_ray(origin: [f64; 3], dir: [f64; 3]) -> Ray {
    Ray::new(
        Vector::new(origin[0] as f32, origin[1] as f32, origin[2] as f32),
        Vector::new(dir[0] as f32, dir[1] as f32, dir[2] as f32),
    )
}

/// A set of solids with a bounding-volume hierarchy for ray casts.
#[derive(Debug, Clone)]
pub struct SolidSet {
    solids: Vec<Solid>,
    bvh: Bvh,
}

impl SolidSet {
    /// A set of solids with its hierarchy built.
    pub fn new(solids: Vec<Solid>) -> Self {
        let aabbs: Vec<Aabb> = solids.iter().map(|s| s.aabb).collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::default(), &aabbs);
        Self { solids, bvh }
    }

    /// The solids.
    pub fn solids(&self) -> &[Solid] {
        &self.solids
    }

    /// The first hit of the ray `origin + t dir` (`dir` need not be unit length; `t` is in units
    /// of `|dir|`) with `t <= max_t`, ignoring solids owned by `exclude`.
    pub fn cast(
        &self,
        origin: [f64; 3],
        dir: [f64; 3],
        max_t: f64,
        exclude: Option<Owner>,
    ) -> Option<(f64, Owner)> {
        let ray = make_ray(origin, dir);
        let (leaf, t) = self.first_hit(&ray, max_t, exclude)?;
        Some((t as f64, self.solids[leaf].owner))
    }

    /// The solid index and time of the first hit of `ray`, ignoring solids owned by `exclude`.
    fn first_hit(&self, ray: &Ray, max_t: f64, exclude: Option<Owner>) -> Option<(usize, f32)> {
        let (leaf, t) = self.bvh.cast_ray(ray, max_t as f32, |leaf, best| {
            let s = &self.solids[leaf as usize];
            if Some(s.owner) == exclude {
                return None;
            }
            s.shape.cast_ray(&s.pose, ray, best, true)
        })?;
        Some((leaf as usize, t))
    }

    /// Like [`SolidSet::cast`], also returning the surface normal at the hit.
    pub fn cast_with_normal(
        &self,
        origin: [f64; 3],
        dir: [f64; 3],
        max_t: f64,
    ) -> Option<(f64, [f64; 3])> {
        let ray = make_ray(origin, dir);
        let (leaf, t) = self.first_hit(&ray, max_t, None)?;
        let s = &self.solids[leaf];
        let n = s.shape.cast_ray_and_get_normal(&s.pose, &ray, t + 1e-3, true).map(|h| h.normal);
        let n = n.map_or([0.0, 0.0, 0.0], |n| [n.x as f64, n.y as f64, n.z as f64]);
        Some((t as f64, n))
    }

    /// Whether the segment from `a` to `b` is free of solids (except those of `exclude`), stopping
    /// `margin_m` short of `b`.
    pub fn line_of_sight(
        &self,
        a: [f64; 3],
        b: [f64; 3],
        margin_m: f64,
        exclude: Option<Owner>,
    ) -> bool {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if len <= margin_m {
            return true;
        }
        let unit = [d[0] / len, d[1] / len, d[2] / len];
        self.cast(a, unit, len - margin_m, exclude).is_none()
    }
}

/// What the optical shape of a carrier depends on: its box and its structure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarrierShape {
    /// Footprint centre and heading of the front.
    pub pose: Pose2,
    /// `[depth, width, height]`, metres.
    pub size_m: [f64; 3],
    /// Underside height, metres.
    pub elevation_m: f64,
    /// Has doors or drawers.
    pub openable: bool,
    /// Has an inside (a compartment, or the inside behind doors).
    pub inside: bool,
    /// Has a floor under it that can be searched (a table).
    pub bottom: bool,
}

impl CarrierShape {
    /// Top of the box, metres.
    pub fn top_z_m(&self) -> f64 {
        self.elevation_m + self.size_m[2]
    }
}

/// The full box of a carrier.
pub fn body_solid(i: usize, c: &CarrierShape) -> Solid {
    Solid::new(
        Owner::Carrier(i),
        [c.pose.x, c.pose.y, c.elevation_m + c.size_m[2] / 2.0],
        [c.size_m[0] / 2.0, c.size_m[1] / 2.0, c.size_m[2] / 2.0],
        c.pose.yaw_rad,
    )
}

const PANEL_M: f64 = 0.02;

/// A box in the carrier's local frame, from `lo` to `hi` (local x, y; absolute z).
fn local_box(i: usize, c: &CarrierShape, lo: [f64; 3], hi: [f64; 3]) -> Solid {
    let center_local = Point2::new((lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0);
    let w = c.pose.transform(center_local);
    Solid::new(
        Owner::Carrier(i),
        [w.x, w.y, (lo[2] + hi[2]) / 2.0],
        [(hi[0] - lo[0]) / 2.0, (hi[1] - lo[1]) / 2.0, (hi[2] - lo[2]) / 2.0],
        c.pose.yaw_rad,
    )
}

/// Panels of a shell: back, left, right, bottom, and the top when `with_top`.
fn shell(i: usize, c: &CarrierShape, with_top: bool) -> Vec<Solid> {
    let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
    let (z0, z1) = (c.elevation_m, c.top_z_m());
    let t = PANEL_M.min(hx).min(hy);
    let mut v = vec![
        local_box(i, c, [-hx, -hy, z0], [-hx + t, hy, z1]),
        local_box(i, c, [-hx, -hy, z0], [hx, -hy + t, z1]),
        local_box(i, c, [-hx, hy - t, z0], [hx, hy, z1]),
        local_box(i, c, [-hx, -hy, z0], [hx, hy, z0 + t.min(c.size_m[2] / 2.0)]),
    ];
    if with_top {
        v.push(local_box(i, c, [-hx, -hy, z1 - t.min(c.size_m[2] / 2.0)], [hx, hy, z1]));
    }
    v
}

/// Widest door of a carrier's front, metres: a wider front has two doors, hinged at its two
/// edges (a French-door fridge, a wardrobe), a narrower one a single door hinged at its left
/// edge as seen from the front (local +y). 0.6 m is the common width of one kitchen-cabinet or
/// fridge door; not fitted to any data.
pub const SINGLE_DOOR_MAX_M: f64 = 0.6;

/// The doors of an openable carrier standing open at 90 degrees: panels as tall as its front,
/// at the hinge edge, reaching forward by the door's width. What the arm must keep clear of when
/// it looks inside. (Drawers are not modelled: an openable carrier's front opens as doors. The
/// camera's view is not blocked by them: the optical shape of an open carrier has no doors.)
pub fn open_door_solids(i: usize, c: &CarrierShape) -> Vec<Solid> {
    if !c.openable {
        return Vec::new();
    }
    let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
    let (z0, z1) = (c.elevation_m, c.top_z_m());
    let t = PANEL_M.min(hy);
    let width = c.size_m[1];
    if width <= SINGLE_DOOR_MAX_M {
        return vec![local_box(i, c, [hx, hy - t, z0], [hx + width, hy, z1])];
    }
    let half = width / 2.0;
    vec![
        local_box(i, c, [hx, hy - t, z0], [hx + half, hy, z1]),
        local_box(i, c, [hx, -hy, z0], [hx + half, -hy + t, z1]),
    ]
}

/// What hides a carrier's own surfaces from the camera, as the solids of its optical shape
/// (open or closed), without the lowering of the top to resting items. The planner uses it to
/// decide which of a carrier's own points a camera pose can see.
pub fn carrier_optical_shape(i: usize, c: &CarrierShape, open: bool) -> Vec<Solid> {
    optical_solids(i, c, open, None)
}

/// The optical shape of a carrier given whether it is open; `rest_z` is the lowest underside of
/// an item resting on its top, if any.
pub fn optical_solids(i: usize, c: &CarrierShape, open: bool, rest_z: Option<f64>) -> Vec<Solid> {
    let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
    let (z0, z1) = (c.elevation_m, c.top_z_m());
    if c.openable {
        if open {
            return shell(i, c, true);
        }
        return vec![body_solid(i, c)];
    }
    if c.inside {
        return shell(i, c, false);
    }
    if c.bottom && c.size_m[2] > 0.3 {
        let slab = 0.05f64.min(c.size_m[2] / 4.0);
        let top = rest_z.map_or(z1, |r| r.clamp(z0 + slab, z1));
        return vec![local_box(i, c, [-hx, -hy, top - slab], [hx, hy, top])];
    }
    let top = rest_z.map_or(z1, |r| r.clamp(z0 + 0.02, z1));
    vec![local_box(i, c, [-hx, -hy, z0], [hx, hy, top])]
}

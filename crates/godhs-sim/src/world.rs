//! The physical world of a scene: solid boxes for walls (with door gaps) and carriers, and the
//! ray casts every sensor is built on, answered by parry3d over a bounding-volume hierarchy.
//!
//! Two sets of solids:
//! - the *body* set, what the base and the 2D LiDAR bump into: every wall piece and every
//!   carrier as its full box (as a 3D-projected obstacle map would see it);
//! - the *optical* set, what the hand camera's rays stop at: walls, and each carrier as the
//!   shape that hides or shows what it holds. A closed openable carrier is a solid box (its
//!   inside is hidden); an open one is a shell without its front face. A non-openable carrier
//!   with an inside (shelves, a basin) is a shell without front and top; one with a bottom (a
//!   table) is its top slab only, so the floor under it can be seen; any other is a solid box
//!   whose top is lowered to the lowest item resting on it (a mattress under a headboard).
//!
//! Doors to the outside are modelled shut (the search stays inside the house); windows are wall.

use godhs_scene::{Carrier, DoorKind, Feature, Point2, Scene};
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::Cuboid;

/// What a solid belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Owner {
    /// Wall `i` of the layout.
    Wall(usize),
    /// Carrier `i` of the layout.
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
    fn new(owner: Owner, center: [f64; 3], half: [f64; 3], yaw_rad: f64) -> Self {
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
    fn new(solids: Vec<Solid>) -> Self {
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

/// A straight piece of wall between door gaps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPiece {
    /// Index of the wall in the layout.
    pub wall: usize,
    /// Whether the piece's ends meet other walls (and are extended by half the thickness to close
    /// the corner) rather than a door gap: `[at a, at b]`.
    pub extend: [bool; 2],
    /// One end of the centre line.
    pub a: Point2,
    /// The other end.
    pub b: Point2,
    /// Thickness, metres.
    pub thickness_m: f64,
    /// Height, metres.
    pub height_m: f64,
}

/// The pieces of every wall left after cutting out its doors (doors to the outside stay shut).
pub fn wall_pieces(scene: &Scene) -> Vec<WallPiece> {
    let l = scene.layout();
    let mut out = Vec::new();
    for (wi, w) in l.walls.iter().enumerate() {
        let len = w.length_m();
        if len <= 0.0 {
            continue;
        }
        let mut gaps: Vec<(f64, f64)> = l
            .doors
            .iter()
            .filter(|d| d.wall == w.id && (d.rooms.len() == 2 || d.kind == DoorKind::OpenPassage))
            .map(|d| {
                let t = ((d.center.x - w.start.x) * (w.end.x - w.start.x)
                    + (d.center.y - w.start.y) * (w.end.y - w.start.y))
                    / len;
                ((t - d.width_m / 2.0).max(0.0), (t + d.width_m / 2.0).min(len))
            })
            .collect();
        gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut t = 0.0;
        let at = |s: f64| {
            Point2::new(
                w.start.x + (w.end.x - w.start.x) * s / len,
                w.start.y + (w.end.y - w.start.y) * s / len,
            )
        };
        for (g0, g1) in gaps {
            if g0 > t + 0.01 {
                out.push(WallPiece {
                    wall: wi,
                    extend: [t == 0.0, false],
                    a: at(t),
                    b: at(g0),
                    thickness_m: w.thickness_m,
                    height_m: w.height_m,
                });
            }
            t = t.max(g1);
        }
        if len > t + 0.01 {
            out.push(WallPiece {
                wall: wi,
                extend: [t == 0.0, true],
                a: at(t),
                b: at(len),
                thickness_m: w.thickness_m,
                height_m: w.height_m,
            });
        }
    }
    out
}

fn wall_solid(p: &WallPiece) -> Solid {
    let (dx, dy) = (p.b.x - p.a.x, p.b.y - p.a.y);
    let len = dx.hypot(dy).max(1e-9);
    let (ux, uy) = (dx / len, dy / len);
    let ext = p.thickness_m / 2.0;
    let (ea, eb) = (if p.extend[0] { ext } else { 0.0 }, if p.extend[1] { ext } else { 0.0 });
    let a = Point2::new(p.a.x - ux * ea, p.a.y - uy * ea);
    let b = Point2::new(p.b.x + ux * eb, p.b.y + uy * eb);
    Solid::new(
        Owner::Wall(p.wall),
        [(a.x + b.x) / 2.0, (a.y + b.y) / 2.0, p.height_m / 2.0],
        [(len + ea + eb) / 2.0, p.thickness_m / 2.0, p.height_m / 2.0],
        dy.atan2(dx),
    )
}

/// The full box of a carrier.
fn body_solid(i: usize, c: &Carrier) -> Solid {
    Solid::new(
        Owner::Carrier(i),
        [c.pose.x, c.pose.y, c.elevation_m + c.size_m[2] / 2.0],
        [c.size_m[0] / 2.0, c.size_m[1] / 2.0, c.size_m[2] / 2.0],
        c.pose.yaw_rad,
    )
}

const PANEL_M: f64 = 0.02;

/// A box in the carrier's local frame, from `lo` to `hi` (local x, y; absolute z).
fn local_box(i: usize, c: &Carrier, lo: [f64; 3], hi: [f64; 3]) -> Solid {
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
fn shell(i: usize, c: &Carrier, with_top: bool) -> Vec<Solid> {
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

/// What hides a carrier's own surfaces from the camera, as the solids of its optical shape
/// (open or closed), without the lowering of the top to resting items. The planner uses it to
/// decide which of a carrier's own points a camera pose can see.
pub fn carrier_optical_shape(i: usize, c: &Carrier, open: bool) -> Vec<Solid> {
    optical_solids(i, c, open, None)
}

/// The optical shape of a carrier given whether it is open; `rest_z` is the lowest underside of
/// an item resting on its top, if any.
fn optical_solids(i: usize, c: &Carrier, open: bool, rest_z: Option<f64>) -> Vec<Solid> {
    let (hx, hy) = (c.size_m[0] / 2.0, c.size_m[1] / 2.0);
    let (z0, z1) = (c.elevation_m, c.top_z_m());
    if c.openable {
        if open {
            return shell(i, c, true);
        }
        return vec![body_solid(i, c)];
    }
    if c.features.contains(Feature::Inside) {
        return shell(i, c, false);
    }
    if c.features.contains(Feature::Bottom) && c.size_m[2] > 0.3 {
        let slab = 0.05f64.min(c.size_m[2] / 4.0);
        let top = rest_z.map_or(z1, |r| r.clamp(z0 + slab, z1));
        return vec![local_box(i, c, [-hx, -hy, top - slab], [hx, hy, top])];
    }
    let top = rest_z.map_or(z1, |r| r.clamp(z0 + 0.02, z1));
    vec![local_box(i, c, [-hx, -hy, z0], [hx, hy, top])]
}

/// The world: solids for the body and the camera, and which carriers stand open.
#[derive(Debug, Clone)]
pub struct World {
    body: SolidSet,
    optical: SolidSet,
    walls: Vec<Solid>,
    open: Vec<bool>,
    rest_z: Vec<Option<f64>>,
    carriers: Vec<Carrier>,
}

impl World {
    /// Builds the world of a scene with every carrier closed.
    pub fn new(scene: &Scene) -> Self {
        let l = scene.layout();
        let walls: Vec<Solid> = wall_pieces(scene).iter().map(wall_solid).collect();
        let mut rest_z: Vec<Option<f64>> = vec![None; l.carriers.len()];
        for item in &scene.ground_truth().items {
            if item.feature != Feature::Top {
                continue;
            }
            if let Some(ci) = l.carriers.iter().position(|c| c.id == item.carrier) {
                let under = item.position.z - item.size_m[2] / 2.0;
                let c = &l.carriers[ci];
                if under < c.top_z_m() - 0.02 {
                    rest_z[ci] = Some(rest_z[ci].map_or(under, |r: f64| r.min(under)));
                }
            }
        }
        let mut body = walls.clone();
        body.extend(l.carriers.iter().enumerate().map(|(i, c)| body_solid(i, c)));
        let carriers = l.carriers.clone();
        let open = vec![false; carriers.len()];
        let optical = Self::optical_set(&walls, &carriers, &open, &rest_z);
        Self { body: SolidSet::new(body), optical, walls, open, rest_z, carriers }
    }

    fn optical_set(
        walls: &[Solid],
        carriers: &[Carrier],
        open: &[bool],
        rest_z: &[Option<f64>],
    ) -> SolidSet {
        let mut v = walls.to_vec();
        for (i, c) in carriers.iter().enumerate() {
            v.extend(optical_solids(i, c, open[i], rest_z[i]));
        }
        SolidSet::new(v)
    }

    /// What the base and the LiDAR bump into.
    pub fn body(&self) -> &SolidSet {
        &self.body
    }

    /// What the camera's rays stop at.
    pub fn optical(&self) -> &SolidSet {
        &self.optical
    }

    /// Whether carrier `i` stands open.
    pub fn is_open(&self, i: usize) -> bool {
        self.open.get(i).copied().unwrap_or(false)
    }

    /// Opens or closes carrier `i` (only openable carriers change shape).
    pub fn set_open(&mut self, i: usize, open: bool) {
        if i < self.open.len() && self.open[i] != open {
            self.open[i] = open;
            self.optical = Self::optical_set(&self.walls, &self.carriers, &self.open, &self.rest_z);
        }
    }
}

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

use godhs_robot::{body_solid, optical_solids, CarrierShape};
pub use godhs_robot::{Owner, Solid, SolidSet};
use godhs_scene::{Carrier, DoorKind, Feature, Point2, Scene};

/// The optical shape inputs of a layout carrier: its box, and its structure from its features.
pub fn shape_of(c: &Carrier) -> CarrierShape {
    CarrierShape {
        pose: c.pose,
        size_m: c.size_m,
        elevation_m: c.elevation_m,
        openable: c.openable,
        inside: c.features.contains(Feature::Inside),
        bottom: c.features.contains(Feature::Bottom),
    }
}

/// What hides a layout carrier's own surfaces from the camera (see
/// [`godhs_robot::carrier_optical_shape`]).
pub fn carrier_optical_shape(i: usize, c: &Carrier, open: bool) -> Vec<Solid> {
    godhs_robot::carrier_optical_shape(i, &shape_of(c), open)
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

/// The world: solids for the body and the camera, and which carriers stand open.
#[derive(Debug, Clone)]
pub struct World {
    body: SolidSet,
    optical: SolidSet,
    /// What the arm must keep clear of: the walls, every carrier's full optical shape as it
    /// stands (open or closed, not lowered to items resting on it), open doors.
    arm: Vec<Solid>,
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
        body.extend(l.carriers.iter().enumerate().map(|(i, c)| body_solid(i, &shape_of(c))));
        let carriers = l.carriers.clone();
        let open = vec![false; carriers.len()];
        let optical = Self::optical_set(&walls, &carriers, &open, &rest_z);
        let arm = Self::arm_set(&walls, &carriers, &open);
        Self { body: SolidSet::new(body), optical, arm, walls, open, rest_z, carriers }
    }

    fn optical_set(
        walls: &[Solid],
        carriers: &[Carrier],
        open: &[bool],
        rest_z: &[Option<f64>],
    ) -> SolidSet {
        let mut v = walls.to_vec();
        for (i, c) in carriers.iter().enumerate() {
            v.extend(optical_solids(i, &shape_of(c), open[i], rest_z[i]));
        }
        SolidSet::new(v)
    }

    fn arm_set(walls: &[Solid], carriers: &[Carrier], open: &[bool]) -> Vec<Solid> {
        let mut v = walls.to_vec();
        for (i, c) in carriers.iter().enumerate() {
            let shape = shape_of(c);
            v.extend(godhs_robot::carrier_optical_shape(i, &shape, open[i]));
            if open[i] {
                v.extend(godhs_robot::open_door_solids(i, &shape));
            }
        }
        v
    }

    /// What the arm must keep clear of.
    pub fn arm_solids(&self) -> &[Solid] {
        &self.arm
    }

    /// What the base and the LiDAR bump into.
    pub fn body(&self) -> &SolidSet {
        &self.body
    }

    /// What the camera's rays stop at.
    pub fn optical(&self) -> &SolidSet {
        &self.optical
    }

    /// The carriers that stand open, by index, in order (with the scene, what the arm's solids
    /// depend on).
    pub fn open_carriers(&self) -> Vec<u32> {
        (0..self.open.len()).filter(|&i| self.open[i]).map(|i| i as u32).collect()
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
            self.arm = Self::arm_set(&self.walls, &self.carriers, &self.open);
        }
    }
}

//! Whole-arm collision checking: the Panda's links as capsules, the mobile base as a box, and
//! a configuration checked against the world's solids, the floor, the base and itself.
//!
//! The model: Franka's own coarse volumes of the real robot's links, one or two capsules per link
//! (`robot/panda_capsules.json`, converted from `../shared/data/robots/panda_capsules.json` by
//! `scripts/build-capsules.py`). The hand camera sits inside the hand's first capsule
//! ([`crate::CAMERA_OFFSET_M`] along its axis), so the hand's volumes stand for it. The base is
//! the box of its footprint (`BaseConfig::length_m` x `width_m`) up to its body height.
//!
//! A configuration collides when some capsule comes closer than the margin (default
//! [`DEFAULT_MARGIN_M`], 2 cm) to a solid of the world (walls, carriers with their doors or
//! drawers as the caller placed them), to the floor, or to the base (links 2 and above: link 0
//! is bolted to the base and link 1 turns on it), or when two capsules of links at least
//! [`SELF_APART`] apart in the chain touch (self-collision, no margin: the volumes are already
//! coarse). Links two apart meet at the housing of the joint between them, where Franka's
//! coarse volumes overlap in legal poses: link 1's and link 3's touch in about 28% of seeded
//! random configurations within the joint limits (the upper arm near level), every other pair
//! two apart in none, pairs three or more apart in at most 3% (the wrist against the hand; the
//! test `the_pairs_left_out_are_the_ones_touching_in_legal_poses` measures these); see
//! [`ArmCollisionModel::self_pairs`]. Distances: parry3d's exact point queries along each
//! capsule's axis against boxes, its closed-form segment distance between capsules (single
//! precision).

use std::fmt;

use godhs_scene::Pose2;
use nalgebra::{Isometry3, Point3};
use parry3d::math::{Pose, Vector};
use parry3d::query::{self, PointQuery};
use parry3d::shape::{Cuboid, Segment};
use serde::Deserialize;

use crate::panda::{arm_base_in_world, PandaChain, HOME_JOINTS};
use crate::solid::{Owner, Solid};
use crate::spec::BaseConfig;

/// The capsule file, compiled in.
pub const PANDA_CAPSULES: &str = include_str!("../robot/panda_capsules.json");

/// The format tag of a capsule file.
pub const CAPSULES_FORMAT: &str = "godhs-arm-capsules/1";

/// Default clearance kept between the arm and anything else, metres.
pub const DEFAULT_MARGIN_M: f64 = 0.02;

/// The frames capsules are given in, in chain order: index `k` is link `k`, 8 the hand.
pub const LINKS: [&str; 9] = [
    "panda_link0",
    "panda_link1",
    "panda_link2",
    "panda_link3",
    "panda_link4",
    "panda_link5",
    "panda_link6",
    "panda_link7",
    "panda_hand",
];

/// Links mounted on or turning on the base, never checked against it.
const ON_THE_BASE: usize = 2;

/// Length of the stretch of a capsule's axis within which its point nearest to a box is
/// found, metres.
pub const AXIS_TOLERANCE: f64 = 1e-4;

/// Longest distance any point of the arm moves between two configurations checked along a
/// motion, metres.
pub const MOTION_STEP_M: f64 = 0.01;

/// A bound on the distance from any joint's axis to any point of the arm beyond it, metres:
/// the Panda reaches 0.855 m from its base; with the hand and the capsules' radii, less than
/// this. Turning joint `k` by `dq` moves no point of the arm farther than `ARM_RADIUS_M * dq`.
pub const ARM_RADIUS_M: f64 = 1.2;

/// How far apart in the chain two links must be for their capsules to be checked against each
/// other (see the module docs).
pub const SELF_APART: usize = 3;

/// Why a collision model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CollisionModelError {
    /// The file is not JSON of the expected shape.
    #[error("{file}: {message}\n  fix: write {{\"format\": \"{CAPSULES_FORMAT}\", \"source\": ..., \"capsules\": [{{\"link\": ..., \"a\": [x, y, z], \"b\": [x, y, z], \"radius_m\": r}}]}}")]
    Parse {
        /// The file.
        file: String,
        /// What the JSON reader said.
        message: String,
    },
    /// The format tag is not ours.
    #[error("{file}: format `{found}`\n  fix: set \"format\" to \"{CAPSULES_FORMAT}\"")]
    Format {
        /// The file.
        file: String,
        /// The tag found.
        found: String,
    },
    /// A capsule names no link, or one the arm does not have.
    #[error("{file}: capsules/{index}: link `{link}` is not a link of the arm\n  fix: name one of {}", LINKS.join(", "))]
    UnknownLink {
        /// The file.
        file: String,
        /// The capsule's position in the list.
        index: usize,
        /// The name given (empty when none).
        link: String,
    },
    /// A capsule's radius is not positive.
    #[error("{file}: capsules/{index} ({link}): radius {radius_m} m\n  fix: give a positive radius in metres")]
    BadRadius {
        /// The file.
        file: String,
        /// The capsule's position in the list.
        index: usize,
        /// Its link.
        link: String,
        /// The radius given.
        radius_m: f64,
    },
    /// A capsule's coordinate or radius is not a finite number.
    #[error("{file}: capsules/{index} ({link}): {field} is not a finite number\n  fix: give metres as plain numbers")]
    NotFinite {
        /// The file.
        file: String,
        /// The capsule's position in the list.
        index: usize,
        /// Its link.
        link: String,
        /// Which value.
        field: &'static str,
    },
    /// A link of the arm has no capsule, so nothing would keep it off the furniture.
    #[error("{file}: link {link} has no capsule\n  fix: give every link of the arm ({}) at least one", LINKS.join(", "))]
    MissingLink {
        /// The file.
        file: String,
        /// The link.
        link: &'static str,
    },
    /// The margin is negative or not finite.
    #[error("collision margin {0} m\n  fix: give a clearance of zero or more metres")]
    BadMargin(f64),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    format: String,
    #[allow(dead_code)]
    source: String,
    capsules: Vec<RawCapsule>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCapsule {
    #[serde(default)]
    link: String,
    a: [f64; 3],
    b: [f64; 3],
    radius_m: f64,
}

/// One capsule: the segment `a`-`b` in the frame of link `link` ([`LINKS`]), swept by a
/// radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    /// The link (index into [`LINKS`]).
    pub link: usize,
    /// One end of the axis, metres, in the link's frame.
    pub a: [f64; 3],
    /// The other end.
    pub b: [f64; 3],
    /// Radius, metres.
    pub radius_m: f64,
}

/// A capsule placed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldCapsule {
    /// The link (index into [`LINKS`]).
    pub link: usize,
    /// One end of the axis, world metres.
    pub a: [f64; 3],
    /// The other end.
    pub b: [f64; 3],
    /// Radius, metres.
    pub radius_m: f64,
}

impl WorldCapsule {
    fn axis(&self) -> Segment {
        Segment::new(vector(self.a), vector(self.b))
    }

    /// Clearance to an oriented box: the distance from the capsule's axis less its radius (0
    /// when they overlap). The distance from a point of the axis to the box is parry3d's exact
    /// point query; along the axis it is convex, so a golden-section search finds its minimum
    /// to [`AXIS_TOLERANCE`]. (parry's GJK distance from the segment, or from a capsule shape,
    /// erred by up to 3.7 mm at 10 cm and 7 mm at 4 to 9 cm in the sampled test cases.)
    fn clearance_to_box(&self, pose: &Pose, shape: &Cuboid) -> f64 {
        let at = |t: f64| {
            let p = [0, 1, 2].map(|k| self.a[k] + t * (self.b[k] - self.a[k]));
            shape.distance_to_point(pose, vector(p), true) as f64
        };
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let len = (0..3).map(|k| (self.b[k] - self.a[k]).powi(2)).sum::<f64>().sqrt();
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (at(x1), at(x2));
        while (hi - lo) * len > AXIS_TOLERANCE {
            if f1 <= f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - g * (hi - lo);
                f1 = at(x1);
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + g * (hi - lo);
                f2 = at(x2);
            }
        }
        let d = [at(0.0), at(1.0), f1, f2].into_iter().fold(f64::MAX, f64::min);
        (d - self.radius_m).max(0.0)
    }

    fn lowest_z(&self) -> f64 {
        self.a[2].min(self.b[2]) - self.radius_m
    }
}

/// What the arm would hit.
#[derive(Debug, Clone, PartialEq)]
pub enum Collision {
    /// A solid of the world.
    World {
        /// The link.
        link: &'static str,
        /// What the solid belongs to.
        owner: Owner,
        /// Clearance left, metres (0 when they overlap).
        clearance_m: f64,
    },
    /// The floor.
    Floor {
        /// The link.
        link: &'static str,
        /// Clearance left, metres (negative below the floor).
        clearance_m: f64,
    },
    /// The mobile base.
    Base {
        /// The link.
        link: &'static str,
        /// Clearance left, metres.
        clearance_m: f64,
    },
    /// Two links of the arm.
    SelfCollision {
        /// One link.
        first: &'static str,
        /// The other.
        second: &'static str,
    },
    /// A joint value is not a finite number: nothing can be checked, so nothing may move.
    NotFinite,
}

impl fmt::Display for Collision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::World { link, owner, clearance_m } => {
                let what = match owner {
                    Owner::Wall(_) => "a wall".to_owned(),
                    Owner::Carrier(i) => format!("carrier {i}"),
                };
                write!(f, "{link} within {clearance_m:.3} m of {what}")
            }
            Self::Floor { link, clearance_m } => {
                write!(f, "{link} within {clearance_m:.3} m of the floor")
            }
            Self::Base { link, clearance_m } => {
                write!(f, "{link} within {clearance_m:.3} m of the base")
            }
            Self::SelfCollision { first, second } => write!(f, "{first} touches {second}"),
            Self::NotFinite => write!(f, "a joint value is not a finite number"),
        }
    }
}

/// The arm's collision model (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmCollisionModel {
    capsules: Vec<LinkCapsule>,
    margin_m: f64,
    /// Half extents of the base's box; its centre is `body_height / 2` above the base pose.
    base_half: [f64; 3],
    self_pairs: Vec<(usize, usize)>,
}

fn vector(p: [f64; 3]) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

fn place(t: &Isometry3<f64>, p: [f64; 3]) -> [f64; 3] {
    let w = t * Point3::new(p[0], p[1], p[2]);
    [w.x, w.y, w.z]
}

impl ArmCollisionModel {
    /// The compiled-in Panda capsules on `chain`, for a base like `base`, with the default
    /// margin.
    pub fn load(chain: &PandaChain, base: &BaseConfig) -> Result<Self, CollisionModelError> {
        Self::from_json(PANDA_CAPSULES, "robot/panda_capsules.json", chain, base)
    }

    /// A model from a capsule file's text (`file` names it in errors).
    pub fn from_json(
        text: &str,
        file: &str,
        chain: &PandaChain,
        base: &BaseConfig,
    ) -> Result<Self, CollisionModelError> {
        let parse = |message: String| CollisionModelError::Parse { file: file.into(), message };
        let raw: RawFile = serde_json::from_str(text).map_err(|e| parse(e.to_string()))?;
        if raw.format != CAPSULES_FORMAT {
            return Err(CollisionModelError::Format { file: file.into(), found: raw.format });
        }
        let mut capsules = Vec::new();
        for (index, c) in raw.capsules.into_iter().enumerate() {
            let Some(link) = LINKS.iter().position(|l| *l == c.link) else {
                return Err(CollisionModelError::UnknownLink {
                    file: file.into(),
                    index,
                    link: c.link,
                });
            };
            capsules.push(LinkCapsule { link, a: c.a, b: c.b, radius_m: c.radius_m });
        }
        Self::new(capsules, chain, base, file)
    }

    /// A model from capsules, checked (`file` names their source in errors).
    pub fn new(
        capsules: Vec<LinkCapsule>,
        chain: &PandaChain,
        base: &BaseConfig,
        file: &str,
    ) -> Result<Self, CollisionModelError> {
        for (index, c) in capsules.iter().enumerate() {
            let link =
                LINKS.get(c.link).copied().ok_or_else(|| CollisionModelError::UnknownLink {
                    file: file.into(),
                    index,
                    link: format!("#{}", c.link),
                })?;
            let not_finite = |field| CollisionModelError::NotFinite {
                file: file.into(),
                index,
                link: link.into(),
                field,
            };
            if !c.a.iter().all(|v| v.is_finite()) {
                return Err(not_finite("a"));
            }
            if !c.b.iter().all(|v| v.is_finite()) {
                return Err(not_finite("b"));
            }
            if !c.radius_m.is_finite() {
                return Err(not_finite("radius_m"));
            }
            if c.radius_m <= 0.0 {
                return Err(CollisionModelError::BadRadius {
                    file: file.into(),
                    index,
                    link: link.into(),
                    radius_m: c.radius_m,
                });
            }
        }
        if let Some(k) = (0..LINKS.len()).find(|k| !capsules.iter().any(|c| c.link == *k)) {
            return Err(CollisionModelError::MissingLink { file: file.into(), link: LINKS[k] });
        }
        let base_half = [base.length_m / 2.0, base.width_m / 2.0, base.body_height_m / 2.0];
        let mut model =
            Self { capsules, margin_m: DEFAULT_MARGIN_M, base_half, self_pairs: Vec::new() };
        model.self_pairs = model.pairs_apart_at_home(chain);
        Ok(model)
    }

    /// The same model keeping `margin_m` of clearance.
    pub fn with_margin(mut self, margin_m: f64) -> Result<Self, CollisionModelError> {
        if !margin_m.is_finite() || margin_m < 0.0 {
            return Err(CollisionModelError::BadMargin(margin_m));
        }
        self.margin_m = margin_m;
        Ok(self)
    }

    /// The clearance kept, metres.
    pub fn margin_m(&self) -> f64 {
        self.margin_m
    }

    /// The capsules, in file order.
    pub fn capsules(&self) -> &[LinkCapsule] {
        &self.capsules
    }

    /// The pairs of capsules (indices into [`Self::capsules`]) checked against each other: on
    /// links at least [`SELF_APART`] apart in the chain, and apart in the home pose (a capsule
    /// file whose volumes touched there would otherwise reject every configuration near it).
    pub fn self_pairs(&self) -> &[(usize, usize)] {
        &self.self_pairs
    }

    fn pairs_apart_at_home(&self, chain: &PandaChain) -> Vec<(usize, usize)> {
        let home = self.world_capsules(chain, Pose2::new(0.0, 0.0, 0.0), &HOME_JOINTS);
        let mut pairs = Vec::new();
        for i in 0..self.capsules.len() {
            for j in i + 1..self.capsules.len() {
                let (li, lj) = (self.capsules[i].link, self.capsules[j].link);
                if li.abs_diff(lj) < SELF_APART {
                    continue;
                }
                if !touch(&home[i], &home[j]) {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }

    /// The capsules in the world for joints `q` with the base at `base`, in model order.
    pub fn world_capsules(
        &self,
        chain: &PandaChain,
        base: Pose2,
        q: &[f64; 7],
    ) -> Vec<WorldCapsule> {
        let frames = chain.link_frames(q);
        let arm = arm_base_in_world(base);
        self.capsules
            .iter()
            .map(|c| {
                let t = arm * frames[c.link];
                WorldCapsule {
                    link: c.link,
                    a: place(&t, c.a),
                    b: place(&t, c.b),
                    radius_m: c.radius_m,
                }
            })
            .collect()
    }

    /// The first collision of the arm at joints `q` with the base at `base` among `solids`,
    /// the floor, the base and the arm itself; `None` when it keeps its margin everywhere.
    pub fn collision(
        &self,
        chain: &PandaChain,
        base: Pose2,
        q: &[f64; 7],
        solids: &[Solid],
    ) -> Option<Collision> {
        if !(q.iter().all(|v| v.is_finite()) && base.x.is_finite() && base.y.is_finite()) {
            return Some(Collision::NotFinite);
        }
        let caps = self.world_capsules(chain, base, q);
        self.collision_of(&caps, base, solids)
    }

    /// The first collision along the straight joint-space motion from `from` to `to` (both
    /// ends included), checked at configurations close enough that no point of the arm moves
    /// more than [`MOTION_STEP_M`] between two of them (by [`ARM_RADIUS_M`]): where every
    /// checked configuration keeps the margin, the arm keeps at least the margin less half a
    /// step all the way.
    pub fn motion_collision(
        &self,
        chain: &PandaChain,
        base: Pose2,
        from: &[f64; 7],
        to: &[f64; 7],
        solids: &[Solid],
    ) -> Option<Collision> {
        let swept: f64 = (0..7).map(|k| (to[k] - from[k]).abs()).sum::<f64>() * ARM_RADIUS_M;
        if !swept.is_finite() {
            return Some(Collision::NotFinite);
        }
        let steps = (swept / MOTION_STEP_M).ceil().max(1.0) as usize;
        // Only solids within reach of the arm's capsules somewhere along the motion can be
        // hit: those near the start's capsules, grown by the distance any point travels.
        let start = self.world_capsules(chain, base, from);
        let grow = swept + self.margin_m;
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for c in &start {
            let (a, b) = bounds(c, grow);
            for k in 0..3 {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        let near: Vec<Solid> = solids.iter().filter(|s| !apart(s, lo, hi)).cloned().collect();
        (0..=steps).find_map(|i| {
            let t = i as f64 / steps as f64;
            let q: [f64; 7] = std::array::from_fn(|k| from[k] + t * (to[k] - from[k]));
            self.collision(chain, base, &q, &near)
        })
    }

    /// [`Self::collision`] for capsules already placed.
    pub fn collision_of(
        &self,
        caps: &[WorldCapsule],
        base: Pose2,
        solids: &[Solid],
    ) -> Option<Collision> {
        let m = self.margin_m;
        for c in caps {
            let clearance_m = c.lowest_z();
            if clearance_m < m {
                return Some(Collision::Floor { link: LINKS[c.link], clearance_m });
            }
        }
        let base_pose = Pose::from_parts(
            Vector::new(base.x as f32, base.y as f32, self.base_half[2] as f32),
            parry3d::math::Rotation::from_rotation_z(base.yaw_rad as f32),
        );
        let base_box = Cuboid::new(vector(self.base_half));
        let (cy, sy) = (base.yaw_rad.cos().abs(), base.yaw_rad.sin().abs());
        let [hx, hy, hz] = self.base_half;
        let (ex, ey) = (cy * hx + sy * hy, sy * hx + cy * hy);
        let (base_lo, base_hi) =
            ([base.x - ex, base.y - ey, 0.0], [base.x + ex, base.y + ey, 2.0 * hz]);
        for c in caps.iter().filter(|c| c.link >= ON_THE_BASE) {
            let (lo, hi) = bounds(c, m);
            let apart = (0..3).any(|k| hi[k] < base_lo[k] || lo[k] > base_hi[k]);
            if apart {
                continue;
            }
            let d = c.clearance_to_box(&base_pose, &base_box);
            if d < m {
                return Some(Collision::Base { link: LINKS[c.link], clearance_m: d });
            }
        }
        for c in caps {
            let (lo, hi) = bounds(c, m);
            for s in solids {
                if apart(s, lo, hi) {
                    continue;
                }
                let d = c.clearance_to_box(&s.pose, &s.shape);
                if d < m {
                    return Some(Collision::World {
                        link: LINKS[c.link],
                        owner: s.owner,
                        clearance_m: d,
                    });
                }
            }
        }
        for &(i, j) in &self.self_pairs {
            if let (Some(a), Some(b)) = (caps.get(i), caps.get(j)) {
                if touch(a, b) {
                    return Some(Collision::SelfCollision {
                        first: LINKS[a.link],
                        second: LINKS[b.link],
                    });
                }
            }
        }
        None
    }
}

/// Whether a solid's bounding box misses the box `lo`-`hi`.
fn apart(s: &Solid, lo: [f64; 3], hi: [f64; 3]) -> bool {
    let b = &s.aabb;
    (b.maxs.x as f64) < lo[0]
        || (b.mins.x as f64) > hi[0]
        || (b.maxs.y as f64) < lo[1]
        || (b.mins.y as f64) > hi[1]
        || (b.maxs.z as f64) < lo[2]
        || (b.mins.z as f64) > hi[2]
}

/// The capsule's bounding box grown by `m`.
fn bounds(c: &WorldCapsule, m: f64) -> ([f64; 3], [f64; 3]) {
    let r = c.radius_m + m;
    let lo = [0, 1, 2].map(|k| c.a[k].min(c.b[k]) - r);
    let hi = [0, 1, 2].map(|k| c.a[k].max(c.b[k]) + r);
    (lo, hi)
}

/// Whether two capsules overlap: parry3d's closed-form distance between their axes against the
/// sum of their radii (after their bounding boxes, which most pairs miss).
fn touch(a: &WorldCapsule, b: &WorldCapsule) -> bool {
    let ((alo, ahi), (blo, bhi)) = (bounds(a, 0.0), bounds(b, 0.0));
    if (0..3).any(|k| ahi[k] < blo[k] || alo[k] > bhi[k]) {
        return false;
    }
    let d = query::distance(&Pose::IDENTITY, &a.axis(), &Pose::IDENTITY, &b.axis())
        .map_or(0.0, |d| d.distance as f64);
    d <= a.radius_m + b.radius_m
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::panda::PandaModel;

    fn model() -> (PandaChain, ArmCollisionModel) {
        let chain = PandaModel::load().unwrap().chain().clone();
        let m = ArmCollisionModel::load(&chain, &BaseConfig::default()).unwrap();
        (chain, m)
    }

    fn origin() -> Pose2 {
        Pose2::new(0.0, 0.0, 0.0)
    }

    /// A thin wall whose face is `gap` metres beyond the hand's highest capsule point at home,
    /// above it.
    fn wall_above_the_hand(m: &ArmCollisionModel, chain: &PandaChain, gap: f64) -> Solid {
        let caps = m.world_capsules(chain, origin(), &HOME_JOINTS);
        let top = caps.iter().map(|c| c.a[2].max(c.b[2]) + c.radius_m).fold(f64::MIN, f64::max);
        let hand = caps.iter().find(|c| c.link == 8).unwrap();
        let top_hand = hand.a[2].max(hand.b[2]) + hand.radius_m;
        assert!((top - top_hand).abs() < 0.3, "the hand is near the top at home");
        Solid::new(Owner::Wall(0), [hand.a[0], hand.a[1], top + gap + 0.05], [0.5, 0.5, 0.05], 0.0)
    }

    #[test]
    fn home_is_free_and_every_link_has_a_capsule() {
        let (chain, m) = model();
        assert_eq!(m.collision(&chain, origin(), &HOME_JOINTS, &[]), None);
        for (k, name) in LINKS.iter().enumerate() {
            assert!(m.capsules().iter().any(|c| c.link == k), "{name}");
        }
        // Every pair three or more links apart is checked (none touches at home); the frames
        // place the hand where FK does.
        let caps = m.capsules();
        let apart = (0..caps.len())
            .flat_map(|i| (i + 1..caps.len()).map(move |j| (i, j)))
            .filter(|&(i, j)| caps[i].link.abs_diff(caps[j].link) >= SELF_APART)
            .count();
        assert_eq!(m.self_pairs().len(), apart);
        let f = chain.link_frames(&HOME_JOINTS);
        let hand = chain.forward(&HOME_JOINTS);
        assert!((f[8].translation.vector - hand.translation.vector).norm() < 1e-12);
    }

    #[test]
    fn a_link_at_the_margin_is_found_and_one_3_cm_away_is_not() {
        let (chain, m) = model();
        let at = |gap| {
            m.collision(&chain, origin(), &HOME_JOINTS, &[wall_above_the_hand(&m, &chain, gap)])
        };
        assert!(matches!(at(0.0), Some(Collision::World { owner: Owner::Wall(0), .. })));
        assert!(matches!(at(0.019), Some(Collision::World { .. })), "{:?}", at(0.019));
        assert_eq!(at(0.021), None);
        assert_eq!(at(0.03), None);
        // A wider margin finds the wall 3 cm away.
        let wide = m.clone().with_margin(0.05).unwrap();
        let wall = wall_above_the_hand(&m, &chain, 0.03);
        assert!(wide.collision(&chain, origin(), &HOME_JOINTS, &[wall]).is_some());
    }

    #[test]
    fn the_floor_and_the_base_are_obstacles() {
        let (chain, m) = model();
        // Turned back over the base and reaching down: the hand comes down onto it.
        let back = [2.8, 0.6, 0.0, -2.5, 0.0, 3.0, 0.785];
        let c = m.collision(&chain, origin(), &back, &[]);
        assert!(matches!(c, Some(Collision::Base { link: "panda_hand", .. })), "{c:?}");
        // The same reach forward passes the base's front edge and stays free.
        let front = [0.0, 0.8, 0.0, -2.8, 0.0, 3.5, 0.785];
        assert_eq!(m.collision(&chain, origin(), &front, &[]), None);
        // The floor: a capsule 1 cm above it is refused, one 3 cm above it is not.
        let mut caps = m.world_capsules(&chain, origin(), &front);
        let hand = caps.iter().position(|c| c.link == 8).unwrap();
        let lift = |caps: &mut Vec<WorldCapsule>, z: f64| {
            let c = &mut caps[hand];
            let dz = z - c.lowest_z();
            c.a[2] += dz;
            c.b[2] += dz;
        };
        lift(&mut caps, 0.01);
        let c = m.collision_of(&caps, origin(), &[]);
        assert!(matches!(c, Some(Collision::Floor { link: "panda_hand", .. })), "{c:?}");
        lift(&mut caps, 0.03);
        // Far from the base in x, so only the floor could be hit.
        for c in &mut caps {
            if c.link == 8 {
                c.a[0] += 1.0;
                c.b[0] += 1.0;
            }
        }
        assert_eq!(m.collision_of(&caps, origin(), &[]), None);
    }

    #[test]
    fn a_folded_arm_collides_with_itself() {
        let (chain, m) = model();
        // Elbow bent to its limit, wrist straight: the hand folds down onto the shoulder.
        let folded = [0.0, 0.0, 0.0, -3.07, 0.0, 0.0, 0.0];
        let c = m.collision(&chain, origin(), &folded, &[]);
        assert!(
            matches!(
                c,
                Some(Collision::SelfCollision { first: "panda_link2", second: "panda_link7" })
            ),
            "{c:?}"
        );
        // Wrist bent back out of the way: free again.
        assert_eq!(m.collision(&chain, origin(), &[0.0, 0.0, 0.0, -3.0, 0.0, 3.7, 0.0], &[]), None);
    }

    #[test]
    fn bad_capsule_files_are_refused_naming_the_entry() {
        let chain = PandaModel::load().unwrap().chain().clone();
        let base = BaseConfig::default();
        let with = |from: &str, to: &str| {
            let text = PANDA_CAPSULES.replacen(from, to, 1);
            ArmCollisionModel::from_json(&text, "caps.json", &chain, &base)
        };
        let e = with("\"link\": \"panda_link3\"", "\"link\": \"panda_link9\"").unwrap_err();
        assert!(matches!(e, CollisionModelError::UnknownLink { index: 3, .. }), "{e}");
        assert!(e.to_string().contains("capsules/3"), "{e}");
        let e = with("\"radius_m\": 0.06}", "\"radius_m\": -0.06}").unwrap_err();
        assert!(matches!(e, CollisionModelError::BadRadius { index: 0, .. }), "{e}");
        let e = with("\"link\": \"panda_link3\", ", "").unwrap_err();
        assert!(matches!(e, CollisionModelError::UnknownLink { index: 3, .. }), "{e}");
        let e = with("\"format\": \"godhs-arm-capsules/1\"", "\"format\": \"x\"").unwrap_err();
        assert!(matches!(e, CollisionModelError::Format { .. }), "{e}");
        let e = with("{\"link\": \"panda_link2\"", "{\"link\": \"panda_link1\"").unwrap_err();
        assert!(matches!(e, CollisionModelError::MissingLink { link: "panda_link2", .. }), "{e}");
        assert!(matches!(
            ArmCollisionModel::from_json("{", "caps.json", &chain, &base),
            Err(CollisionModelError::Parse { .. })
        ));
        // NaN cannot be written in JSON; a program can hand one over.
        let mut caps = ArmCollisionModel::load(&chain, &base).unwrap().capsules().to_vec();
        caps[5].b[1] = f64::NAN;
        let e = ArmCollisionModel::new(caps, &chain, &base, "built").unwrap_err();
        assert!(matches!(e, CollisionModelError::NotFinite { index: 5, field: "b", .. }), "{e}");
        assert!(ArmCollisionModel::load(&chain, &base).unwrap().with_margin(-0.01).is_err());
        assert!(ArmCollisionModel::load(&chain, &base).unwrap().with_margin(f64::NAN).is_err());
    }

    #[test]
    fn the_pairs_left_out_are_the_ones_touching_in_legal_poses() {
        let (chain, m) = model();
        let (lo, hi) = chain.limits();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let caps = m.capsules();
        let n = caps.len();
        let total = 5000;
        let mut touching = vec![vec![0usize; n]; n];
        for _ in 0..total {
            let q: [f64; 7] = std::array::from_fn(|k| rng.random_range(lo[k]..hi[k]));
            let w = m.world_capsules(&chain, origin(), &q);
            for i in 0..n {
                for j in i + 1..n {
                    touching[i][j] += usize::from(touch(&w[i], &w[j]));
                }
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let share = touching[i][j] as f64 / total as f64;
                let (a, b) = (caps[i].link, caps[j].link);
                let apart = a.abs_diff(b);
                let name = format!("{} {}: {:.1}%", LINKS[a], LINKS[b], 100.0 * share);
                match apart {
                    2 if (a, b) == (1, 3) => assert!((0.2..0.4).contains(&share), "{name}"),
                    2 => assert_eq!(share, 0.0, "{name}"),
                    a if a >= SELF_APART => assert!(share <= 0.03, "{name}"),
                    _ => {}
                }
            }
        }
    }

    #[test]
    fn no_point_of_the_arm_is_farther_from_a_joint_axis_than_the_bound() {
        let (chain, m) = model();
        let (lo, hi) = chain.limits();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..500 {
            let q: [f64; 7] = std::array::from_fn(|k| rng.random_range(lo[k]..hi[k]));
            let frames = chain.link_frames(&q);
            let caps = m.world_capsules(&chain, origin(), &q);
            let arm = arm_base_in_world(origin());
            // Joint k turns link k+1 about the z axis of link k+1's frame.
            for k in 0..7 {
                let f = arm * frames[k + 1];
                let (o, z) = (f.translation.vector, f.rotation * nalgebra::Vector3::z());
                for c in caps.iter().filter(|c| c.link > k) {
                    for p in [c.a, c.b] {
                        let d = nalgebra::Vector3::from(p) - o;
                        let r = (d - z * d.dot(&z)).norm() + c.radius_m;
                        assert!(r <= ARM_RADIUS_M, "joint {k}: {r}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_motion_through_a_box_is_found_though_both_ends_are_clear() {
        let (chain, m) = model();
        // Joint 1 swings the arm at home from one side to the other; a post stands in front of
        // the base in between, where the hand passes.
        let left = [1.2, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let right = [-1.2, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let post = Solid::new(Owner::Carrier(0), [0.5, 0.0, 1.5], [0.03, 0.03, 0.5], 0.0);
        let solids = [post];
        assert_eq!(m.collision(&chain, origin(), &left, &solids), None);
        assert_eq!(m.collision(&chain, origin(), &right, &solids), None);
        let c = m.motion_collision(&chain, origin(), &left, &right, &solids);
        assert!(matches!(c, Some(Collision::World { owner: Owner::Carrier(0), .. })), "{c:?}");
        // Without the post the motion is free; a NaN joint is refused.
        assert_eq!(m.motion_collision(&chain, origin(), &left, &right, &[]), None);
        let mut bad = right;
        bad[2] = f64::NAN;
        assert_eq!(
            m.motion_collision(&chain, origin(), &left, &bad, &[]),
            Some(Collision::NotFinite)
        );
    }

    /// Exact distance from point `p` to an oriented box.
    fn point_box(p: [f64; 3], s: &Solid) -> f64 {
        let c = s.pose.translation;
        let yaw = {
            let x = s.pose.rotation * parry3d::math::Vector::X;
            (x.y as f64).atan2(x.x as f64)
        };
        let d = [p[0] - c.x as f64, p[1] - c.y as f64, p[2] - c.z as f64];
        let local =
            [yaw.cos() * d[0] + yaw.sin() * d[1], -yaw.sin() * d[0] + yaw.cos() * d[1], d[2]];
        let h = s.shape.half_extents;
        let out = [0, 1, 2].map(|k| (local[k].abs() - [h.x, h.y, h.z][k] as f64).max(0.0));
        (out[0] * out[0] + out[1] * out[1] + out[2] * out[2]).sqrt()
    }

    #[test]
    fn the_checker_agrees_with_spheres_sampled_along_every_capsule() {
        // 300 seeded random configurations within the joint limits, each against 6 random
        // boxes near the arm; the reference samples spheres every 2 mm along each capsule's
        // axis (its distances exceed the true ones by at most 1 mm, plus single precision).
        let (chain, m) = model();
        let (lo, hi) = chain.limits();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut hits = 0;
        for case in 0..300 {
            let q: [f64; 7] = std::array::from_fn(|k| rng.random_range(lo[k]..hi[k]));
            let base = Pose2::new(0.0, 0.0, rng.random_range(-3.1..3.1));
            let caps = m.world_capsules(&chain, base, &q);
            let solids: Vec<Solid> = (0..6)
                .map(|i| {
                    let c = [
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(0.2..1.6),
                    ];
                    let h = [0.05, 0.05, 0.05].map(|v: f64| v + rng.random_range(0.0..0.2));
                    Solid::new(Owner::Carrier(i), c, h, rng.random_range(-3.1..3.1))
                })
                .collect();
            for c in &caps {
                for s in &solids {
                    let got = c.clearance_to_box(&s.pose, &s.shape);
                    let len = (0..3).map(|k| (c.b[k] - c.a[k]).powi(2)).sum::<f64>().sqrt();
                    let n = (len / 0.002).ceil().max(1.0) as usize;
                    let brute = (0..=n)
                        .map(|i| {
                            let t = i as f64 / n as f64;
                            let p = [0, 1, 2].map(|k| c.a[k] + t * (c.b[k] - c.a[k]));
                            (point_box(p, s) - c.radius_m).max(0.0)
                        })
                        .fold(f64::MAX, f64::min);
                    // The two agree to 1.5 mm everywhere.
                    assert!(
                        (got - brute).abs() <= 1.5e-3,
                        "case {case}: {} against box {:?}: checker {got}, spheres {brute}",
                        LINKS[c.link],
                        s.owner
                    );
                    // The verdicts agree outside that band round the margin.
                    if (brute - m.margin_m()).abs() > 1.5e-3 {
                        assert_eq!(got < m.margin_m(), brute < m.margin_m(), "case {case}");
                    }
                    hits += usize::from(brute < m.margin_m());
                }
            }
        }
        assert!(hits > 50, "the cases must include collisions: {hits}");
    }
}

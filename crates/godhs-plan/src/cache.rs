//! Work shared between the searches of one explored house: the planner's pure computations
//! memoised exactly.
//!
//! Every strategy and every episode of a benchmark searches the same explored house, and the
//! planner solves the same IK problems again and again: the same carrier feature from the same
//! sensed world gives the same camera candidates and chassis cells. Two computations are pure
//! functions of their inputs and are stored here: an IK solve checked for collisions
//! ([`crate::Planner::solve_clear`]: base pose, camera pose, seed, obstacles) and a joint-space
//! motion check ([`ArmCollisionModel::motion_collision`]: base pose, the two configurations,
//! obstacles). A lookup keys on the inputs' exact bits (floats by their bit patterns) and on the
//! obstacle set itself (interned by its full description, not a hash), so an answer from the
//! cache is the answer the computation gives, bit for bit, and a search's results do not depend
//! on what ran before it. What does depend on the robot's pose (the navigation window, the
//! chassis cells' distances, the orders) is computed every time.
//!
//! The cache stops storing (and keeps answering from what it holds) past [`MAX_ENTRIES`]
//! answers, so a long run's memory stays bounded.

use std::collections::HashMap;
use std::sync::Mutex;

use godhs_robot::{ArmCollisionModel, PandaChain, Solid};
use godhs_scene::Pose2;

use crate::ik::IkOutcome;
use crate::plan::CollisionCounts;
use crate::view::EePose;

/// Answers a cache holds at most (IK solves and motion checks together): about 60 MB.
pub const MAX_ENTRIES: usize = 250_000;

type Joints = [f64; 7];
type IkKey = (u32, [u64; 3], [u64; 6], [u64; 7]);
type MotionKey = (u32, [u64; 3], [u64; 7], [u64; 7]);

fn bits<const N: usize>(v: [f64; N]) -> [u64; N] {
    v.map(f64::to_bits)
}

fn pose_bits(p: Pose2) -> [u64; 3] {
    bits([p.x, p.y, p.yaw_rad])
}

/// How often the cache answered.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// IK solves answered from the cache.
    pub ik_hits: u64,
    /// IK solves computed (and stored, while there was room).
    pub ik_misses: u64,
    /// Motion checks answered from the cache.
    pub motion_hits: u64,
    /// Motion checks computed.
    pub motion_misses: u64,
    /// Distinct obstacle sets seen.
    pub obstacle_sets: usize,
}

#[derive(Default)]
struct Inner {
    obstacle_sets: HashMap<String, u32>,
    ik: HashMap<IkKey, (IkOutcome, usize, CollisionCounts)>,
    motions: HashMap<MotionKey, bool>,
    stats: CacheStats,
}

/// The memo of one explored house; share it (`Arc`) between the searches of that house.
#[derive(Default)]
pub struct PlanCache {
    inner: Mutex<Inner>,
}

impl std::fmt::Debug for PlanCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanCache").field("stats", &self.stats()).finish()
    }
}

impl PlanCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        // A poisoned lock only means another search panicked mid-insert; the maps are still
        // consistent (an insert is one call), so the cache goes on.
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The id of an obstacle set, the same for any set with the same description.
    pub fn obstacles_id(&self, obstacles: &[Solid]) -> u32 {
        let key = format!("{obstacles:?}");
        let mut inner = self.lock();
        let n = inner.obstacle_sets.len() as u32;
        let id = *inner.obstacle_sets.entry(key).or_insert(n);
        inner.stats.obstacle_sets = inner.obstacle_sets.len();
        id
    }

    fn full(inner: &Inner) -> bool {
        inner.ik.len() + inner.motions.len() >= MAX_ENTRIES
    }

    /// The IK answer for these inputs: from the cache, else `compute`d and stored.
    pub(crate) fn ik(
        &self,
        obstacles: u32,
        base: Pose2,
        ee: &EePose,
        seed: &Joints,
        compute: impl FnOnce() -> (IkOutcome, usize, CollisionCounts),
    ) -> (IkOutcome, usize, CollisionCounts) {
        let key = (
            obstacles,
            pose_bits(base),
            bits([ee.x, ee.y, ee.z, ee.roll, ee.pitch, ee.yaw]),
            bits(*seed),
        );
        {
            let mut inner = self.lock();
            if let Some(v) = inner.ik.get(&key).copied() {
                inner.stats.ik_hits += 1;
                return v;
            }
        }
        let v = compute();
        let mut inner = self.lock();
        inner.stats.ik_misses += 1;
        if !Self::full(&inner) {
            inner.ik.insert(key, v);
        }
        v
    }

    /// Whether the straight joint-space motion `from` -> `to` at `base` keeps clear of the
    /// obstacle set `obstacles` (`solids`, whose id it is), from the cache where it can.
    #[allow(clippy::too_many_arguments)]
    pub fn motion_clear(
        &self,
        model: &ArmCollisionModel,
        chain: &PandaChain,
        obstacles: u32,
        solids: &[Solid],
        base: Pose2,
        from: &Joints,
        to: &Joints,
    ) -> bool {
        let key = (obstacles, pose_bits(base), bits(*from), bits(*to));
        {
            let mut inner = self.lock();
            if let Some(v) = inner.motions.get(&key).copied() {
                inner.stats.motion_hits += 1;
                return v;
            }
        }
        let v = model.motion_collision(chain, base, from, to, solids).is_none();
        let mut inner = self.lock();
        inner.stats.motion_misses += 1;
        if !Self::full(&inner) {
            inner.motions.insert(key, v);
        }
        v
    }

    /// How often it answered, so far.
    pub fn stats(&self) -> CacheStats {
        self.lock().stats
    }
}

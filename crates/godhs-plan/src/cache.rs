//! Work shared between the searches of one explored house: the planner's pure computations
//! memoised exactly.
//!
//! Every strategy and every episode of a benchmark searches the same explored house, and the
//! planner solves the same IK problems again and again: the same carrier feature from the same
//! sensed world gives the same camera candidates and chassis cells. Three computations are pure
//! functions of their inputs and are stored here:
//!
//! - a whole plan ([`crate::Planner::plan_among_timed`]: the sensed world, the carrier's model,
//!   scan and own shape, the arm's obstacles, the feature, the start pose and the planner's
//!   settings). Coverage searches every house in the same order whatever the target, so its
//!   episodes of one house plan the same features from the same poses until each one's find;
//!   the strategies that rank by the target share their first looks where the rankings agree;
//! - an IK solve checked for collisions ([`crate::Planner::solve_clear`]: base pose, camera
//!   pose, seed, obstacles), shared by plans from different start poses;
//! - a joint-space motion check ([`ArmCollisionModel::motion_collision`]: base pose, the two
//!   configurations, obstacles);
//! - a navigation distance field on the sensed map ([`godhs_robot::field_from`]: the grid, its
//!   navigable cells, the source point), or the distances at a few cells of it
//!   ([`godhs_robot::distances_from`]), which the searches compute from wherever the robot
//!   stands to order rooms and carriers: the episodes of a house stand at the same poses often
//!   (the start, Coverage's stops before each one's find);
//! - the picture a search starts from: the sensed world ([`crate::SensedWorld::new`]) and the
//!   rooms segmented on it ([`godhs_robot::segment_rooms`]), from the robot's map, carriers,
//!   doors and trail, the same for every search of an explored house.
//!
//! A lookup keys on the inputs' exact bits (floats by their bit patterns) and on
//! the large inputs themselves (the world, the scan, the obstacle set, interned by their full
//! contents, not a hash), so an answer from the cache is the answer the computation gives, bit
//! for bit, and a search's results do not depend on what ran before it.
//!
//! The cache stops storing (and keeps answering from what it holds) past [`MAX_ENTRIES`]
//! answers, [`MAX_PLANS`] plans, [`MAX_INTERNED_BYTES`] of interned inputs or
//! [`MAX_FIELD_BYTES`] of distance fields, so a long run's memory stays bounded.

use std::collections::HashMap;
use std::sync::Mutex;

use std::sync::Arc;

use godhs_robot::{ArmCollisionModel, CarrierObservation, GridGeometry, Owner, PandaChain, Solid};
use godhs_robot::{BaseConfig, CarrierSighting, DoorSighting, OccupancyMap, Segmentation};
use godhs_scene::{Feature, Point2, Pose2};

use crate::exec::SensedWorld;
use crate::features::CarrierModel;
use crate::ik::IkOutcome;
use crate::plan::{CollisionCounts, PlanError, PoseMap, World};
use crate::view::EePose;

/// Answers a cache holds at most (IK solves and motion checks together): about 60 MB.
pub const MAX_ENTRIES: usize = 250_000;

/// Plans a cache holds at most (a plan is a few kB: its stops, views and distance matrix).
pub const MAX_PLANS: usize = 20_000;

/// Bytes of interned inputs (worlds, scans) a cache holds at most. A val house's sensed world is
/// about 20 kB (its navigable cells as bits, its solids) and changes only when perception
/// tracks a new carrier; a scan is 24 bytes a point.
pub const MAX_INTERNED_BYTES: usize = 48 << 20;

/// Distance queries ([`PlanCache::distances_from`]) a cache holds at most (each a few cells).
pub const MAX_DISTANCES: usize = 50_000;

/// Start pictures ([`PlanCache::start_picture`]) a cache holds at most (each about 1 MB with
/// its key: the map's evidence, the world's navigable cells and solids, the rooms' cells).
pub const MAX_STARTS: usize = 4;

/// Bytes of distance fields a cache holds at most (a field is 8 bytes a cell of the house's
/// grid: about 0.5 MB for a val house at 5 cm).
pub const MAX_FIELD_BYTES: usize = 64 << 20;

type Joints = [f64; 7];
type IkKey = (u32, [u64; 3], [u64; 6], [u64; 7]);
type MotionKey = (u32, [u64; 3], [u64; 7], [u64; 7]);
/// World, scan and obstacle ids, then the small inputs' bytes.
type PlanKey = (u32, u32, u32, Vec<u8>);

/// The exact bytes of a computation's inputs: floats by their bit patterns, lengths before
/// sequences, so two inputs give the same bytes only when they are the same.
#[derive(Debug, Default, Clone, PartialEq, Eq, Hash)]
pub(crate) struct KeyBytes(Vec<u8>);

impl KeyBytes {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }

    fn f32(&mut self, v: f32) {
        self.0.extend_from_slice(&v.to_bits().to_le_bytes());
    }

    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }

    fn pose2(&mut self, p: Pose2) {
        self.f64(p.x);
        self.f64(p.y);
        self.f64(p.yaw_rad);
    }

    fn solid(&mut self, s: &Solid) {
        match s.owner {
            Owner::Wall(i) => {
                self.0.push(0);
                self.u64(i as u64);
            }
            Owner::Carrier(i) => {
                self.0.push(1);
                self.u64(i as u64);
            }
        }
        let h = s.shape.half_extents;
        let (t, r) = (s.pose.translation, s.pose.rotation);
        for v in [h.x, h.y, h.z, t.x, t.y, t.z, r.x, r.y, r.z, r.w] {
            self.f32(v);
        }
        for v in [s.aabb.mins, s.aabb.maxs] {
            for c in [v.x, v.y, v.z] {
                self.f32(c);
            }
        }
    }

    fn solids(&mut self, solids: &[Solid]) {
        self.u64(solids.len() as u64);
        for s in solids {
            self.solid(s);
        }
    }

    /// A grid and its navigable cells (packed).
    fn navigable(g: &GridGeometry, navigable: &[bool]) -> Self {
        let mut k = Self::default();
        for v in [g.x0, g.y0, g.resolution_m] {
            k.f64(v);
        }
        k.u64(g.width as u64);
        k.u64(g.height as u64);
        k.u64(navigable.len() as u64);
        for chunk in navigable.chunks(8) {
            k.0.push(chunk.iter().enumerate().fold(0u8, |b, (i, &on)| b | (u8::from(on) << i)));
        }
        k
    }

    /// The sensed world: grid, navigable cells, solids.
    fn world(world: World<'_>) -> Self {
        let mut k = Self::navigable(world.map, world.navigable);
        k.solids(world.solids);
        k
    }

    fn observation(obs: &CarrierObservation) -> Self {
        let mut k = Self::default();
        k.str(&obs.track);
        k.u64(obs.points.len() as u64);
        for p in &obs.points {
            for v in p {
                k.f64(*v);
            }
        }
        k.u64(obs.footprint_cells.len() as u64);
        for (i, j) in &obs.footprint_cells {
            k.0.extend_from_slice(&i.to_le_bytes());
            k.0.extend_from_slice(&j.to_le_bytes());
        }
        k.f64(obs.resolution_m);
        k
    }

    fn carrier(&mut self, c: &CarrierModel) {
        self.str(&c.id);
        self.u64(c.index as u64);
        self.pose2(c.pose);
        for v in c.size_m {
            self.f64(v);
        }
        self.f64(c.elevation_m);
        self.0.push(u8::from(c.openable));
        self.0.push(u8::from(c.open_interior));
    }
}

/// The key of one planning problem ([`PlanCache::plan_key`]).
#[derive(Debug, Clone)]
pub(crate) struct PlanProblem(PlanKey);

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
    /// Distance fields (and distances at a few cells) answered from the cache.
    pub field_hits: u64,
    /// Distance fields computed.
    pub field_misses: u64,
    /// Plans answered from the cache.
    pub plan_hits: u64,
    /// Plans computed.
    pub plan_misses: u64,
}

#[derive(Default)]
struct Inner {
    obstacle_sets: HashMap<KeyBytes, u32>,
    ik: HashMap<IkKey, (IkOutcome, usize, CollisionCounts)>,
    motions: HashMap<MotionKey, bool>,
    /// Interned inputs by kind ([`Interned`]).
    interned: [HashMap<KeyBytes, u32>; 3],
    interned_bytes: usize,
    plans: HashMap<PlanKey, Result<PoseMap, PlanError>>,
    fields: HashMap<(u32, [u64; 2]), Arc<Vec<f64>>>,
    field_bytes: usize,
    distances: HashMap<(u32, [u64; 2], Vec<usize>), Vec<f64>>,
    starts: HashMap<KeyBytes, Arc<(SensedWorld, Segmentation)>>,
    stats: CacheStats,
}

/// The kinds of interned inputs.
#[derive(Debug, Clone, Copy)]
enum Interned {
    World = 0,
    Scan = 1,
    Navigable = 2,
}

impl Inner {
    /// The id of `key` among the inputs of its `kind`; `None` when it is new and there is no
    /// room for it.
    fn intern(&mut self, kind: Interned, key: KeyBytes) -> Option<u32> {
        let room = self.interned_bytes + key.0.len() <= MAX_INTERNED_BYTES;
        let map = &mut self.interned[kind as usize];
        if let Some(id) = map.get(&key) {
            return Some(*id);
        }
        if !room {
            return None;
        }
        let id = map.len() as u32;
        self.interned_bytes += key.0.len();
        map.insert(key, id);
        Some(id)
    }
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
        let mut key = KeyBytes::default();
        key.solids(obstacles);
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

    /// The key of a planning problem: every input of [`crate::Planner::plan_among_timed`] but
    /// the timer, and the planner's settings (`settings`: their description). `None` when the
    /// cache has no room left for a new world or scan.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn plan_key(
        &self,
        settings: &str,
        world: World<'_>,
        carrier: &CarrierModel,
        own_shape: &[Solid],
        obstacles: u32,
        obs: &CarrierObservation,
        feature: Feature,
        start: Pose2,
    ) -> Option<PlanProblem> {
        let (w, o) = (KeyBytes::world(world), KeyBytes::observation(obs));
        let mut rest = KeyBytes::default();
        rest.str(settings);
        rest.carrier(carrier);
        rest.solids(own_shape);
        rest.str(&format!("{feature:?}"));
        rest.pose2(start);
        let mut inner = self.lock();
        let w = inner.intern(Interned::World, w)?;
        let o = inner.intern(Interned::Scan, o)?;
        Some(PlanProblem((w, o, obstacles, rest.0)))
    }

    /// The stored plan of `problem`, if any.
    pub(crate) fn plan(&self, problem: &PlanProblem) -> Option<Result<PoseMap, PlanError>> {
        let mut inner = self.lock();
        let hit = inner.plans.get(&problem.0).cloned();
        if hit.is_some() {
            inner.stats.plan_hits += 1;
        }
        hit
    }

    /// Stores the plan computed for `problem` (while there is room).
    pub(crate) fn store_plan(&self, problem: PlanProblem, plan: &Result<PoseMap, PlanError>) {
        let mut inner = self.lock();
        inner.stats.plan_misses += 1;
        if inner.plans.len() < MAX_PLANS {
            inner.plans.insert(problem.0, plan.clone());
        }
    }

    /// Navigation distances on `navigable` (cells of `g`) from `from` to every cell:
    /// [`godhs_robot::field_from`], from the cache where it can.
    pub fn field_from(&self, g: &GridGeometry, navigable: &[bool], from: Point2) -> Arc<Vec<f64>> {
        let key = KeyBytes::navigable(g, navigable);
        let key = {
            let mut inner = self.lock();
            let id = inner.intern(Interned::Navigable, key);
            let key = id.map(|id| (id, [from.x.to_bits(), from.y.to_bits()]));
            if let Some(f) = key.and_then(|k| inner.fields.get(&k).cloned()) {
                inner.stats.field_hits += 1;
                return f;
            }
            key
        };
        let field = Arc::new(godhs_robot::field_from(g, navigable, from));
        let mut inner = self.lock();
        inner.stats.field_misses += 1;
        let bytes = field.len() * std::mem::size_of::<f64>();
        if let Some(key) = key {
            if inner.field_bytes + bytes <= MAX_FIELD_BYTES {
                inner.field_bytes += bytes;
                inner.fields.insert(key, field.clone());
            }
        }
        field
    }

    /// [`Self::field_from`]'s distances at `cells` only ([`godhs_robot::distances_from`]: the
    /// same numbers, the search stopped once they are settled), from the cache where it can.
    pub fn distances_from(
        &self,
        g: &GridGeometry,
        navigable: &[bool],
        from: Point2,
        cells: &[usize],
    ) -> Vec<f64> {
        let key = KeyBytes::navigable(g, navigable);
        let key = {
            let mut inner = self.lock();
            let id = inner.intern(Interned::Navigable, key);
            let key = id.map(|id| (id, [from.x.to_bits(), from.y.to_bits()], cells.to_vec()));
            if let Some(d) = key.as_ref().and_then(|k| inner.distances.get(k).cloned()) {
                inner.stats.field_hits += 1;
                return d;
            }
            key
        };
        let d = godhs_robot::distances_from(g, navigable, from, cells);
        let mut inner = self.lock();
        inner.stats.field_misses += 1;
        if let Some(key) = key {
            if inner.distances.len() < MAX_DISTANCES {
                inner.distances.insert(key, d.clone());
            }
        }
        d
    }

    /// The sensed world of `map`, `carriers`, `base` and `trail`, and the rooms segmented on
    /// it with `doors`: `compute`d, or from the cache when the same inputs were seen before.
    pub fn start_picture(
        &self,
        map: &OccupancyMap,
        carriers: &[CarrierSighting],
        base: &BaseConfig,
        trail: &[Point2],
        doors: &[DoorSighting],
        compute: impl FnOnce() -> (SensedWorld, Segmentation),
    ) -> Arc<(SensedWorld, Segmentation)> {
        let mut key = KeyBytes::default();
        let g = map.geometry;
        for v in [g.x0, g.y0, g.resolution_m] {
            key.f64(v);
        }
        key.u64(g.width as u64);
        key.u64(g.height as u64);
        key.u64(map.log_odds().len() as u64);
        for l in map.log_odds() {
            key.f32(*l);
        }
        key.u64(trail.len() as u64);
        for p in trail {
            key.f64(p.x);
            key.f64(p.y);
        }
        // Small, and every float printed so that it reads back the same: exact.
        key.str(&format!("{carriers:?}|{base:?}|{doors:?}"));
        if let Some(hit) = self.lock().starts.get(&key).cloned() {
            return hit;
        }
        let picture = Arc::new(compute());
        let mut inner = self.lock();
        if inner.starts.len() < MAX_STARTS {
            inner.starts.insert(key, picture.clone());
        }
        picture
    }

    /// How often it answered, so far.
    pub fn stats(&self) -> CacheStats {
        self.lock().stats
    }
}

//! The search loop: Algorithm 1 and the baselines over one simulator, one reasoner, and one
//! target or several (a request's; [`godhs_reason::Target`], each matched by its labels).
//!
//! Every strategy shares the same primitive, *looking at one search unit* (a carrier and one of
//! its features): go to the carrier and focus-scan it (once per carrier; where its approach pose
//! cannot be driven to, from up to [`APPROACH_TRIES`] other cells before it is skipped), plan the
//! feature's views with the planner (our exact orders), execute them, and after every view check
//! the detections for the target. Strategies differ only in the order of units. Each lives in its own module
//! (`godhs`, `coverage`, `random`, `oracle`, `flat`, `godhs_plus`) behind one trait
//! (`strategy::SearchStrategy`, registered in `strategy::of`); the engine's state is private to
//! this module, and the metrics are taken from it by `tally`. The orders:
//!
//! - **godhs** (Algorithm 1): InferRoom for every segmented room from the carriers seen in it;
//!   SortRooms; for each room: enter it, ClassifyCarrier on the carriers seen there, focus-scan
//!   each chosen carrier (each time the nearest not yet scanned), SortCarriers; for each
//!   carrier: ReasonFeatures among the features its structure offers; look at each chosen feature in order. *Dynamic updates* (Sec. III-A), when
//!   [`SearchConfig::dynamic`] holds: carriers first detected during inspection views join their
//!   room's list (ClassifyCarrier is asked about them); after each searched carrier whose room
//!   still has candidates, SortCarriers is asked again over the remaining and new candidates;
//!   after each searched room with two or more rooms left, SortRooms is asked again over the
//!   rooms left. These re-asks are counted as `reevaluation_calls`. SortRooms is given the
//!   rooms nearest first (navigation distance to each room's entry from where the robot is), so
//!   that rooms the reasoner ranks alike (two bedrooms, for a reasoner that knows room types)
//!   come in the order that drives less: the embedded reasoner breaks ties in input order.
//!   (Both orders measured: `docs/experiments/search.md`.)
//! - **coverage**: rooms nearest first (navigation distance to the room's entry, from wherever
//!   the robot is), in each room the carriers nearest first, every feature of every carrier.
//! - **random**: a seeded uniformly random order of rooms, of carriers in each room and of
//!   features of each carrier.
//! - **oracle**: reads the ground truth and looks first at the carrier feature holding the
//!   nearest instance of the target (then the next instances).
//! - **flat**: one SortCarriers call over every carrier of the house, then ReasonFeatures per
//!   carrier, in that order.
//! - **godhs-plus** (beyond the paper, [`crate::plus`]): InferRoom, SortRooms, one house-wide
//!   SortCarriers and one per room give a prior over every (carrier, feature) unit; each step looks
//!   where detection probability per second of estimated cost is highest (ordered exactly among
//!   the best few), asking ReasonFeatures when a carrier first comes up, and updates the belief
//!   by Bayes' rule after each failed look. Every choice is a `belief` event in the trace.
//!
//! GODHS, before leaving a room, searches the carriers ClassifyCarrier left out there while one
//! is likelier than the next room's likeliest carrier, P(room) P(c | room) against P(next)
//! P(c' | next) (ours, beyond the paper: [`SearchConfig::leftovers`]; a likely room whose filter
//! dropped the target's carrier was otherwise left for every other room first). After its
//! rooms, it goes back over them in the order searched and asks SortCarriers and
//! ReasonFeatures again about the carriers and features the filters left out (counted as
//! re-evaluations).
//!
//! *Several goals* (ours, for requests in words): the strategy runs for the first goal, then,
//! once it is found, again for the next one not yet found, from where the robot stands and with
//! the units already searched skipped (every view was checked for every pending goal, so a goal
//! seen while searching for another is found then; a unit's views all run while another goal is
//! pending). With [`SearchConfig::verify_finds`], each candidate find is put to VerifyFind first
//! and a rejected one does not end the search. The metrics are the whole run's.
//!
//! After its own order, a strategy falls through to an *exhaustive pass* over every unit not yet
//! searched, nearest carrier first ([`SearchConfig::exhaustive_fallback`]), so that a target that
//! is present and reachable is always found when no budget runs out. A failed reasoner call never
//! stops a search: the candidates' given order stands in and the fallback is counted.

use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, Instant};

use std::sync::Arc;

use crate::SearchObserver;
use godhs_plan::CarrierModel;
use godhs_plan::PlanCache;
use godhs_plan::{execute, ArmGuard, SensedWorld};
use godhs_plan::{ChOrder, EeOrder, PlanTimes, Planner, Stop};
use godhs_reason::{Decision, ReasonError, Reasoner};
use godhs_robot::CarrierObservation;
use godhs_robot::DetectionKind;
use godhs_robot::NavError;
use godhs_robot::Referee;
use godhs_robot::Robot;
use godhs_robot::{segment_rooms, Segmentation};
use godhs_scene::{Feature, Point2, Pose2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::config::{SearchConfig, Strategy};

mod coverage;
#[cfg(test)]
mod double;
mod flat;
mod godhs;
mod godhs_plus;
mod oracle;
mod queries;
mod random;
mod strategy;
mod tally;
mod vote;
use crate::metrics::{Metrics, Outcome};
use crate::trace::{r6, DecisionRecord, Event};
use godhs_reason::Target;
use tally::compute;

/// What a search produced.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SearchReport {
    /// The target as given (several: their concepts joined by ` | `).
    pub target: String,
    /// Each target's find, in search order (one entry for one target).
    pub finds: Vec<TargetFind>,
    /// The strategy.
    pub strategy: Strategy,
    /// The reasoner's name.
    pub reasoner: String,
    /// The outcome.
    pub outcome: Outcome,
    /// Every metric.
    pub metrics: Metrics,
    /// The trace.
    #[serde(skip)]
    pub trace: Vec<Event>,
}

/// One target's part of a search.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TargetFind {
    /// The target's concept.
    pub target: String,
    /// The label found, if it was.
    pub found: Option<String>,
    /// Simulated search time at the find, seconds.
    pub t_s: Option<f64>,
    /// Units searched by then.
    pub units: Option<usize>,
}

/// A target sighting: the detector's label and the position.
type Sighting = (String, [f64; 3]);

/// A find: the label, the position, the carrier and the feature searched.
type Find = (String, [f64; 3], String, Feature);

/// One view's record: (stop, view) indices, detections, each pending goal's sighting, the finds
/// it made (confirmed where confirmation is on), and the pass over the unit's views.
type ViewSeen = ((usize, usize), usize, Vec<(usize, Sighting)>, Vec<(usize, Sighting)>, usize);

/// GODHS looks again at a unit whose looks so far missed a target there with at least this
/// probability by the detector model (set by reasoning, not tuned: one look in ten that would
/// have missed; the `realistic` preset's views at arm's length miss about one in ten).
pub const LOOK_AGAIN_MISS: f64 = 0.1;

/// Approach poses tried after the first when the drive to a carrier's approach pose fails
/// (unreachable, or blocked on the robot's own map) before the carrier is skipped. Set by what
/// the robot must do, not tuned: without them, a carrier whose nearest approach cell lies in a
/// pocket the base cannot enter was never searched (train house 36: a bed 0.7 m from the
/// robot); each failed try costs no time in the simulator, a real base's planner answers at
/// once too.
pub const APPROACH_TRIES: usize = 4;

/// How far another approach pose stands from every one that failed, metres (a cell beside a
/// failed one is most likely in the same pocket).
pub const APPROACH_APART_M: f64 = 0.5;

/// Most looks at one unit (the first included), for GODHS's looking again and godhs-plus's.
/// Chosen on the ProcTHOR **train** houses under `realistic` (500 episodes, GODHS and
/// godhs-plus, with [`crate::HIDDEN_SHARE`], git b260595 and after): at 3 looks godhs-plus
/// succeeded in 93.2% (OSR 29.16%) and GODHS in 92.6%, at 5 in 94.0% (OSR 28.45%) and 93.4%.
/// Checked again at git ee46572: godhs-plus at 5 looks 95.4% (OSR 27.20%, 668 s), at 8 96.0%
/// (26.88%, 732 s), at 12 96.0% (26.88%, 756 s); GODHS 93.4% at 5 and at 8 (its bar to look
/// again, [`LOOK_AGAIN_MISS`], stops it first). 8 has 12's success in less time.
pub const MAX_LOOKS: usize = 8;

/// A detection of a pending goal not yet seen again: goal, label, position, (stop, view), pass.
type Candidate = (usize, String, [f64; 3], (usize, usize), usize);

/// The (stop, view) of a sighting made by an earlier look at the unit: no view of this one.
const EARLIER_LOOK: (usize, usize) = (usize::MAX, usize::MAX);

/// How close a find must lie to an instance of the target (beyond the item's half size) not to
/// be a false find, metres; the widest a confirmation may reach ([`confirm_radius_m`]): three
/// standard deviations of the `harsh` preset's position noise (0.05 m per axis) over the
/// difference of two draws, about 0.26 m, rounded up.
pub const CONFIRM_RADIUS_M: f64 = 0.3;

/// The narrowest a confirmation reaches, metres (a detector that states no position noise).
pub const CONFIRM_FLOOR_M: f64 = 0.1;

/// How close a second detection must lie to the first to confirm it, metres, by the detector
/// model's position noise `sigma` per axis: the difference of two draws has `sigma sqrt(2)` per
/// axis, and a true pair lies beyond four of those with probability about 0.001 (in three
/// dimensions); within [[`CONFIRM_FLOOR_M`], [`CONFIRM_RADIUS_M`]]. `realistic`: 0.113 m,
/// `harsh`: 0.283 m. The narrower, the less often two false detections pair up by chance.
pub fn confirm_radius_m(detector: &godhs_robot::DetectorModel) -> f64 {
    let r = 4.0 * std::f64::consts::SQRT_2 * detector.position_sigma_m;
    if r.is_finite() {
        r.clamp(CONFIRM_FLOOR_M, CONFIRM_RADIUS_M)
    } else {
        CONFIRM_RADIUS_M
    }
}

/// A carrier the searcher knows of.
#[derive(Debug, Clone)]
struct Known {
    track: String,
    label: String,
    room: usize,
}

pub(crate) struct Engine<'a> {
    robot: &'a mut dyn Robot,
    /// Told of each trace event as it is made, with the robot as it stands then.
    observer: Option<&'a mut (dyn SearchObserver + 'a)>,
    /// The evaluator's handle: metrics and the Oracle only.
    referee: &'a Referee,
    /// What the robot sensed, as the planner sees it (rebuilt when perception tracks a new
    /// carrier).
    world: SensedWorld,
    reasoner: &'a dyn Reasoner,
    planner: Planner,
    cfg: SearchConfig,
    /// The current goal's concept, given to the queries.
    target: String,
    /// Every target of the request, in the order they are searched for.
    goals: Vec<Target>,
    /// The goal searched for now.
    goal: usize,
    /// Each goal's verified find, when made: (label, position, carrier, feature).
    finds: Vec<Option<Find>>,
    seg: Segmentation,
    room_types: Vec<String>,
    known: Vec<Known>,
    trace: Vec<Event>,
    calls: usize,
    reeval_calls: usize,
    fallbacks: usize,
    tokens: u64,
    wall_reason: Duration,
    wall_plan: Duration,
    /// The planner's phases, summed over the search.
    plan_times: PlanTimes,
    /// Segmenting rooms and sensing the world at the start.
    wall_segmentation: Duration,
    /// Executing views on the robot.
    wall_looking: Duration,
    /// When the search began (wall clock, for the figures only).
    wall_start: Instant,
    scans: BTreeMap<String, Option<CarrierObservation>>,
    searched_units: BTreeSet<(String, Feature)>,
    found: Option<Find>,
    /// Each goal's find time and units searched by then.
    found_at: Vec<Option<(f64, usize)>>,
    stopped: Option<String>,
    /// The robot's fault that stopped the search, if one did.
    faulted: Option<String>,
    t0: f64,
    base0: f64,
    log0: usize,
    start: Pose2,
    ee_path: f64,
    views: usize,
    last_cam: Option<[f64; 3]>,
    rng: ChaCha8Rng,
    explore_time_s: f64,
    explore_path_m: f64,
    explore_coverage: f64,
    deadline: Option<Instant>,
    trail0: usize,
    /// The length of the robot's trail when `world` last took it in.
    world_trail: usize,
    /// Probabilities of the last decision's answer, by key (empty when it gave none).
    last_probs: BTreeMap<String, f64>,
    /// Approach poses of carriers, once computed (the map they depend on does not change).
    approaches: BTreeMap<String, Option<Pose2>>,
    /// Views taken only to see a detection again (second passes over a unit's views).
    confirm_views: usize,
    /// Looks at units already searched (looking again).
    relooks: usize,
    /// The detector model's miss probability of the last look (see `look`).
    last_look_miss: f64,
    /// Per unit searched: the probability that every look at it missed a target there, by the
    /// detector model.
    unit_miss: BTreeMap<(String, Feature), f64>,
    /// Units in the order first searched.
    search_order: Vec<(String, Feature)>,
    /// Per unit: the looks that took views.
    unit_looks: BTreeMap<(String, Feature), usize>,
    /// Units whose last look saw the current goal once and never again (looked at again first).
    unconfirmed: BTreeSet<(String, Feature)>,
    /// Per unit: detections of pending goals its last look saw once and never again (the next
    /// look's detection near one confirms it: the robot has driven away and back, a new image;
    /// only the last look's, so that detections scattered at random over many looks do not
    /// pair up by chance). Kept with their view as [`EARLIER_LOOK`].
    sightings: BTreeMap<(String, Feature), Vec<Candidate>>,
    /// Every item report of the search's views, as votes on what each spot shows ([`vote`]).
    votes: vote::Votes,
    /// Each unit's plan of its first look (arm obstacles, pose map, ordered stops), for looking
    /// again (kept only when the detector can miss).
    plans: BTreeMap<(String, Feature), Arc<UnitPlan>>,
}

/// A unit's plan: the arm's obstacles, the pose map and its stops in execution order.
type UnitPlan = (Vec<godhs_robot::Solid>, godhs_plan::PoseMap, Vec<godhs_plan::Stop>);

/// Runs one search on an explored simulator (see [`crate::search`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run<'a>(
    robot: &'a mut dyn Robot,
    referee: &'a Referee,
    exploration: (f64, f64, f64, u64),
    reasoner: &'a dyn Reasoner,
    goals: &[Target],
    cfg: &SearchConfig,
    plan_cache: Option<Arc<PlanCache>>,
    observer: Option<&'a mut (dyn SearchObserver + 'a)>,
) -> SearchReport {
    let goals: Vec<Target> = goals.to_vec();
    let mut planner =
        Planner::for_arm(&robot.spec(), robot.panda(), robot.arm_collision(), cfg.plan);
    if let Some(c) = plan_cache {
        planner = planner.with_cache(c);
    }
    let wall_start = Instant::now();
    let (carriers, trail, doors) = (robot.carriers(), robot.trail(), robot.doors());
    let base = robot.spec().base;
    let picture = || {
        let world = SensedWorld::new(robot.map(), carriers.clone(), &base, trail);
        // Rooms on the same sensed floor the planner uses (computed once).
        let seg = segment_rooms(robot.map(), &world.navigable, &world.carriers, &doors);
        (world, seg)
    };
    let (world, seg) = match planner.cache() {
        Some(c) => {
            let p = c.start_picture(robot.map(), &carriers, &base, trail, &doors, picture);
            (p.0.clone(), p.1.clone())
        }
        None => picture(),
    };
    let known: Vec<Known> = world
        .carriers
        .iter()
        .map(|s| Known {
            room: room_of(&seg, s.position),
            track: s.track.clone(),
            label: s.label.clone(),
        })
        .collect();
    let wall_segmentation = wall_start.elapsed();
    let t0 = robot.time_s();
    let base0 = robot.base_path_m();
    let log0 = robot.log().len();
    let start = robot.pose();
    let mut e = Engine {
        room_types: vec![String::new(); seg.rooms.len()],
        robot,
        observer,
        referee,
        world,
        reasoner,
        planner,
        cfg: cfg.clone(),
        target: goals.first().map(|g| g.concept.trim().to_owned()).unwrap_or_default(),
        finds: vec![None; goals.len()],
        goals,
        goal: 0,
        seg,
        known,
        trace: Vec::new(),
        calls: 0,
        reeval_calls: 0,
        fallbacks: 0,
        tokens: 0,
        wall_reason: Duration::ZERO,
        wall_plan: Duration::ZERO,
        plan_times: PlanTimes::default(),
        wall_segmentation,
        wall_looking: Duration::ZERO,
        wall_start,
        scans: BTreeMap::new(),
        searched_units: BTreeSet::new(),
        found: None,
        found_at: Vec::new(),
        stopped: None,
        faulted: None,
        t0,
        base0,
        log0,
        start,
        ee_path: 0.0,
        views: 0,
        last_cam: None,
        rng: ChaCha8Rng::seed_from_u64(cfg.seed ^ 0x9e37_79b9_7f4a_7c15),
        explore_time_s: exploration.0,
        explore_path_m: exploration.1,
        explore_coverage: exploration.2,
        deadline: cfg.max_wall_s.map(|s| Instant::now() + Duration::from_secs_f64(s.max(0.0))),
        trail0: 0,
        world_trail: 0,
        last_probs: BTreeMap::new(),
        approaches: BTreeMap::new(),
        confirm_views: 0,
        relooks: 0,
        last_look_miss: 1.0,
        unit_miss: BTreeMap::new(),
        search_order: Vec::new(),
        unit_looks: BTreeMap::new(),
        unconfirmed: BTreeSet::new(),
        sightings: BTreeMap::new(),
        votes: vote::Votes::default(),
        plans: BTreeMap::new(),
    };
    e.found_at = vec![None; e.goals.len()];
    e.trail0 = e.robot.trail().len();
    e.world_trail = e.trail0;
    let named: Vec<String> = e.goals.iter().map(|g| g.concept.trim().to_owned()).collect();
    e.push(Event::Start {
        t_s: 0.0,
        target: named.join(" | "),
        strategy: cfg.strategy.as_str().to_owned(),
        reasoner: reasoner.name().to_owned(),
        seed: cfg.seed,
    });
    e.push(Event::Explored {
        t_s: 0.0,
        seed: exploration.3,
        time_s: r6(e.explore_time_s),
        coverage: r6(e.explore_coverage),
        path_m: r6(e.explore_path_m),
        rooms: e.seg.rooms.len(),
        carriers: e.known.len(),
    });
    // One goal after the other, in the order given; each view is checked for every goal not yet
    // found, so a goal seen while searching for another is found then, and units searched for
    // one goal are not searched again for the next (they were looked at for all).
    loop {
        strategy::of(cfg.strategy).search(&mut e);
        if !e.done() && cfg.strategy == Strategy::Godhs {
            e.look_again_pass();
        }
        if !e.done() && cfg.exhaustive_fallback {
            e.exhaustive();
        }
        if e.stopped.is_some() {
            break;
        }
        let Some(next) = (0..e.goals.len()).find(|&g| e.finds[g].is_none()) else { break };
        if next == e.goal {
            break; // its search ran to the end without a find
        }
        e.goal = next;
        e.target = e.goals[next].concept.trim().to_owned();
        e.found = None;
    }
    // The tally reports on the whole run: found when every goal is, else on the first goal
    // missing.
    if let Some(missing) = (0..e.goals.len()).find(|&g| e.finds[g].is_none()) {
        e.goal = missing;
        e.target = e.goals[missing].concept.trim().to_owned();
        e.found = None;
    }
    let (outcome, metrics) = compute(&e);
    let route = route_points(&e.robot.trail()[e.trail0.min(e.robot.trail().len())..]);
    e.push(Event::Route { t_s: e.now(), points: route });
    e.push(Event::End { t_s: r6(e.robot.time_s() - e.t0), outcome: outcome.name().to_owned() });
    SearchReport {
        target: named.join(" | "),
        finds: (0..e.goals.len())
            .map(|g| TargetFind {
                target: e.goals[g].concept.clone(),
                found: e.finds[g].as_ref().map(|f| f.0.clone()),
                t_s: e.found_at[g].map(|x| x.0),
                units: e.found_at[g].map(|x| x.1),
            })
            .collect(),
        strategy: cfg.strategy,
        reasoner: reasoner.name().to_owned(),
        outcome,
        metrics,
        trace: e.trace,
    }
}

/// The segmented room holding a point, or the one whose centroid is nearest.
fn room_of(seg: &Segmentation, p: [f64; 2]) -> usize {
    if let Some(r) = seg.room_at(Point2::new(p[0], p[1])) {
        return r;
    }
    seg.rooms
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let da = (a.1.centroid[0] - p[0]).hypot(a.1.centroid[1] - p[1]);
            let db = (b.1.centroid[0] - p[0]).hypot(b.1.centroid[1] - p[1]);
            da.total_cmp(&db)
        })
        .map_or(0, |(k, _)| k)
}

impl Engine<'_> {
    fn push(&mut self, e: Event) {
        if let Some(o) = self.observer.as_deref_mut() {
            o.event(&e, &*self.robot);
        }
        self.trace.push(e);
    }

    fn now(&self) -> f64 {
        r6(self.robot.time_s() - self.t0 + self.calls as f64 * self.cfg.reasoning_s_per_call)
    }

    fn done(&self) -> bool {
        self.found.is_some() || self.stopped.is_some()
    }

    /// Whether the budgets allow going on; records why not.
    fn budget_ok(&mut self) -> bool {
        if self.done() {
            return false;
        }
        if let Some(f) = self.robot.fault() {
            self.stopped = Some(format!("robot fault: {f}"));
            self.faulted = Some(f);
        } else if self.now() > self.cfg.max_time_s {
            self.stopped = Some(format!("time budget of {} s", self.cfg.max_time_s));
        } else if self.calls >= self.cfg.max_reasoner_calls {
            self.stopped =
                Some(format!("budget of {} reasoner calls", self.cfg.max_reasoner_calls));
        } else if self.deadline.is_some_and(|d| Instant::now() > d) {
            self.stopped =
                Some(format!("wall-time limit of {} s", self.cfg.max_wall_s.unwrap_or(0.0)));
        }
        self.stopped.is_none()
    }

    /// Asks the reasoner; on failure (or with the call budget spent) the candidates' order
    /// stands in. `complete` appends candidates the answer left out (ranking queries).
    fn ask(
        &mut self,
        query: &str,
        about: &str,
        candidates: &[String],
        complete: bool,
        reevaluation: bool,
        call: impl FnOnce(&dyn Reasoner) -> Result<Decision, ReasonError>,
    ) -> Vec<String> {
        let t_s = self.now();
        let mut record = DecisionRecord {
            query: query.to_owned(),
            about: about.to_owned(),
            candidates: candidates.to_vec(),
            answer: Vec::new(),
            probabilities: None,
            backend: self.reasoner.name().to_owned(),
            template: String::new(),
            fallback: None,
            corrections: 0,
            reasks: 0,
            reevaluation,
        };
        self.last_probs.clear();
        let mut answer: Vec<String> = if !self.budget_ok() {
            record.fallback = Some(self.stopped.clone().unwrap_or_default());
            candidates.to_vec()
        } else {
            self.calls += 1;
            if reevaluation {
                self.reeval_calls += 1;
            }
            let t = Instant::now();
            let out = call(self.reasoner);
            self.wall_reason += t.elapsed();
            match out {
                Ok(d) => {
                    let p = d.provenance();
                    record.backend = if p.model.is_empty() {
                        p.backend.clone()
                    } else {
                        format!("{}:{}", p.backend, p.model)
                    };
                    record.template = p.template.clone();
                    record.fallback = p.fallback.clone();
                    record.corrections = p.corrections.len();
                    record.reasks = p.reasks;
                    self.tokens += p.tokens;
                    if p.fallback.is_some() {
                        self.fallbacks += 1;
                    }
                    record.probabilities =
                        d.probabilities().map(|v| v.iter().map(|x| r6(*x)).collect());
                    self.last_probs = d
                        .probabilities()
                        .map(|v| d.order().iter().cloned().zip(v.iter().copied()).collect())
                        .unwrap_or_default();
                    d.order().iter().filter(|k| candidates.contains(k)).cloned().collect()
                }
                Err(e) => {
                    self.fallbacks += 1;
                    record.fallback = Some(format!("the search's own order: {e}"));
                    candidates.to_vec()
                }
            }
        };
        let mut dedup = Vec::new();
        for a in answer.drain(..) {
            if !dedup.contains(&a) {
                dedup.push(a);
            }
        }
        if complete {
            for c in candidates {
                if !dedup.contains(c) {
                    dedup.push(c.clone());
                }
            }
        }
        record.answer = dedup.clone();
        self.push(Event::Decision { t_s, record });
        dedup
    }

    fn label_of(&self, track: &str) -> String {
        self.known.iter().find(|k| k.track == track).map_or_else(String::new, |k| k.label.clone())
    }

    fn carriers_in(&self, room: usize) -> Vec<String> {
        self.known.iter().filter(|k| k.room == room).map(|k| k.track.clone()).collect()
    }

    /// The parts of a carrier that can hold things, as perception reports them.
    fn features_of(&self, track: &str) -> Vec<Feature> {
        self.world.carriers.iter().find(|c| c.track == track).map_or_else(Vec::new, |c| {
            let mut f = c.features.clone();
            f.sort();
            f.dedup();
            f
        })
    }

    /// The model of a tracked carrier, from its reported box.
    fn carrier_model(&self, track: &str) -> Option<CarrierModel> {
        self.world.carrier_model(track)
    }

    /// Rebuilds the sensed world when perception tracks carriers it did not before.
    /// Rebuilds the sensed world when perception's carriers changed (a new track, a lost one, a
    /// box re-estimated).
    /// The cells the base drove through since are navigable too (so a pose the search drove
    /// into is never a trap it cannot plan out of: val house 0, a gap between chairs).
    fn refresh_world(&mut self) {
        let now = self.robot.carriers();
        let n = self.robot.trail().len();
        if now != self.world.carriers {
            let (map, trail) = (self.robot.map(), self.robot.trail());
            self.world = SensedWorld::new(map, now, &self.robot.spec().base, trail);
        } else if n > self.world_trail {
            self.world.extend_trail(&self.robot.trail()[self.world_trail..]);
        }
        self.world_trail = n;
    }

    /// Records that perception no longer tracks a carrier the search meant to search.
    fn untracked(&mut self, track: &str, feature: &str) {
        let t_s = self.now();
        self.push(Event::Skip {
            t_s,
            carrier: track.to_owned(),
            feature: feature.to_owned(),
            reason: format!("carrier {track} is not tracked by perception (any more)"),
        });
    }

    /// Navigation distances on the robot's map (M_S) from its current base to every cell (from
    /// the house's memo where there is one: the same field).
    fn field_here(&self) -> Arc<Vec<f64>> {
        let (g, nav, here) = (&self.world.geometry, &self.world.navigable, self.robot.pose());
        match self.planner.cache() {
            Some(c) => c.field_from(g, nav, here.position()),
            None => Arc::new(godhs_robot::field_from(g, nav, here.position())),
        }
    }

    fn field_at(&self, field: &[f64], p: [f64; 2]) -> f64 {
        let g = &self.world.geometry;
        g.index(g.cell_of(Point2::new(p[0], p[1]))).map_or(f64::INFINITY, |k| field[k])
    }

    /// Distance to a carrier: to its approach pose, else (none) infinite.
    fn carrier_distance(&mut self, field: &[f64], track: &str) -> f64 {
        self.approach(track).map_or(f64::INFINITY, |p| self.field_at(field, [p.x, p.y]))
    }

    /// The approach pose of a carrier (cached).
    fn approach(&mut self, track: &str) -> Option<Pose2> {
        if let Some(p) = self.approaches.get(track) {
            return *p;
        }
        let p = self.carrier_model(track).and_then(|m| self.world.approach_pose(&m));
        self.approaches.insert(track.to_owned(), p);
        p
    }

    /// Focus-scans the tracks not yet scanned, each time the nearest to where the robot stands
    /// (the classifier's order zigzagged across the room).
    fn scan_nearest_first(&mut self, tracks: &[String]) {
        let mut left: Vec<String> =
            tracks.iter().filter(|t| !self.scans.contains_key(*t)).cloned().collect();
        while let Some(t) = self.nearest_first(&left).into_iter().next() {
            left.retain(|x| *x != t);
            self.scan(&t);
        }
    }

    /// Navigation distance in `field` to a room's entry (infinite for an unknown room).
    fn room_distance(&self, field: &[f64], room: usize) -> f64 {
        self.seg.rooms.get(room).map_or(f64::INFINITY, |r| self.field_at(field, r.entry))
    }

    /// Sorts tracks nearest first (ties by track).
    fn nearest_first(&mut self, tracks: &[String]) -> Vec<String> {
        let field = self.field_here();
        let mut v: Vec<(f64, String)> =
            tracks.iter().map(|t| (self.carrier_distance(&field, t), t.clone())).collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        v.into_iter().map(|(_, t)| t).collect()
    }

    /// Whether the base may drive: the arm is home. A look that failed brings the arm home
    /// itself, straight or back the way it came ([`godhs_plan::execute`]); an arm it could not
    /// bring home stops the search as a robot fault with the base where it stands: it never
    /// drives with the arm out, nor is the arm sent on a motion no guard has checked.
    fn arm_home_to_drive(&mut self) -> bool {
        if self.robot.joints() == godhs_robot::HOME_JOINTS {
            return true;
        }
        let why = "the arm is out and could not be brought home; the base stays put".to_owned();
        self.stopped = Some(format!("robot fault: {why}"));
        self.faulted = Some(why);
        false
    }

    fn enter_room(&mut self, room: usize) {
        let Some(at) = self.seg.rooms.get(room).map(|r| r.entry) else { return };
        if !self.arm_home_to_drive() {
            return;
        }
        let entry = Pose2::new(at[0], at[1], self.robot.pose().yaw_rad);
        let t_s = self.now();
        self.push(Event::EnterRoom {
            t_s,
            room: room.to_string(),
            room_type: self.room_types.get(room).cloned().unwrap_or_default(),
        });
        if let Err(e) = self.robot.navigate_to(entry) {
            let t_s = self.now();
            self.push(Event::Skip {
                t_s,
                carrier: String::new(),
                feature: String::new(),
                reason: format!("cannot enter room {room}: {e}"),
            });
        }
    }

    /// Drives to another approach pose of a carrier where the first could not be driven to (a
    /// pocket of the sensed map the base cannot get out of or into, a cell the robot's own map
    /// has blocked): up to [`APPROACH_TRIES`] more, each the nearest to the carrier's front of
    /// the cells within 1.5 m of its box that the sensed map reaches from where the robot
    /// stands and that lie [`APPROACH_APART_M`] from every pose that failed. The pose driven to
    /// becomes the carrier's approach pose. `Err(n)`: none could be driven to, `n` tried.
    fn approach_elsewhere(
        &mut self,
        track: &str,
        model: &CarrierModel,
        first: Pose2,
    ) -> Result<(), usize> {
        let mut failed: Vec<Point2> = vec![first.position()];
        // A drive that failed left the base where it stood: one field serves every try.
        let field = self.field_here();
        for _ in 0..APPROACH_TRIES {
            let next = {
                let allowed = |c: Point2| {
                    self.field_at(&field, [c.x, c.y]).is_finite()
                        && failed.iter().all(|f| f.distance(c) >= APPROACH_APART_M)
                };
                self.world.approach_pose_where(model, &allowed)
            };
            let Some(p) = next else { break };
            match self.robot.navigate_to(p) {
                Ok(_) => {
                    self.approaches.insert(track.to_owned(), Some(p));
                    return Ok(());
                }
                Err(NavError::Unreachable { .. } | NavError::GoalBlocked { .. }) => {
                    failed.push(p.position());
                }
                Err(_) => break,
            }
        }
        Err(failed.len() - 1)
    }

    /// Goes to a carrier and focus-scans it, once.
    fn scan(&mut self, track: &str) -> bool {
        if let Some(obs) = self.scans.get(track) {
            return obs.is_some();
        }
        self.refresh_world();
        let Some(model) = self.carrier_model(track) else {
            self.untracked(track, "");
            self.scans.insert(track.to_owned(), None);
            return false;
        };
        if !self.arm_home_to_drive() {
            return false;
        }
        let result = match self.world.approach_pose(&model) {
            None => Err("no free floor within 1.5 m of it".to_owned()),
            Some(p) => match self.robot.navigate_to(p) {
                Ok(_) => Ok(()),
                Err(e @ (NavError::Unreachable { .. } | NavError::GoalBlocked { .. })) => {
                    self.approach_elsewhere(track, &model, p).map_err(|n| match n {
                        0 => format!(
                            "{e}; no other free cell within 1.5 m of it is reachable on the \
                             sensed map"
                        ),
                        n => format!("{e}; {n} other approach poses failed too"),
                    })
                }
                Err(e) => Err(e.to_string()),
            },
        };
        if let Err(reason) = result {
            let t_s = self.now();
            self.push(Event::Skip {
                t_s,
                carrier: track.to_owned(),
                feature: String::new(),
                reason,
            });
            self.scans.insert(track.to_owned(), None);
            return false;
        }
        let views = self.world.scan_viewpoints(&model);
        match self.robot.focused_scan(track, &views) {
            Ok(obs) => {
                let t_s = self.now();
                self.push(Event::Scan {
                    t_s,
                    carrier: track.to_owned(),
                    label: self.label_of(track),
                    points: obs.points.len(),
                });
                self.scans.insert(track.to_owned(), Some(obs));
                true
            }
            Err(e) => {
                let t_s = self.now();
                self.push(Event::Skip {
                    t_s,
                    carrier: track.to_owned(),
                    feature: String::new(),
                    reason: e.to_string(),
                });
                self.scans.insert(track.to_owned(), None);
                false
            }
        }
    }

    /// Looks at one search unit. Returns whether the search should stop (found or budget).
    fn look(&mut self, track: &str, feature: Feature) -> bool {
        if self.searched_units.contains(&(track.to_owned(), feature)) {
            return self.done();
        }
        self.look_unit(track, feature, false)
    }

    /// Looks at a unit searched before again (see [`Engine::look_again_pass`]); whether to stop.
    fn look_again(&mut self, track: &str, feature: Feature) -> bool {
        if !self.searched_units.contains(&(track.to_owned(), feature)) {
            return self.look(track, feature);
        }
        self.look_unit(track, feature, true)
    }

    /// Whether candidate finds need a second view ([`crate::Confirm`]).
    fn confirming(&self) -> bool {
        match self.cfg.confirm_finds {
            crate::Confirm::Always => true,
            crate::Confirm::Never => false,
            crate::Confirm::Auto => !self.robot.spec().detector.is_perfect(),
        }
    }

    /// The probability, by the detector model, that the looks at a unit so far all missed a
    /// target standing there (1 for a unit not looked at).
    fn unit_miss_of(&self, track: &str, feature: Feature) -> f64 {
        self.unit_miss.get(&(track.to_owned(), feature)).copied().unwrap_or(1.0)
    }

    fn look_unit(&mut self, track: &str, feature: Feature, again: bool) -> bool {
        if !self.budget_ok() {
            return true;
        }
        if again {
            self.relooks += 1;
            let t_s = self.now();
            let miss = r6(self.unit_miss_of(track, feature));
            self.push(Event::LookAgain {
                t_s,
                carrier: track.to_owned(),
                feature: feature.to_string(),
                miss,
            });
        } else {
            self.searched_units.insert((track.to_owned(), feature));
            self.search_order.push((track.to_owned(), feature));
        }
        self.refresh_world();
        let Some(model) = self.carrier_model(track) else {
            self.untracked(track, &feature.to_string());
            return false;
        };
        if !self.scan(track) {
            return self.done();
        }
        let Some(Some(obs)) = self.scans.get(track).cloned() else { return false };
        let unit = (track.to_owned(), feature);
        // A look again takes the views of the unit's last look (the miss it was judged by).
        let planned = match self.plans.get(&unit).filter(|_| again) {
            Some(p) => Ok((**p).clone()),
            None => {
                let shape = self.world.own_shape(&model, feature);
                let t = Instant::now();
                let obstacles =
                    self.planner.arm_obstacles(self.world.world(), &model, &shape, feature);
                let world = self.world.world();
                let planned = self.planner.plan_among_timed(
                    world,
                    &model,
                    shape,
                    &obstacles,
                    &obs,
                    feature,
                    self.robot.pose(),
                    &mut self.plan_times,
                );
                let ordering = Instant::now();
                let planned = planned.map(|m| {
                    let stops = m.ordered(EeOrder::Shortest, ChOrder::Shortest);
                    (obstacles, m, stops)
                });
                self.plan_times.ordering += ordering.elapsed();
                self.wall_plan += t.elapsed();
                // Kept for looking again only where looks can miss.
                if let (Ok(p), false) = (&planned, self.robot.spec().detector.is_perfect()) {
                    self.plans.insert(unit.clone(), Arc::new(p.clone()));
                }
                planned
            }
        };
        let (obstacles, map, stops) = match planned {
            Ok(p) => p,
            Err(e) => {
                let t_s = self.now();
                self.push(Event::Skip {
                    t_s,
                    carrier: track.to_owned(),
                    feature: feature.to_string(),
                    reason: e.to_string(),
                });
                return false;
            }
        };
        let t_s = self.now();
        self.push(Event::Plan {
            t_s,
            carrier: track.to_owned(),
            feature: feature.to_string(),
            stops: stops.len(),
            views: map.view_count(),
            coverage: r6(map.coverage),
        });
        let pending: Vec<(usize, Target)> = (0..self.goals.len())
            .filter(|&g| self.finds[g].is_none())
            .map(|g| (g, self.goals[g].clone()))
            .collect();
        let current = self.goal;
        let confirm = self.confirming();
        let radius = confirm_radius_m(&self.robot.spec().detector);
        let mut seen: Vec<ViewSeen> = Vec::new();
        let mut discovered: Vec<(String, String, [f64; 3])> = Vec::new();
        let mut look_ends: Vec<f64> = Vec::new();
        let mut dropped = 0usize;
        // Detections of a pending goal not yet seen again: (goal, label, position, view, pass);
        // first those of the unit's earlier looks (their view is no view of this look).
        let mut candidates: Vec<Candidate> = self
            .sightings
            .get(&unit)
            .into_iter()
            .flatten()
            .filter(|c| self.finds.get(c.0).is_some_and(|f| f.is_none()))
            .cloned()
            .collect();
        let earlier = candidates.len();
        let mut votes = std::mem::take(&mut self.votes);
        let goals = self.goals.clone();
        let confusion = vote::Confusion {
            probability: self.robot.spec().detector.confusion_probability,
            similar: &godhs_reason::similar_labels,
        };
        let hidden = crate::plus::hidden_share(feature);
        let detector = self.robot.spec().detector;
        let mut confirmed: BTreeSet<usize> = BTreeSet::new();
        let looking = Instant::now();
        let mut result = None;
        // The stops taken: the unit's, then any aimed confirming views (the views' `(stop, view)`
        // indices are into this).
        let mut all_stops: Vec<Stop> = stops;
        let planned_stops = all_stops.len();
        let mut aim_failures: Vec<String> = Vec::new();
        // A second pass only to see an unconfirmed detection again: a view aimed at it, else
        // the unit's views again.
        for pass in 0..2 {
            let mut from = 0;
            if pass == 1 {
                let open = candidates[earlier..].iter().any(|c| !confirmed.contains(&c.0));
                if !confirm || !open || !self.budget_ok() {
                    break;
                }
                if self.cfg.confirm_view == crate::ConfirmView::Aimed {
                    let aimed = self.aimed_views(
                        &model,
                        feature,
                        &obstacles,
                        &candidates[earlier..],
                        &confirmed,
                        &all_stops,
                        &mut aim_failures,
                    );
                    if !aimed.is_empty() {
                        from = all_stops.len();
                        all_stops.extend(aimed);
                    }
                }
            }
            let run_stops: &[Stop] =
                if from > 0 { &all_stops[from..] } else { &all_stops[..planned_stops] };
            let memo = self.planner.cache().map(|c| (&**c, c.obstacles_id(&obstacles)));
            let guard = self.cfg.plan.arm_collisions.then_some(ArmGuard {
                model: self.planner.collision_model(),
                chain: self.planner.chain(),
                solids: &obstacles,
                memo,
            });
            let run =
                execute(&mut *self.robot, &model, feature, run_stops, guard, |all, t_end, at| {
                    let at = (at.0 + from, at.1);
                    look_ends.push(t_end);
                    // A detection with non-finite numbers says nothing: dropped and counted.
                    let dets: Vec<&godhs_robot::Detection> = all
                        .iter()
                        .filter(|d| {
                            let ok = d.position.iter().all(|v| v.is_finite())
                                && d.distance_m.is_finite()
                                && d.distance_m >= 0.0;
                            dropped += usize::from(!ok);
                            ok
                        })
                        .collect();
                    // Every item report votes on what its spot shows (where finds are confirmed).
                    votes.next_view();
                    let eye = all_stops
                        .get(at.0)
                        .and_then(|s| s.views.get(at.1))
                        .map(|v| v.ee.position());
                    for d in dets.iter().filter(|d| confirm && d.kind == DetectionKind::Item) {
                        // The detector model's miss of this view for an item where it reported one.
                        let miss = eye.map_or(0.5, |e| {
                            let incidence = godhs_robot::incidence_to_horizontal(e, d.position);
                            detector.miss(dist3(e, d.position), incidence, hidden)
                        });
                        votes.push(&d.label, d.position, miss);
                    }
                    // Every pending goal's first match in the view.
                    let hits: Vec<(usize, Sighting)> = pending
                        .iter()
                        .filter_map(|(g, goal)| {
                            dets.iter()
                                .find(|d| d.kind == DetectionKind::Item && goal.matches(&d.label))
                                .map(|d| (*g, (d.label.clone(), d.position)))
                        })
                        .collect();
                    for d in dets.iter().filter(|d| d.kind == DetectionKind::Carrier) {
                        if let Some(t) = &d.track {
                            discovered.push((t.clone(), d.label.clone(), d.position));
                        }
                    }
                    // A candidate find: at once without confirmation; with it, when a detection
                    // from another view of the unit, or from any view of the second pass (the
                    // arm has moved away and back: a new image), lies within `radius` of an
                    // earlier one (or of one of the unit's last look).
                    let mut finds: Vec<(usize, Sighting)> = Vec::new();
                    for (g, (label, pos)) in &hits {
                        if !confirm {
                            finds.push((*g, (label.clone(), *pos)));
                            continue;
                        }
                        if confirmed.contains(g) {
                            continue;
                        }
                        // ... and where the target's label is the one reported most there.
                        let mid = |c: &Candidate| {
                            [
                                (c.2[0] + pos[0]) / 2.0,
                                (c.2[1] + pos[1]) / 2.0,
                                (c.2[2] + pos[2]) / 2.0,
                            ]
                        };
                        let again = candidates.iter().find(|c| {
                            c.0 == *g
                                && dist3(c.2, *pos) <= radius
                                && (c.3 != at || c.4 < pass)
                                && votes.leads(&goals[*g], mid(c), radius, true, &confusion)
                        });
                        match again {
                            Some(c) => {
                                confirmed.insert(*g);
                                finds.push((*g, (label.clone(), mid(c))));
                            }
                            None => candidates.push((*g, label.clone(), *pos, at, pass)),
                        }
                    }
                    // The views stop at the current goal's find only when no other goal is pending:
                    // a unit left half-viewed would never be looked at again for the others.
                    let found = pending.len() == 1 && finds.iter().any(|(g, _)| *g == current);
                    seen.push((at, dets.len(), hits, finds, pass));
                    found
                });
            let stop = !matches!(&run, Ok(r) if !r.stopped_early);
            result = Some(run);
            if stop {
                break;
            }
        }
        self.wall_looking += looking.elapsed();
        let stops = all_stops;
        let cams: Vec<Vec<([f64; 3], [f64; 3])>> = stops
            .iter()
            .map(|s| {
                let b = [s.base.x, s.base.y, s.base.yaw_rad];
                s.views.iter().map(|v| (v.ee.position(), b)).collect()
            })
            .collect();
        self.add_discovered(discovered);
        for reason in aim_failures {
            let t_s = self.now();
            self.push(Event::Skip {
                t_s,
                carrier: track.to_owned(),
                feature: feature.to_string(),
                reason,
            });
        }
        if dropped > 0 {
            let t_s = self.now();
            self.push(Event::Skip {
                t_s,
                carrier: track.to_owned(),
                feature: feature.to_string(),
                reason: format!("{dropped} detections with non-finite values were dropped"),
            });
        }
        // How likely the views taken were to miss a target standing in the unit (the detector
        // model's part, with the share of a target expected hidden from a view of the feature
        // kind; the planned views' gaps are the belief's `miss_probability`).
        let spot = feature_point(&model, feature);
        let (mut weighted, mut covers) = (0.0, 0usize);
        for ((si, vi), ..) in &seen {
            let Some(v) = stops.get(*si).and_then(|s| s.views.get(*vi)) else { continue };
            let eye = v.ee.position();
            let d = dist3(eye, spot);
            let incidence = godhs_robot::incidence_to_horizontal(eye, spot);
            let m = detector.miss(d, incidence, hidden);
            weighted += m * v.covers as f64;
            covers += v.covers;
        }
        // A look whose views all failed says nothing (its unit keeps its earlier figure).
        if covers > 0 {
            let mean = weighted / covers as f64;
            let times = (covers as f64 / map.covered.max(1) as f64).max(1.0);
            let look_miss = mean.powf(times);
            self.last_look_miss = look_miss;
            *self.unit_miss.entry((track.to_owned(), feature)).or_insert(1.0) *= look_miss;
            *self.unit_looks.entry((track.to_owned(), feature)).or_insert(0) += 1;
        } else {
            self.last_look_miss = 1.0;
        }
        // The robot's clock at the end of each look.
        let reasoning = self.calls as f64 * self.cfg.reasoning_s_per_call;
        let look_times: Vec<f64> = look_ends.iter().map(|t| r6(t - self.t0 + reasoning)).collect();
        let now = self.now();
        let several = self.goals.len() > 1;
        for (k, ((si, vi), n, hits, finds, pass)) in seen.iter().enumerate() {
            let (cam, base) =
                cams.get(*si).and_then(|v| v.get(*vi)).copied().unwrap_or(([0.0; 3], [0.0; 3]));
            if let Some(last) = self.last_cam {
                self.ee_path += dist3(last, cam);
            }
            self.last_cam = Some(cam);
            self.views += 1;
            self.confirm_views += usize::from(*pass > 0);
            let t_s = look_times.get(k).copied().unwrap_or(now);
            self.push(Event::View {
                t_s,
                carrier: track.to_owned(),
                feature: feature.to_string(),
                camera: [r6(cam[0]), r6(cam[1]), r6(cam[2])],
                base: [r6(base[0]), r6(base[1]), r6(base[2])],
                detections: *n,
                target_seen: hits.iter().any(|(g, _)| *g == current),
            });
            for (g, (label, pos)) in finds {
                if self.finds[*g].is_some() || !self.verified(*g, label) {
                    continue;
                }
                // A verified find is made when its verification is (after the feature's views).
                let t_s = if self.cfg.verify_finds { self.now() } else { t_s };
                self.push(Event::Found {
                    t_s,
                    label: label.clone(),
                    position: [r6(pos[0]), r6(pos[1]), r6(pos[2])],
                    carrier: track.to_owned(),
                    feature: feature.to_string(),
                    target: several.then(|| self.goals[*g].concept.clone()),
                });
                self.finds[*g] = Some((label.clone(), *pos, track.to_owned(), feature));
                self.found_at[*g] = Some((t_s, self.searched_units.len()));
            }
            // One goal: the views stopped at its find. Several: every view is accounted first.
            if pending.len() == 1 {
                if let Some(f) = self.finds[current].clone() {
                    self.found = Some(f);
                    return true;
                }
            }
        }
        // Detections never seen again: said, and the search goes on (the unit is looked at
        // again first: it showed something).
        let mut said: BTreeSet<usize> = BTreeSet::new();
        let mut outvoted_said: BTreeSet<usize> = BTreeSet::new();
        self.unconfirmed.remove(&unit);
        // A sighting another label outvotes at its spot is taken for a confusion: not kept.
        let outvoted = |c: &Candidate| !votes.leads(&goals[c.0], c.2, radius, false, &confusion);
        let kept: Vec<Candidate> = candidates[earlier..]
            .iter()
            .filter(|c| !confirmed.contains(&c.0) && self.finds[c.0].is_none() && !outvoted(c))
            .map(|c| (c.0, c.1.clone(), c.2, EARLIER_LOOK, 0))
            .collect();
        if kept.is_empty() {
            self.sightings.remove(&unit);
        } else {
            self.sightings.insert(unit.clone(), kept);
        }
        for c in &candidates[earlier..] {
            let (g, label, pos) = (&c.0, &c.1, &c.2);
            if confirmed.contains(g) || self.finds[*g].is_some() {
                continue;
            }
            if outvoted(c) {
                if !outvoted_said.insert(*g) {
                    continue;
                }
                self.push(Event::Skip {
                    t_s: now,
                    carrier: track.to_owned(),
                    feature: feature.to_string(),
                    reason: format!(
                        "a report of {label} at ({:.2}, {:.2}, {:.2}) taken for a confusion: another label was reported more often there",
                        pos[0], pos[1], pos[2]
                    ),
                });
                continue;
            }
            if !said.insert(*g) {
                continue;
            }
            if *g == current {
                self.unconfirmed.insert(unit.clone());
            }
            self.push(Event::Unconfirmed {
                t_s: now,
                target: self.goals[*g].concept.clone(),
                label: label.clone(),
                position: [r6(pos[0]), r6(pos[1]), r6(pos[2])],
                carrier: track.to_owned(),
                feature: feature.to_string(),
            });
        }
        self.votes = votes;
        if let Some(f) = self.finds[current].clone() {
            self.found = Some(f);
        }
        if let Some(Ok(run)) = &result {
            if run.views_dropped > 0 {
                self.push(Event::Skip {
                    t_s: now,
                    carrier: track.to_owned(),
                    feature: feature.to_string(),
                    reason: format!(
                        "{} of the planned views left out: no arm motion there kept the collision margin",
                        run.views_dropped
                    ),
                });
            }
        }
        if let Some(Err(e)) = result {
            self.push(Event::Skip {
                t_s: now,
                carrier: track.to_owned(),
                feature: feature.to_string(),
                reason: e.to_string(),
            });
        }
        self.done()
    }

    /// Aimed confirming views ([`godhs_plan::Planner::aimed_view`]) from where the robot
    /// stands: one for each goal's first detection of this look not seen again, aimed at it
    /// from a pose other than the view's that made it. Where one cannot be planned, why is
    /// added to `failures` (when none can, the unit's views are taken again).
    #[allow(clippy::too_many_arguments)]
    fn aimed_views(
        &mut self,
        model: &CarrierModel,
        feature: Feature,
        obstacles: &[godhs_robot::Solid],
        open: &[Candidate],
        confirmed: &BTreeSet<usize>,
        stops: &[Stop],
        failures: &mut Vec<String>,
    ) -> Vec<Stop> {
        let t = Instant::now();
        let detector = self.robot.spec().detector;
        let mut goals: BTreeSet<usize> = BTreeSet::new();
        let mut out = Vec::new();
        for (g, _, point, (si, vi), _) in open {
            if confirmed.contains(g) || !goals.insert(*g) {
                continue;
            }
            let Some(view) = stops.get(*si).and_then(|s| s.views.get(*vi)) else { continue };
            let aim = godhs_plan::Aim { point: *point, reported_from: view.ee.position() };
            let shape = self.world.own_shape(model, feature);
            let start = self.robot.pose();
            match self.planner.aimed_view(
                self.world.world(),
                model,
                shape,
                obstacles,
                feature,
                aim,
                &detector,
                start,
            ) {
                Ok(stop) => out.push(stop),
                Err(e) => failures.push(format!("no aimed confirming view: {e}")),
            }
        }
        self.wall_plan += t.elapsed();
        out
    }

    /// Whether a candidate find of goal `g` labelled `label` stands: without
    /// [`SearchConfig::verify_finds`] it does; with it, the reasoner's VerifyFind says (a failed
    /// call confirms: the label matched the target's, and a search must not stall on a
    /// faulty reasoner). Recorded as a `verify` event.
    fn verified(&mut self, g: usize, label: &str) -> bool {
        if !self.cfg.verify_finds {
            return true;
        }
        let goal = self.goals[g].clone();
        let concept = goal.concept.clone();
        let options = ["yes".to_owned(), "no".to_owned()];
        let answer = self
            .ask("verify_find", label, &options, true, false, |r| r.verify_target(&goal, label));
        let accepted = answer.first().is_none_or(|a| a == "yes");
        let t_s = self.now();
        self.push(Event::Verify { t_s, target: concept, label: label.to_owned(), accepted });
        accepted
    }

    /// Carriers first detected during inspection views join the known list.
    fn add_discovered(&mut self, found: Vec<(String, String, [f64; 3])>) {
        self.refresh_world();
        for (track, label, p) in found {
            if self.known.iter().any(|k| k.track == track) {
                continue;
            }
            self.known.push(Known { room: room_of(&self.seg, [p[0], p[1]]), track, label });
        }
    }

    /// Looks at every listed feature of a carrier in order; whether to stop.
    fn look_all(&mut self, track: &str, features: &[Feature]) -> bool {
        for f in features {
            if self.look(track, *f) {
                return true;
            }
        }
        false
    }

    /// GODHS's looking again: after its ordered pass, each unit whose last look saw the target
    /// once and never again, then each whose looks were likely to have missed a target standing
    /// there (the detector model's probability above [`LOOK_AGAIN_MISS`]), is looked at again,
    /// in the order first searched, until none is left or each has had [`MAX_LOOKS`]. Nothing
    /// happens with a perfect detector.
    fn look_again_pass(&mut self) {
        if self.robot.spec().detector.is_perfect() {
            return;
        }
        loop {
            if self.done() {
                return;
            }
            let turns_left =
                |u: &(String, Feature)| self.unit_looks.get(u).copied().unwrap_or(0) < MAX_LOOKS;
            // A unit that showed the target once comes first; then poor looks, in search order.
            let next = self
                .search_order
                .iter()
                .find(|u| self.unconfirmed.contains(*u) && turns_left(u))
                .or_else(|| {
                    self.search_order.iter().find(|u| {
                        self.unit_miss.get(*u).is_some_and(|m| *m > LOOK_AGAIN_MISS)
                            && turns_left(u)
                    })
                });
            let Some((track, feature)) = next.cloned() else { return };
            let before = self.unit_looks.get(&(track.clone(), feature)).copied().unwrap_or(0);
            if self.look_again(&track, feature) {
                return;
            }
            // A look that took no view leaves the count: end that unit's turns.
            if self.unit_looks.get(&(track.clone(), feature)).copied().unwrap_or(0) == before {
                self.unit_looks.insert((track, feature), MAX_LOOKS);
            }
        }
    }

    /// Every unit not yet searched, nearest carrier first.
    fn exhaustive(&mut self) {
        let units: usize = self
            .known
            .iter()
            .map(|k| {
                self.features_of(&k.track)
                    .iter()
                    .filter(|f| !self.searched_units.contains(&(k.track.clone(), **f)))
                    .count()
            })
            .sum();
        if units == 0 {
            return;
        }
        let t_s = self.now();
        self.push(Event::ExhaustivePass { t_s, units });
        loop {
            if self.done() {
                return;
            }
            let left: Vec<String> = self
                .known
                .iter()
                .filter(|k| {
                    self.features_of(&k.track)
                        .iter()
                        .any(|f| !self.searched_units.contains(&(k.track.clone(), *f)))
                })
                .map(|k| k.track.clone())
                .collect();
            if left.is_empty() {
                return;
            }
            let next = self.nearest_first(&left).remove(0);
            let feats = self.features_of(&next);
            if self.look_all(&next, &feats) {
                return;
            }
        }
    }
}

/// Where a target in a carrier's feature is taken to stand when a view's miss probability is
/// judged: the middle of the feature's region (above the top, mid-height inside, just above the
/// floor under it, the box's centre for its sides).
fn feature_point(model: &CarrierModel, feature: Feature) -> [f64; 3] {
    let (x, y) = (model.pose.x, model.pose.y);
    let top = model.elevation_m + model.size_m[2];
    match feature {
        Feature::Top => [x, y, top + 0.05],
        Feature::Inside => [x, y, model.elevation_m + model.size_m[2] / 2.0],
        Feature::Bottom => [x, y, 0.05],
        Feature::Sides => [x, y, model.elevation_m + model.size_m[2] / 2.0],
    }
}

/// The route driven, thinned to points at least 0.2 m apart (the last point always kept).
fn route_points(trail: &[Point2]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    for (k, p) in trail.iter().enumerate() {
        let far = out.last().is_none_or(|q| (q[0] - p.x).hypot(q[1] - p.y) >= 0.2);
        if far || k + 1 == trail.len() {
            out.push([r6(p.x), r6(p.y)]);
        }
    }
    out
}

pub(super) fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

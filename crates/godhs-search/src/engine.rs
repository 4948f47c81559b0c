//! The search loop: Algorithm 1 and the baselines over one simulator, one reasoner, one target.
//!
//! Every strategy shares the same primitive, *looking at one search unit* (a carrier and one of
//! its features): go to the carrier and focus-scan it (once per carrier), plan the feature's views
//! with the planner (our exact orders), execute them, and after every view check the detections
//! for the target. Strategies differ only in the order of units:
//!
//! - **godhs** (Algorithm 1): InferRoom for every segmented room from the carriers seen in it;
//!   SortRooms; for each room: enter it, ClassifyCarrier on the carriers seen there, focus-scan
//!   each chosen carrier (each time the nearest not yet scanned: in the classifier's order the
//!   robot zigzagged across the room; on the 100 train houses the nearest-first tour took 16.4 s
//!   [11.9, 22.1] and 6.9 m off an episode, OSR -0.14 [-0.74, +0.37]), SortCarriers; for each carrier: ReasonFeatures among the features its
//!   structure offers; look at each chosen feature in order. *Dynamic updates* (Sec. III-A), when
//!   [`SearchConfig::dynamic`] holds: carriers first detected during inspection views join their
//!   room's list (ClassifyCarrier is asked about them); after each searched carrier whose room
//!   still has candidates, SortCarriers is asked again over the remaining and new candidates;
//!   after each searched room with two or more rooms left, SortRooms is asked again over the
//!   rooms left. These re-asks are counted as `reevaluation_calls`. SortRooms is given the
//!   rooms nearest first (navigation distance to each room's entry from where the robot is), so
//!   that rooms the reasoner ranks alike (two bedrooms, for a reasoner that knows room types)
//!   come in the order that drives less: the embedded reasoner breaks ties in input order.
//!   Asked in room-id order before (December 16), GODHS on the 100 ProcTHOR train houses
//!   searched as much (OSR per episode -0.11 [-0.35, +0.13]) in less time (-8.8 s [-15.6, -2.0])
//!   and a shorter path (-4.0 m [-6.3, -1.8]); on the val houses the time saved is not
//!   confirmed (-0.7 s [-8.7, +7.2]; OSR +0.25 [-0.06, +0.55]).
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
//! After its own order, a strategy falls through to an *exhaustive pass* over every unit not yet
//! searched, nearest carrier first ([`SearchConfig::exhaustive_fallback`]), so that a target that
//! is present and reachable is always found when no budget runs out. A failed reasoner call never
//! stops a search: the candidates' given order stands in and the fallback is counted.

use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, Instant};

use godhs_plan::exec::{execute, SensedWorld};
use godhs_plan::features::CarrierModel;
use godhs_plan::plan::{ChOrder, EeOrder, Planner};
use godhs_reason::{Decision, ReasonError, Reasoner};
use godhs_robot::camera::DetectionKind;
use godhs_robot::perception::CarrierObservation;
use godhs_robot::referee::Referee;
use godhs_robot::segment::{segment_robot, Segmentation};
use godhs_robot::Robot;
use godhs_scene::{Feature, Point2, Pose2};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::config::{SearchConfig, Strategy};
use crate::labels::matches;
use crate::metrics::{compute, Metrics, Outcome};
use crate::trace::{r6, DecisionRecord, Event};

/// What a search produced.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SearchReport {
    /// The target as given.
    pub target: String,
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

/// A target sighting: the detector's label and the position.
type Sighting = (String, [f64; 3]);

/// A carrier the searcher knows of.
#[derive(Debug, Clone)]
struct Known {
    track: String,
    label: String,
    room: usize,
}

pub(crate) struct Engine<'a> {
    pub(crate) robot: &'a mut dyn Robot,
    /// The evaluator's handle: metrics and the Oracle only.
    pub(crate) referee: &'a Referee,
    /// What the robot sensed, as the planner sees it (rebuilt when perception tracks a new
    /// carrier).
    world: SensedWorld,
    reasoner: &'a dyn Reasoner,
    planner: Planner,
    pub(crate) cfg: SearchConfig,
    pub(crate) target: String,
    pub(crate) seg: Segmentation,
    room_types: Vec<String>,
    known: Vec<Known>,
    pub(crate) trace: Vec<Event>,
    pub(crate) calls: usize,
    pub(crate) reeval_calls: usize,
    pub(crate) fallbacks: usize,
    pub(crate) tokens: u64,
    pub(crate) wall_reason: Duration,
    pub(crate) wall_plan: Duration,
    scans: BTreeMap<String, Option<CarrierObservation>>,
    pub(crate) searched_units: BTreeSet<(String, Feature)>,
    pub(crate) found: Option<(String, [f64; 3], String, Feature)>,
    pub(crate) stopped: Option<String>,
    pub(crate) t0: f64,
    pub(crate) base0: f64,
    pub(crate) log0: usize,
    pub(crate) start: Pose2,
    pub(crate) ee_path: f64,
    pub(crate) views: usize,
    last_cam: Option<[f64; 3]>,
    rng: ChaCha8Rng,
    pub(crate) explore_time_s: f64,
    pub(crate) explore_path_m: f64,
    pub(crate) explore_coverage: f64,
    deadline: Option<Instant>,
    trail0: usize,
    /// Probabilities of the last decision's answer, by key (empty when it gave none).
    last_probs: BTreeMap<String, f64>,
    /// Approach poses of carriers, once computed (the map they depend on does not change).
    approaches: BTreeMap<String, Option<Pose2>>,
}

/// Runs one search on an explored simulator (see [`crate::search`]).
pub(crate) fn run(
    robot: &mut dyn Robot,
    referee: &Referee,
    exploration: (f64, f64, f64, u64),
    reasoner: &dyn Reasoner,
    target: &str,
    cfg: &SearchConfig,
) -> Result<SearchReport, String> {
    let planner = Planner::new(&robot.spec(), cfg.plan)?;
    let seg = segment_robot(&*robot);
    let world = SensedWorld::of(&*robot);
    let known: Vec<Known> = world
        .carriers
        .iter()
        .map(|s| Known {
            room: room_of(&seg, s.position),
            track: s.track.clone(),
            label: s.label.clone(),
        })
        .collect();
    let t0 = robot.time_s();
    let base0 = robot.base_path_m();
    let log0 = robot.log().len();
    let start = robot.pose();
    let mut e = Engine {
        room_types: vec![String::new(); seg.rooms.len()],
        robot,
        referee,
        world,
        reasoner,
        planner,
        cfg: cfg.clone(),
        target: target.trim().to_owned(),
        seg,
        known,
        trace: Vec::new(),
        calls: 0,
        reeval_calls: 0,
        fallbacks: 0,
        tokens: 0,
        wall_reason: Duration::ZERO,
        wall_plan: Duration::ZERO,
        scans: BTreeMap::new(),
        searched_units: BTreeSet::new(),
        found: None,
        stopped: None,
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
        last_probs: BTreeMap::new(),
        approaches: BTreeMap::new(),
    };
    e.trail0 = e.robot.trail().len();
    e.push(Event::Start {
        t_s: 0.0,
        target: e.target.clone(),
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
    match cfg.strategy {
        Strategy::Godhs => e.godhs(),
        Strategy::Coverage => e.coverage(),
        Strategy::Random => e.random(),
        Strategy::Oracle => e.oracle(),
        Strategy::Flat => e.flat(),
        Strategy::GodhsPlus => e.godhs_plus(),
    }
    if !e.done() && cfg.exhaustive_fallback {
        e.exhaustive();
    }
    let (outcome, metrics) = compute(&e);
    let route = route_points(&e.robot.trail()[e.trail0.min(e.robot.trail().len())..]);
    e.push(Event::Route { t_s: e.now(), points: route });
    e.push(Event::End { t_s: r6(e.robot.time_s() - e.t0), outcome: outcome.name().to_owned() });
    Ok(SearchReport {
        target: e.target.clone(),
        strategy: cfg.strategy,
        reasoner: reasoner.name().to_owned(),
        outcome,
        metrics,
        trace: e.trace,
    })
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
        if self.now() > self.cfg.max_time_s {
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
    fn refresh_world(&mut self) {
        let now = self.robot.carriers();
        if now != self.world.carriers {
            self.world = SensedWorld::new(self.robot.map(), now, &self.robot.spec().base);
        }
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

    /// Navigation distances on the robot's map (M_S) from its current base to every cell.
    fn field_here(&self) -> Vec<f64> {
        godhs_robot::sensed::field_from(
            &self.world.geometry,
            &self.world.navigable,
            self.robot.pose().position(),
        )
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

    fn enter_room(&mut self, room: usize) {
        let Some(r) = self.seg.rooms.get(room) else { return };
        let entry = Pose2::new(r.entry[0], r.entry[1], self.robot.pose().yaw_rad);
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
        let result = match self.world.approach_pose(&model) {
            None => Err("no free floor within 1.5 m of it".to_owned()),
            Some(p) => self.robot.navigate_to(p).map(|_| ()).map_err(|e| e.to_string()),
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
        if !self.budget_ok() {
            return true;
        }
        self.searched_units.insert((track.to_owned(), feature));
        self.refresh_world();
        let Some(model) = self.carrier_model(track) else {
            self.untracked(track, &feature.to_string());
            return false;
        };
        if !self.scan(track) {
            return self.done();
        }
        let Some(Some(obs)) = self.scans.get(track).cloned() else { return false };
        let shape = self.world.own_shape(&model, feature);
        let t = Instant::now();
        let planned =
            self.planner.plan(self.world.world(), &model, shape, &obs, feature, self.robot.pose());
        let planned = planned.map(|m| {
            let stops = m.ordered(EeOrder::Shortest, ChOrder::Shortest);
            (m, stops)
        });
        self.wall_plan += t.elapsed();
        let (map, stops) = match planned {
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
        let cams: Vec<([f64; 3], [f64; 3])> = stops
            .iter()
            .flat_map(|s| {
                let b = [s.base.x, s.base.y, s.base.yaw_rad];
                s.views.iter().map(move |v| (v.ee.position(), b))
            })
            .collect();
        let target = self.target.clone();
        let mut seen: Vec<(usize, Option<Sighting>)> = Vec::new();
        let mut discovered: Vec<(String, String, [f64; 3])> = Vec::new();
        let mut look_ends: Vec<f64> = Vec::new();
        let mut dropped = 0usize;
        let result = execute(&mut *self.robot, &model, feature, &stops, |all, t_end| {
            look_ends.push(t_end);
            // A detection with non-finite numbers says nothing: dropped and counted.
            let dets: Vec<&godhs_robot::camera::Detection> = all
                .iter()
                .filter(|d| {
                    let ok = d.position.iter().all(|v| v.is_finite())
                        && d.distance_m.is_finite()
                        && d.distance_m >= 0.0;
                    dropped += usize::from(!ok);
                    ok
                })
                .collect();
            let hit = dets
                .iter()
                .find(|d| d.kind == DetectionKind::Item && matches(&target, &d.label))
                .map(|d| (d.label.clone(), d.position));
            for d in dets.iter().filter(|d| d.kind == DetectionKind::Carrier) {
                if let Some(t) = &d.track {
                    discovered.push((t.clone(), d.label.clone(), d.position));
                }
            }
            let found = hit.is_some();
            seen.push((dets.len(), hit));
            found
        });
        self.add_discovered(discovered);
        if dropped > 0 {
            let t_s = self.now();
            self.push(Event::Skip {
                t_s,
                carrier: track.to_owned(),
                feature: feature.to_string(),
                reason: format!("{dropped} detections with non-finite values were dropped"),
            });
        }
        // The robot's clock at the end of each look.
        let reasoning = self.calls as f64 * self.cfg.reasoning_s_per_call;
        let look_times: Vec<f64> = look_ends.iter().map(|t| r6(t - self.t0 + reasoning)).collect();
        let now = self.now();
        for (k, (n, hit)) in seen.iter().enumerate() {
            let (cam, base) = cams.get(k).copied().unwrap_or(([0.0; 3], [0.0; 3]));
            if let Some(last) = self.last_cam {
                self.ee_path += dist3(last, cam);
            }
            self.last_cam = Some(cam);
            self.views += 1;
            let t_s = look_times.get(k).copied().unwrap_or(now);
            self.push(Event::View {
                t_s,
                carrier: track.to_owned(),
                feature: feature.to_string(),
                camera: [r6(cam[0]), r6(cam[1]), r6(cam[2])],
                base: [r6(base[0]), r6(base[1]), r6(base[2])],
                detections: *n,
                target_seen: hit.is_some(),
            });
            if let Some((label, pos)) = hit {
                self.push(Event::Found {
                    t_s,
                    label: label.clone(),
                    position: [r6(pos[0]), r6(pos[1]), r6(pos[2])],
                    carrier: track.to_owned(),
                    feature: feature.to_string(),
                });
                self.found = Some((label.clone(), *pos, track.to_owned(), feature));
                return true;
            }
        }
        if let Err(e) = result {
            self.push(Event::Skip {
                t_s: now,
                carrier: track.to_owned(),
                feature: feature.to_string(),
                reason: e.to_string(),
            });
        }
        self.done()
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

    fn feature_names(features: &[Feature]) -> Vec<String> {
        features.iter().map(|f| f.to_string()).collect()
    }

    /// ReasonFeatures for a carrier (only the features its structure offers).
    fn reasoned_features(&mut self, track: &str) -> Vec<Feature> {
        let feats = self.features_of(track);
        if feats.len() <= 1 {
            return feats;
        }
        let answer = self.ask_features(track, &feats);
        let chosen: Vec<Feature> = answer.iter().filter_map(|n| Feature::parse(n)).collect();
        if chosen.is_empty() {
            feats
        } else {
            chosen
        }
    }

    /// Asks ReasonFeatures about a carrier's features; the answer's feature names.
    fn ask_features(&mut self, track: &str, feats: &[Feature]) -> Vec<String> {
        let label = self.label_of(track);
        let names = Self::feature_names(feats);
        let target = self.target.clone();
        self.ask("reason_features", track, &names, false, false, |r| {
            r.reason_features(&target, &label, feats)
        })
    }

    fn godhs(&mut self) {
        self.infer_rooms();
        self.godhs_rooms();
    }

    /// InferRoom for every room with objects.
    fn infer_rooms(&mut self) {
        let types: Vec<String> = self.cfg.room_types.clone();
        for r in 0..self.seg.rooms.len() {
            let labels: Vec<String> =
                self.seg.rooms[r].objects.iter().map(|o| o.label.clone()).collect();
            if labels.is_empty() {
                self.room_types[r] = "unknown".into();
                continue;
            }
            let about = format!("room {r}: {}", labels.join(", "));
            let answer = self.ask("infer_room", &about, &types, false, false, |rs| {
                let o: Vec<&str> = labels.iter().map(String::as_str).collect();
                let t: Vec<&str> = types.iter().map(String::as_str).collect();
                rs.infer_room(&o, &t)
            });
            self.room_types[r] = answer.first().cloned().unwrap_or_else(|| "unknown".into());
        }
    }

    fn godhs_rooms(&mut self) {
        let all_rooms: Vec<String> = (0..self.seg.rooms.len()).map(|r| r.to_string()).collect();
        let mut remaining = self.sort_rooms(&all_rooms, false);
        // The prior of each room (SortRooms over all of them), for the leftover rule.
        let p_room: BTreeMap<usize, f64> = remaining
            .iter()
            .zip(self.answer_probs(&remaining))
            .filter_map(|(k, p)| k.parse::<usize>().ok().map(|r| (r, p)))
            .collect();
        let mut visited: Vec<usize> = Vec::new();
        while let Some(room_key) = (!remaining.is_empty()).then(|| remaining.remove(0)) {
            if self.done() {
                return;
            }
            let Ok(room) = room_key.parse::<usize>() else { continue };
            visited.push(room);
            if self.search_room(room) {
                return;
            }
            if self.cfg.dynamic && self.cfg.leftovers {
                let next = remaining.first().and_then(|k| k.parse::<usize>().ok());
                if self.search_leftovers(room, next, &p_room) {
                    return;
                }
            }
            if self.cfg.dynamic && remaining.len() >= 2 {
                remaining = self.sort_rooms(&remaining, true);
            }
        }
        if self.cfg.dynamic {
            self.second_pass(&visited);
        }
    }

    /// Dynamic update at the end of the rooms (Sec. III-A): the carriers ClassifyCarrier left
    /// out and the features ReasonFeatures left out, room by room in the order the rooms were
    /// searched, ranked again by SortCarriers and ReasonFeatures (counted as re-evaluations),
    /// before the exhaustive pass.
    fn second_pass(&mut self, rooms: &[usize]) {
        for &room in rooms {
            if self.done() {
                return;
            }
            let left: Vec<String> = self
                .carriers_in(room)
                .into_iter()
                .filter(|t| {
                    self.features_of(t)
                        .iter()
                        .any(|f| !self.searched_units.contains(&(t.clone(), *f)))
                })
                .collect();
            if left.is_empty() {
                continue;
            }
            let room_type = self.room_types.get(room).cloned().unwrap_or_default();
            self.enter_room(room);
            let order = self.sort_carriers(&room_type, &left, true);
            for track in order {
                let mut feats = self.reasoned_features(&track);
                for f in self.features_of(&track) {
                    if !feats.contains(&f) {
                        feats.push(f);
                    }
                }
                if self.look_all(&track, &feats) {
                    return;
                }
            }
        }
    }

    fn sort_rooms(&mut self, keys: &[String], reevaluation: bool) -> Vec<String> {
        // Rooms go to the reasoner nearest first (navigation distance to their entry), so that
        // rooms it cannot tell apart (two bedrooms) are taken in the order that drives less.
        let field = self.field_here();
        let mut by_distance: Vec<(f64, &String)> = keys
            .iter()
            .map(|k| {
                let d = k.parse().map_or(f64::INFINITY, |r| self.room_distance(&field, r));
                (d, k)
            })
            .collect();
        // A stable sort: equally far rooms keep the caller's order.
        by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
        let keys: Vec<String> = by_distance.into_iter().map(|(_, k)| k.clone()).collect();
        let keys = keys.as_slice();
        let pairs: Vec<(String, String)> = keys
            .iter()
            .map(|k| {
                let t = k.parse::<usize>().ok().and_then(|r| self.room_types.get(r).cloned());
                (k.clone(), t.unwrap_or_default())
            })
            .collect();
        let target = self.target.clone();
        self.ask("sort_rooms", "", keys, true, reevaluation, |r| r.sort_rooms(&target, &pairs))
    }

    /// Searches one room the GODHS way; whether to stop.
    fn search_room(&mut self, room: usize) -> bool {
        self.enter_room(room);
        let room_type = self.room_types.get(room).cloned().unwrap_or_default();
        let mut considered: BTreeSet<String> = BTreeSet::new();
        let mut queue: Vec<String> = self.classify(room, &room_type, &mut considered);
        self.scan_nearest_first(&queue);
        queue = self.sort_carriers(&room_type, &queue, false);
        while !queue.is_empty() {
            let track = queue.remove(0);
            let feats = self.reasoned_features(&track);
            if self.look_all(&track, &feats) {
                return true;
            }
            if self.cfg.dynamic {
                let new = self.classify(room, &room_type, &mut considered);
                self.scan_nearest_first(&new);
                queue.extend(new);
                if queue.len() >= 2 {
                    queue = self.sort_carriers(&room_type, &queue, true);
                }
            }
        }
        false
    }

    /// Dynamic update before leaving `room` (ours, beyond the paper): the carriers
    /// ClassifyCarrier left out are searched here, likeliest first, while one is likelier than
    /// the next room's likeliest carrier: P(room) P(c | room) >= P(next) max P(c' | next), with
    /// P(room) from the first SortRooms and P(c | room) from SortCarriers over all of the room's
    /// carriers (asked again, counted as re-evaluations), each searched at the features
    /// ReasonFeatures chooses. Under one target and perfect looks every hypothesis not yet ruled
    /// out keeps its prior up to one common factor, so comparing priors compares posteriors.
    /// Without probabilities (a reasoner that only orders) nothing is searched here. Whether
    /// the target was found.
    fn search_leftovers(
        &mut self,
        room: usize,
        next: Option<usize>,
        p_room: &BTreeMap<usize, f64>,
    ) -> bool {
        let Some(next) = next else { return false };
        let searched = |e: &Self, t: &String| e.searched_units.iter().any(|(c, _)| c == t);
        let all = self.carriers_in(room);
        if all.len() < 2 || !all.iter().any(|t| !searched(self, t)) || self.done() {
            return false;
        }
        let room_type = self.room_types.get(room).cloned().unwrap_or_default();
        let order = self.sort_carriers(&room_type, &all, true);
        let here: Vec<(String, f64)> = order
            .iter()
            .filter_map(|t| self.last_probs.get(t).map(|p| (t.clone(), *p)))
            .filter(|(t, _)| !searched(self, t))
            .collect();
        if here.is_empty() {
            return false;
        }
        let next_type = self.room_types.get(next).cloned().unwrap_or_default();
        let there = self.carriers_in(next);
        let best_there = match there.len() {
            0 => 0.0,
            1 => 1.0,
            _ => {
                let o = self.sort_carriers(&next_type, &there, true);
                o.first().and_then(|t| self.last_probs.get(t).copied()).unwrap_or(1.0)
            }
        };
        let bar = p_room.get(&next).copied().unwrap_or(0.0) * best_there;
        let p_here = p_room.get(&room).copied().unwrap_or(0.0);
        for (track, p) in here {
            if self.done() || p_here * p < bar {
                break;
            }
            self.scan(&track);
            let feats = self.reasoned_features(&track);
            if self.look_all(&track, &feats) {
                return true;
            }
        }
        false
    }

    /// ClassifyCarrier on the room's carriers not yet considered.
    fn classify(
        &mut self,
        room: usize,
        room_type: &str,
        considered: &mut BTreeSet<String>,
    ) -> Vec<String> {
        let fresh: Vec<String> =
            self.carriers_in(room).into_iter().filter(|t| !considered.contains(t)).collect();
        if fresh.is_empty() {
            return Vec::new();
        }
        considered.extend(fresh.iter().cloned());
        let pairs: Vec<(String, String)> =
            fresh.iter().map(|t| (t.clone(), self.label_of(t))).collect();
        let target = self.target.clone();
        let reeval = !self.searched_units.is_empty()
            && self.searched_units.iter().any(|(c, _)| self.carriers_in(room).contains(c));
        self.ask("classify_carrier", &format!("room {room}"), &fresh, false, reeval, |r| {
            r.classify_carrier(&target, room_type, &pairs)
        })
    }

    fn sort_carriers(&mut self, room_type: &str, tracks: &[String], reeval: bool) -> Vec<String> {
        if tracks.len() <= 1 {
            return tracks.to_vec();
        }
        let pairs: Vec<(String, String)> =
            tracks.iter().map(|t| (t.clone(), self.label_of(t))).collect();
        let target = self.target.clone();
        self.ask("sort_carriers", room_type, tracks, true, reeval, |r| {
            r.sort_carriers(&target, room_type, &pairs)
        })
    }

    fn coverage(&mut self) {
        let mut rooms: Vec<usize> = (0..self.seg.rooms.len()).collect();
        while !rooms.is_empty() && !self.done() {
            let field = self.field_here();
            let (k, _) = rooms
                .iter()
                .enumerate()
                .map(|(k, r)| (k, self.room_distance(&field, *r)))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .expect("non-empty");
            let room = rooms.remove(k);
            self.enter_room(room);
            let mut left = self.carriers_in(room);
            while !left.is_empty() && !self.done() {
                let next = self.nearest_first(&left).remove(0);
                left.retain(|t| *t != next);
                let feats = self.features_of(&next);
                if self.look_all(&next, &feats) {
                    return;
                }
                for t in self.carriers_in(room) {
                    if !left.contains(&t) && !self.searched_units.iter().any(|(c, _)| *c == t) {
                        left.push(t);
                    }
                }
            }
        }
    }

    fn random(&mut self) {
        let mut rooms: Vec<usize> = (0..self.seg.rooms.len()).collect();
        rooms.shuffle(&mut self.rng);
        for room in rooms {
            if self.done() {
                return;
            }
            self.enter_room(room);
            let mut carriers = self.carriers_in(room);
            carriers.shuffle(&mut self.rng);
            for t in carriers {
                let mut feats = self.features_of(&t);
                feats.shuffle(&mut self.rng);
                if self.look_all(&t, &feats) {
                    return;
                }
            }
        }
    }

    fn oracle(&mut self) {
        let referee = self.referee;
        let items: Vec<(String, Feature)> = referee
            .scene
            .ground_truth()
            .items
            .iter()
            .filter(|i| matches(&self.target, &i.label))
            .filter_map(|i| Some((referee.track_of(i.carrier.as_str())?, i.feature)))
            .collect();
        let field = self.field_here();
        let mut v: Vec<(f64, String, Feature)> =
            items.into_iter().map(|(c, f)| (self.carrier_distance(&field, &c), c, f)).collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, c, f) in v {
            if self.look(&c, f) {
                return;
            }
        }
    }

    fn flat(&mut self) {
        let tracks: Vec<String> = self.known.iter().map(|k| k.track.clone()).collect();
        let order = self.sort_carriers(godhs_reason::embedded::HOUSE, &tracks, false);
        for t in order {
            let feats = self.reasoned_features(&t);
            if self.look_all(&t, &feats) {
                return;
            }
        }
    }

    /// Probabilities for an answer: the decision's own where it gave them for every entry,
    /// else weights from the ranks ([`crate::plus::rank_weights`]).
    fn answer_probs(&self, answer: &[String]) -> Vec<f64> {
        let given: Option<Vec<f64>> =
            answer.iter().map(|k| self.last_probs.get(k).copied()).collect();
        match given {
            Some(v) if v.iter().sum::<f64>() > 0.0 => {
                let s: f64 = v.iter().sum();
                v.into_iter().map(|x| x / s).collect()
            }
            _ => crate::plus::rank_weights(answer.len()),
        }
    }

    /// Estimated seconds of looking at a feature of a carrier once there.
    fn look_cost_s(&self, track: &str, feature: Feature) -> f64 {
        let t = &self.robot.spec().time;
        let views = crate::plus::VIEWS.iter().find(|(f, _)| *f == feature).map_or(2.0, |v| v.1);
        let scan = if self.scans.contains_key(track) { 0.0 } else { t.focused_scan_s };
        let open = if feature == Feature::Inside { 2.0 * t.open_close_s } else { 0.0 };
        scan + views * (crate::plus::ARM_PER_VIEW_S + t.look_s) + open
    }

    /// godhs-plus ([`crate::plus`]): the next look maximises detection probability per second
    /// under the posterior, ordered exactly among the best few.
    fn godhs_plus(&mut self) {
        use crate::plus::{best_order, index, update_after_miss, EXACT_CANDIDATES};
        self.infer_rooms();
        let n_rooms = self.seg.rooms.len();
        let all_rooms: Vec<String> = (0..n_rooms).map(|r| r.to_string()).collect();
        let room_order = self.sort_rooms(&all_rooms, false);
        let room_w = self.answer_probs(&room_order);
        let mut p_room = vec![0.0; n_rooms];
        for (k, w) in room_order.iter().zip(&room_w) {
            if let Ok(r) = k.parse::<usize>() {
                if r < n_rooms {
                    p_room[r] = *w;
                }
            }
        }
        let tracks: Vec<String> = self.known.iter().map(|k| k.track.clone()).collect();
        if tracks.is_empty() {
            return;
        }
        let house_order = if tracks.len() == 1 {
            self.last_probs.clear();
            tracks.clone()
        } else {
            self.sort_carriers(godhs_reason::embedded::HOUSE, &tracks, false)
        };
        let house_w = self.answer_probs(&house_order);
        let p_house: BTreeMap<String, f64> =
            house_order.iter().cloned().zip(house_w.iter().copied()).collect();
        let room_of_track: BTreeMap<String, usize> =
            self.known.iter().map(|k| (k.track.clone(), k.room)).collect();
        let mut room_sum = vec![0.0; n_rooms.max(1)];
        for (t, w) in &p_house {
            if let Some(&r) = room_of_track.get(t) {
                if r < room_sum.len() {
                    room_sum[r] += w;
                }
            }
        }
        // A carrier's share within its room: SortCarriers over the room's carriers with the
        // room's type, where it gave probabilities; else its house-wide share renormalised.
        let mut by_room: Vec<Vec<String>> = vec![Vec::new(); n_rooms];
        for t in &house_order {
            if let Some(here) = room_of_track.get(t).and_then(|r| by_room.get_mut(*r)) {
                here.push(t.clone());
            }
        }
        let mut in_room: BTreeMap<String, f64> = BTreeMap::new();
        for (r, here) in by_room.iter().enumerate() {
            if here.len() < 2 {
                continue;
            }
            let room_type = self.room_types.get(r).cloned().unwrap_or_default();
            let order = self.sort_carriers(&room_type, here, false);
            if order.iter().all(|t| self.last_probs.contains_key(t)) {
                let w = self.answer_probs(&order);
                in_room.extend(order.into_iter().zip(w));
            }
        }
        // Units and their prior: p(c) times the feature split.
        let mut units: Vec<(String, Feature)> = Vec::new();
        let mut p: Vec<f64> = Vec::new();
        for t in &house_order {
            let ph = p_house.get(t).copied().unwrap_or(0.0);
            let r = room_of_track.get(t).copied().unwrap_or(0);
            let pr = p_room.get(r).copied().unwrap_or(0.0);
            let within = match in_room.get(t) {
                Some(w) => *w,
                None if room_sum.get(r).copied().unwrap_or(0.0) > 0.0 => ph / room_sum[r],
                None => 0.0,
            };
            let pc = (1.0 - crate::plus::ROOM_SHARE) * ph + crate::plus::ROOM_SHARE * pr * within;
            let feats = self.features_of(t);
            let split = feature_split(&feats, None);
            for (f, share) in feats.iter().zip(split) {
                units.push((t.clone(), *f));
                p.push(pc * share);
            }
        }
        let miss_p = self.cfg.miss_probability.clamp(0.0, 1.0);
        let mut reasoned: BTreeSet<String> = BTreeSet::new();
        loop {
            if !self.budget_ok() {
                return;
            }
            // Units already searched leave play (their mass stays outside: "elsewhere").
            let searched: Vec<bool> =
                units.iter().map(|u| self.searched_units.contains(u)).collect();
            drop_where(&mut units, &mut p, |i| searched[i]);
            if units.is_empty() {
                return;
            }
            let spec = self.robot.spec();
            let field = self.field_here();
            let mut approach: Vec<Option<Pose2>> = Vec::with_capacity(units.len());
            let mut look_only: Vec<f64> = Vec::with_capacity(units.len());
            let mut cost: Vec<f64> = Vec::with_capacity(units.len());
            for (t, f) in &units {
                let a = self.approach(t);
                let d = a.map_or(f64::INFINITY, |q| self.field_at(&field, [q.x, q.y]));
                let look = self.look_cost_s(t, *f);
                approach.push(a);
                look_only.push(look);
                cost.push(spec.drive_time_s(d, 0.0) + look);
            }
            // Units that cannot be reached are dropped (no information, no update).
            if cost.iter().any(|c| !c.is_finite()) {
                let keep: Vec<bool> = cost.iter().map(|c| c.is_finite()).collect();
                drop_where(&mut units, &mut p, |i| !keep[i]);
                continue;
            }
            let miss = vec![miss_p; units.len()];
            let mut by_index: Vec<usize> = (0..units.len()).collect();
            by_index.sort_by(|&x, &y| {
                index(p[y], miss[y], cost[y])
                    .total_cmp(&index(p[x], miss[x], cost[x]))
                    .then(x.cmp(&y))
            });
            let cands: Vec<usize> = by_index.iter().copied().take(EXACT_CANDIDATES).collect();
            let step = |prev: Option<usize>, k: usize| -> f64 {
                match prev {
                    None => cost[k],
                    Some(j) if units[j].0 == units[k].0 => look_only[k],
                    Some(j) => {
                        let (a, b) = (approach[j], approach[k]);
                        let d = match (a, b) {
                            (Some(a), Some(b)) => (a.x - b.x).hypot(a.y - b.y),
                            _ => f64::INFINITY,
                        };
                        spec.drive_time_s(crate::plus::DETOUR * d, 0.0) + look_only[k]
                    }
                }
            };
            let order = best_order(&cands, &p, &miss, &step);
            let Some(&j) = order.first() else { return };
            let (track, feature) = units[j].clone();
            if !reasoned.contains(&track) {
                // ReasonFeatures splits the carrier's (posterior) mass over its features.
                reasoned.insert(track.clone());
                let feats = self.features_of(&track);
                if feats.len() > 1 {
                    let answer = self.ask_features(&track, &feats);
                    let w = self.answer_probs(&answer);
                    let chosen: Vec<(Feature, f64)> = answer
                        .iter()
                        .zip(w)
                        .filter_map(|(n, w)| Feature::parse(n).map(|f| (f, w)))
                        .collect();
                    let split = feature_split(&feats, Some(&chosen));
                    let mass: f64 =
                        units.iter().zip(&p).filter(|(u, _)| u.0 == track).map(|(_, x)| *x).sum();
                    for (i, u) in units.iter().enumerate() {
                        if u.0 == track {
                            if let Some(k) = feats.iter().position(|f| *f == u.1) {
                                p[i] = mass * split[k];
                            }
                        }
                    }
                }
                continue;
            }
            let t_s = self.now();
            self.push(Event::Belief {
                t_s,
                carrier: track.clone(),
                feature: feature.to_string(),
                p: r6(p[j]),
                miss: r6(miss[j]),
                cost_s: r6(cost[j]),
                index: r6(index(p[j], miss[j], cost[j])),
                units: units.len(),
                mass: r6(p.iter().sum()),
                exact: by_index.first() != Some(&j),
            });
            let views_before = self.views;
            if self.look(&track, feature) {
                return;
            }
            if self.views > views_before {
                update_after_miss(&mut p, &miss, j);
            }
            units.remove(j);
            p.remove(j);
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

/// Removes the units (and their probabilities) at the indices `gone` names.
fn drop_where(units: &mut Vec<(String, Feature)>, p: &mut Vec<f64>, gone: impl Fn(usize) -> bool) {
    let mut k = 0;
    units.retain(|_| {
        k += 1;
        !gone(k - 1)
    });
    let mut k = 0;
    p.retain(|_| {
        k += 1;
        !gone(k - 1)
    });
}

/// A carrier's feature split: with no answer, [`crate::plus::FEATURE_PRIOR`] over its features;
/// with ReasonFeatures' chosen features and weights, those share all but
/// [`crate::plus::LEFT_OUT_SHARE`] of the mass by weight and the others the rest equally.
fn feature_split(feats: &[Feature], chosen: Option<&[(Feature, f64)]>) -> Vec<f64> {
    use crate::plus::{FEATURE_PRIOR, LEFT_OUT_SHARE};
    let mut w: Vec<f64> = match chosen {
        None => feats
            .iter()
            .map(|f| FEATURE_PRIOR.iter().find(|(g, _)| g == f).map_or(0.05, |x| x.1))
            .collect(),
        Some(ch) => {
            let total: f64 = ch.iter().map(|c| c.1).sum::<f64>().max(f64::MIN_POSITIVE);
            let left = feats.iter().filter(|f| !ch.iter().any(|c| c.0 == **f)).count();
            let keep = if left == 0 { 1.0 } else { 1.0 - LEFT_OUT_SHARE };
            feats
                .iter()
                .map(|f| match ch.iter().find(|c| c.0 == *f) {
                    Some(c) => keep * c.1 / total,
                    None => LEFT_OUT_SHARE / left as f64,
                })
                .collect()
        }
    };
    let s: f64 = w.iter().sum();
    if s > 0.0 {
        w.iter_mut().for_each(|x| *x /= s);
    }
    w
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

fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

//! Search end to end on the example flat: golden accounts and metrics for every strategy,
//! byte-identical traces, a run replayed from recorded answers, a reasoner that is down or
//! flaky, budgets and an absent target as typed outcomes, and the properties every strategy
//! must have (it finds a present target; Oracle is never worse; metrics stay in [0, 1]).

use std::sync::OnceLock;

use godhs_plan::SensedWorld;
use godhs_reason::{BackendError, EmbeddedReasoner, Fallback, LlmReasoner, OrderReasoner};
use godhs_reason::{CacheMode, Recorded};
use godhs_reason::{Chaos, Reply, Scripted};
use godhs_scene::Scene;
use godhs_search::account;
use godhs_search::to_jsonl;
use godhs_search::{
    explore_robot, search_explored, Explored, Outcome, SearchConfig, SearchReport, Strategy,
};
use godhs_sim::{SimConfig, Simulator};

/// The simulated robot in `scene`, explored (seed `seed`), with its referee.
fn explore(scene: Scene, seed: u64) -> Result<Explored<Simulator>, godhs_sim::SimError> {
    let sim = Simulator::new(scene, SimConfig::default(), seed)?;
    let referee = sim.referee();
    Ok(explore_robot(sim, referee, seed))
}

fn flat() -> &'static Explored<Simulator> {
    static FLAT: OnceLock<Explored<Simulator>> = OnceLock::new();
    FLAT.get_or_init(|| {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/flat.json"
        ))
        .unwrap();
        explore(godhs_scene::scene_from_str(&text, "flat.json").unwrap(), 0).unwrap()
    })
}

fn run(strategy: Strategy, target: &str) -> SearchReport {
    let cfg = SearchConfig { strategy, ..SearchConfig::default() };
    search_explored(flat(), &EmbeddedReasoner, target, &cfg).unwrap()
}

/// The metrics without the wall-clock fields (which differ run to run).
fn stable_metrics(r: &SearchReport) -> String {
    let mut v = serde_json::to_value(&r.metrics).unwrap();
    let m = v.as_object_mut().unwrap();
    m.retain(|k, _| !k.starts_with("wall_"));
    format!("{:#}", serde_json::Value::Object(m.clone()))
}

#[test]
fn golden_accounts_and_metrics_on_the_flat() {
    for s in Strategy::ALL {
        let r = run(s, "orange");
        assert!(r.metrics.success, "{s:?}: {:?}", r.outcome);
        insta::assert_snapshot!(format!("account_{}", s.as_str()), account(&r));
        insta::assert_snapshot!(format!("metrics_{}", s.as_str()), stable_metrics(&r));
    }
}

#[test]
fn godhs_finds_the_orange_inside_the_fridge() {
    let r = run(Strategy::Godhs, "orange");
    match &r.outcome {
        Outcome::Found { carrier, feature, .. } => {
            assert_eq!((carrier.as_str(), feature.as_str()), ("fridge", "inside"));
        }
        other => panic!("{other:?}"),
    }
    let coverage = run(Strategy::Coverage, "orange");
    assert!(
        r.metrics.osr < coverage.metrics.osr / 3.0,
        "{} vs {}",
        r.metrics.osr,
        coverage.metrics.osr
    );
}

#[test]
fn the_same_inputs_give_byte_identical_traces() {
    for s in [Strategy::Godhs, Strategy::Random, Strategy::GodhsPlus] {
        let a = to_jsonl(&run(s, "orange").trace);
        let b = to_jsonl(&run(s, "orange").trace);
        assert_eq!(a, b, "{s:?}");
    }
}

#[test]
fn a_search_answered_from_the_houses_memo_equals_one_on_a_fresh_exploration() {
    // Warm the shared house's memo with every strategy on two targets, then compare each
    // search with the same search on an exploration of its own (an empty memo): the same
    // trace and metrics, to the byte, whatever the memo held.
    for s in Strategy::ALL {
        for target in ["orange", "book"] {
            let _ = run(s, target);
        }
    }
    let warm = flat().plan_cache.stats();
    assert!(warm.plan_hits > 0 && warm.field_hits > 0 && warm.ik_hits > 0, "{warm:?}");
    let f = flat();
    for s in [Strategy::Godhs, Strategy::Coverage, Strategy::Random, Strategy::GodhsPlus] {
        for target in ["orange", "book"] {
            let fresh = Explored {
                robot: f.robot.clone(),
                referee: f.referee.clone(),
                plan_cache: Default::default(),
                ..*f
            };
            let cfg = SearchConfig { strategy: s, ..SearchConfig::default() };
            let alone = search_explored(&fresh, &EmbeddedReasoner, target, &cfg).unwrap();
            let shared = run(s, target);
            assert_eq!(to_jsonl(&alone.trace), to_jsonl(&shared.trace), "{s:?} {target}");
            assert_eq!(stable_metrics(&alone), stable_metrics(&shared), "{s:?} {target}");
        }
    }
}

#[test]
fn a_run_replayed_from_recorded_answers_equals_the_recorded_run() {
    let dir = std::env::temp_dir().join(format!("godhs-search-replay-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = SearchConfig::default();
    let recorder =
        Recorded::new(Some(Chaos::new(0.0, 1)), "chaos", &dir, CacheMode::Record).unwrap();
    let recorded =
        search_explored(flat(), &LlmReasoner::new(recorder, "m"), "orange", &cfg).unwrap();
    let replayer = Recorded::<Chaos>::new(None, "chaos", &dir, CacheMode::Replay).unwrap();
    let replayed =
        search_explored(flat(), &LlmReasoner::new(replayer, "m"), "orange", &cfg).unwrap();
    assert!(recorded.metrics.reasoner_calls > 3);
    assert_eq!(to_jsonl(&recorded.trace), to_jsonl(&replayed.trace));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_reasoner_that_is_down_or_flaky_falls_back_and_the_search_completes() {
    let down = Scripted::with(|_| Reply::Error(BackendError::Other("connection refused".into())));
    let reasoner = Fallback::new(LlmReasoner::new(down, "m"), OrderReasoner);
    let r = search_explored(flat(), &reasoner, "orange", &SearchConfig::default()).unwrap();
    assert!(r.metrics.success);
    assert!(r.metrics.reasoner_calls > 0);
    assert_eq!(r.metrics.fallbacks, r.metrics.reasoner_calls);
    let flaky = Fallback::new(LlmReasoner::new(Chaos::new(0.5, 7), "m"), OrderReasoner);
    let r = search_explored(flat(), &flaky, "orange", &SearchConfig::default()).unwrap();
    assert!(r.metrics.success);
    assert!(
        r.metrics.fallbacks > 0 && r.metrics.fallbacks < r.metrics.reasoner_calls,
        "{:?}",
        r.metrics
    );
    // A bare chat reasoner with no fallback: every call fails, the search's own order stands in.
    let bare =
        LlmReasoner::new(Scripted::with(|_| Reply::Error(BackendError::Other("down".into()))), "m");
    let r = search_explored(flat(), &bare, "orange", &SearchConfig::default()).unwrap();
    assert!(r.metrics.success);
    assert_eq!(r.metrics.fallbacks, r.metrics.reasoner_calls);
}

#[test]
fn budgets_and_an_absent_target_end_with_typed_outcomes() {
    let cfg = SearchConfig { max_reasoner_calls: 3, ..SearchConfig::default() };
    let r = search_explored(flat(), &EmbeddedReasoner, "orange", &cfg).unwrap();
    assert!(matches!(r.outcome, Outcome::BudgetExhausted { .. }), "{:?}", r.outcome);
    assert_eq!((r.metrics.r_r, r.metrics.r_c, r.metrics.r_i), (1.0, 1.0, 1.0));
    let cfg = SearchConfig { max_time_s: 30.0, ..SearchConfig::default() };
    let r = search_explored(flat(), &EmbeddedReasoner, "orange", &cfg).unwrap();
    assert!(matches!(r.outcome, Outcome::BudgetExhausted { .. }), "{:?}", r.outcome);
    let cfg = SearchConfig { strategy: Strategy::Coverage, ..SearchConfig::default() };
    let r = search_explored(flat(), &EmbeddedReasoner, "unicorn", &cfg).unwrap();
    assert_eq!(r.outcome, Outcome::TargetAbsent);
    assert!(!r.metrics.success && r.metrics.osr == 1.0 && r.metrics.spl == 0.0);
    assert!(search_explored(flat(), &EmbeddedReasoner, "  ", &SearchConfig::default()).is_err());
}

#[test]
fn a_target_in_a_closed_off_room_is_unreachable() {
    // Two rooms without a door; the apple is in the room the robot cannot enter.
    let text = r#"{"format": "godhs-scene/1", "name": "two rooms",
        "robot_start": {"x": 1.0, "y": 1.5, "yaw_rad": 0.0},
        "rooms": [{"id": "a", "type": "kitchen", "polygon": [[0,0],[4,0],[4,3],[0,3]]},
                  {"id": "b", "type": "bedroom", "polygon": [[4,0],[8,0],[8,3],[4,3]]}],
        "doors": [],
        "carriers": [{"id": "t", "label": "table", "room": "b", "pose": {"x": 6.0, "y": 1.5, "yaw_rad": 0.0},
                      "size_m": [0.8, 1.2, 0.75], "openable": false, "features": ["top"]},
                     {"id": "c", "label": "counter", "room": "a", "pose": {"x": 2.0, "y": 0.4, "yaw_rad": 1.5708},
                      "size_m": [0.6, 1.5, 0.9], "openable": false, "features": ["top"]}],
        "items": [{"id": "apple", "label": "apple", "carrier": "t", "feature": "top", "position": [6.0, 1.5, 0.8]}]}"#;
    let scene = godhs_scene::scene_from_str(text, "two-rooms.json").unwrap();
    let cfg = SearchConfig { strategy: Strategy::Coverage, ..SearchConfig::default() };
    let r = search_explored(&explore(scene, 0).unwrap(), &EmbeddedReasoner, "apple", &cfg).unwrap();
    assert_eq!(r.outcome, Outcome::Unreachable, "{:?}", r.metrics);
    assert_eq!(r.metrics.osr, 1.0);
}

#[test]
fn every_strategy_finds_present_targets_and_oracle_is_never_worse() {
    for target in ["orange", "pillow", "keyboard"] {
        let reports: Vec<SearchReport> = Strategy::ALL.iter().map(|s| run(*s, target)).collect();
        let oracle = reports.iter().find(|r| r.strategy == Strategy::Oracle).unwrap();
        for r in &reports {
            let m = &r.metrics;
            assert!(m.success, "{target} {:?}: {:?}", r.strategy, r.outcome);
            for v in [m.r_r, m.r_c, m.r_i, m.osr, m.spl] {
                assert!((0.0..=1.0).contains(&v), "{target} {:?}: {m:?}", r.strategy);
            }
            assert!(
                oracle.metrics.r_r <= m.r_r
                    && oracle.metrics.r_c <= m.r_c
                    && oracle.metrics.r_i <= m.r_i,
                "{target}: oracle {:?} vs {:?} {:?}",
                oracle.metrics,
                r.strategy,
                m
            );
        }
    }
}

#[test]
fn godhs_plus_records_every_choice_with_its_numbers_and_drives_less_than_godhs_here() {
    use godhs_search::Event;
    // The kiwi lies on the living room's sofa table: GODHS passes that room's ClassifyCarrier
    // by, searches every room and comes back on the second pass; the belief keeps every unit in
    // play. (The orange, which GODHS finds in its first room, would show nothing.)
    let plus = run(Strategy::GodhsPlus, "kiwi");
    assert!(plus.metrics.success);
    let beliefs: Vec<&Event> =
        plus.trace.iter().filter(|e| matches!(e, Event::Belief { .. })).collect();
    assert!(!beliefs.is_empty());
    let mut last_units = usize::MAX;
    for b in &beliefs {
        let Event::Belief { p, miss, cost_s, index, units, mass, .. } = b else { unreachable!() };
        assert!((0.0..=1.0).contains(p) && (0.0..=1.0).contains(mass) && *p <= *mass + 1e-9);
        assert!(*cost_s > 0.0 && cost_s.is_finite());
        assert!((index - p * (1.0 - miss) / cost_s).abs() < 1e-5, "{b:?}");
        assert!(*units < last_units, "each look takes a unit out of play");
        last_units = *units;
    }
    // Every look is preceded by its choice.
    let views: Vec<(&String, &String)> = plus
        .trace
        .iter()
        .filter_map(|e| match e {
            Event::Plan { carrier, feature, .. } => Some((carrier, feature)),
            _ => None,
        })
        .collect();
    for (c, f) in views {
        assert!(beliefs.iter().any(
            |b| matches!(b, Event::Belief { carrier, feature, .. } if carrier == c && feature == f)
        ));
    }
    let godhs = run(Strategy::Godhs, "kiwi");
    assert!(plus.metrics.base_path_m < godhs.metrics.base_path_m);
    assert!(plus.metrics.spl > godhs.metrics.spl);
}

#[test]
fn godhs_plus_with_a_reasoner_without_probabilities_ranks_by_weights() {
    // The order reasoner gives ranks, no probabilities: rank weights stand in.
    let cfg = SearchConfig { strategy: Strategy::GodhsPlus, ..SearchConfig::default() };
    let r = search_explored(flat(), &OrderReasoner, "orange", &cfg).unwrap();
    assert!(r.metrics.success, "{:?}", r.outcome);
}

#[test]
fn godhs_plus_with_a_reasoner_that_is_down_completes_through_the_fallback() {
    let down = Scripted::with(|_| Reply::Error(BackendError::Other("connection refused".into())));
    let bare = LlmReasoner::new(down, "m");
    let cfg = SearchConfig { strategy: Strategy::GodhsPlus, ..SearchConfig::default() };
    let r = search_explored(flat(), &bare, "orange", &cfg).unwrap();
    assert!(r.metrics.success, "{:?}", r.outcome);
    assert!(r.metrics.reasoner_calls > 0);
    assert_eq!(r.metrics.fallbacks, r.metrics.reasoner_calls);
}

/// The embedded reasoner, except that ClassifyCarrier keeps only its likeliest object.
struct KeepOne;

impl godhs_reason::Reasoner for KeepOne {
    fn name(&self) -> &str {
        "keep-one"
    }

    fn decide(
        &self,
        prepared: &godhs_reason::Prepared,
    ) -> Result<godhs_reason::Decision, godhs_reason::ReasonError> {
        let d = EmbeddedReasoner.decide(prepared)?;
        if prepared.query.kind != godhs_reason::QueryKind::ClassifyCarrier {
            return Ok(d);
        }
        let Some(i) = d.first().and_then(|k| prepared.keys.iter().position(|x| x == k)) else {
            return Ok(d);
        };
        let mut one = prepared.clone();
        one.query.candidates = vec![prepared.query.candidates[i].clone()];
        one.keys = vec![prepared.keys[i].clone()];
        EmbeddedReasoner.decide(&one)
    }
}

#[test]
fn godhs_searches_what_classify_carrier_left_out_before_leaving_a_likely_room() {
    // ClassifyCarrier keeps only the kitchen's likeliest carrier, not the table the bowl is on.
    let on = SearchConfig::default();
    let r = search_explored(flat(), &KeepOne, "bowl", &on).unwrap();
    assert_eq!(r.outcome.name(), "found");
    assert_eq!(r.metrics.rooms, [1, 7], "found without leaving the kitchen");
    let off = SearchConfig { leftovers: false, ..SearchConfig::default() };
    let r = search_explored(flat(), &KeepOne, "bowl", &off).unwrap();
    assert_eq!(r.outcome.name(), "found");
    assert!(
        r.metrics.rooms[0] > 1,
        "without the rule other rooms come first: {:?}",
        r.metrics.rooms
    );
}

#[test]
fn rooms_go_to_the_reasoner_nearest_first_so_ties_drive_less() {
    // The order reasoner answers in the order it is asked: GODHS's first SortRooms must list
    // the rooms by navigation distance from where exploration left the robot to their entries.
    let cfg = SearchConfig { strategy: Strategy::Godhs, ..SearchConfig::default() };
    let r = search_explored(flat(), &OrderReasoner, "orange", &cfg).unwrap();
    let first = r
        .trace
        .iter()
        .find_map(|e| match e {
            godhs_search::Event::Decision { record, .. } if record.query == "sort_rooms" => {
                Some(record.clone())
            }
            _ => None,
        })
        .expect("a sort_rooms decision");
    assert_eq!(first.answer, first.candidates);
    let sim = &flat().robot;
    let seg = godhs_robot::segment_robot(sim);
    let map = SensedWorld::of(sim);
    let g = &map.geometry;
    let here = g.index(g.cell_of(sim.state().base.position())).unwrap();
    let mut passable = map.navigable.clone();
    passable[here] = true;
    let field = godhs_robot::distance_field(g, &passable, &[here]);
    let dist: Vec<f64> = first
        .candidates
        .iter()
        .map(|k| {
            let e = seg.rooms[k.parse::<usize>().unwrap()].entry;
            g.index(g.cell_of(godhs_scene::Point2::new(e[0], e[1])))
                .map_or(f64::INFINITY, |i| field[i])
        })
        .collect();
    assert!(dist.len() >= 3, "{dist:?}");
    assert!(dist.windows(2).all(|w| w[0] <= w[1]), "{:?} {dist:?}", first.candidates);
    // Room ids in index order would not be sorted by distance on this flat.
    let mut by_id = first.candidates.clone();
    by_id.sort_by_key(|k| k.parse::<usize>().unwrap());
    assert_ne!(by_id, first.candidates);
}

#[test]
fn a_rooms_chosen_carriers_are_scanned_each_time_nearest_first() {
    // After ClassifyCarrier, GODHS drives to each chosen carrier for its focused scan, always
    // the nearest one not yet scanned (by navigation distance to its approach pose).
    let r = run(Strategy::Godhs, "orange");
    let scans: Vec<String> = r
        .trace
        .iter()
        .take_while(|e| !matches!(e, godhs_search::Event::Decision { record, .. } if record.query == "sort_carriers"))
        .filter_map(|e| match e {
            godhs_search::Event::Scan { carrier, .. } => Some(carrier.clone()),
            _ => None,
        })
        .collect();
    assert!(scans.len() >= 3, "{scans:?}");
    let sim = &flat().robot;
    let map = SensedWorld::of(sim);
    let g = &map.geometry;
    let approach = |t: &str| {
        let m = map.carrier_model(t).unwrap();
        map.approach_pose(&m).unwrap()
    };
    let field_from = |p: godhs_scene::Pose2| {
        let s = g.index(g.cell_of(p.position())).unwrap();
        let mut passable = map.navigable.clone();
        passable[s] = true;
        godhs_robot::distance_field(g, &passable, &[s])
    };
    let dist = |field: &[f64], t: &str| {
        let p = approach(t);
        g.index(g.cell_of(p.position())).map_or(f64::INFINITY, |i| field[i])
    };
    for k in 1..scans.len() {
        let field = field_from(approach(&scans[k - 1]));
        let chosen = dist(&field, &scans[k]);
        for other in &scans[k + 1..] {
            assert!(chosen <= dist(&field, other), "{} before {other}: {scans:?}", scans[k]);
        }
    }
}

/// The embedded reasoner, but VerifyFind always says no (a scripted model).
struct Doubter;

impl godhs_reason::Reasoner for Doubter {
    fn name(&self) -> &str {
        "doubter"
    }
    fn decide(
        &self,
        p: &godhs_reason::Prepared,
    ) -> Result<godhs_reason::Decision, godhs_reason::ReasonError> {
        if p.query.kind == godhs_reason::QueryKind::VerifyFind {
            let no = Scripted::new(vec![Reply::Text(r#"{"order": ["no"]}"#.into())]);
            return LlmReasoner::new(no, "doubt").decide(p);
        }
        EmbeddedReasoner.decide(p)
    }
}

fn run_goals(
    goals: &[godhs_reason::Target],
    reasoner: &dyn godhs_reason::Reasoner,
) -> SearchReport {
    let cfg = SearchConfig { verify_finds: true, ..SearchConfig::default() };
    let mut robot = flat().robot.clone();
    godhs_search::search_goals_observed(&mut robot, flat(), reasoner, goals, &cfg, None).unwrap()
}

fn request(words: &str) -> Vec<godhs_reason::Target> {
    godhs_reason::read_request(words).unwrap().targets
}

#[test]
fn a_request_of_two_finds_both_in_one_run() {
    let r = run_goals(&request("the orange and a cup"), &EmbeddedReasoner);
    assert!(r.metrics.success, "{:?}", r.outcome);
    assert_eq!(r.target, "orange | cup");
    assert_eq!(r.finds.len(), 2);
    assert!(r.finds.iter().all(|f| f.found.is_some()), "{:?}", r.finds);
    let founds: Vec<&godhs_search::Event> =
        r.trace.iter().filter(|e| matches!(e, godhs_search::Event::Found { .. })).collect();
    assert_eq!(founds.len(), 2);
    assert!(founds.iter().all(|e| matches!(e, godhs_search::Event::Found { target: Some(_), .. })));
    assert!(r.metrics.shortest_m.is_some() && r.metrics.spl == 0.0, "no SPL for several targets");
    // The same inputs give the same trace.
    assert_eq!(
        to_jsonl(&r.trace),
        to_jsonl(&run_goals(&request("the orange and a cup"), &EmbeddedReasoner).trace)
    );
}

#[test]
fn a_category_is_found_by_any_member_and_each_find_is_verified() {
    let r = run_goals(&request("some fruit"), &EmbeddedReasoner);
    assert!(r.metrics.success, "{:?}", r.outcome);
    let verified: Vec<bool> = r
        .trace
        .iter()
        .filter_map(|e| match e {
            godhs_search::Event::Verify { accepted, .. } => Some(*accepted),
            _ => None,
        })
        .collect();
    assert_eq!(verified, [true]);
    // The exact label finds no "fruit": only the request's reading knows its members.
    let exact = run_goals(&[godhs_reason::Target::exact("fruit")], &EmbeddedReasoner);
    assert!(!exact.metrics.success);
}

#[test]
fn a_rejected_find_does_not_end_the_search() {
    let r = run_goals(&request("the orange"), &Doubter);
    assert!(!r.metrics.success, "{:?}", r.outcome);
    assert!(r
        .trace
        .iter()
        .any(|e| matches!(e, godhs_search::Event::Verify { accepted: false, .. })));
    let ok = run_goals(&request("the orange"), &EmbeddedReasoner);
    assert!(r.metrics.units[0] > ok.metrics.units[0], "it searched on after the rejection");
}

#[test]
fn a_request_with_a_missing_part_reports_each_target() {
    let r = run_goals(&request("the orange and a unicorn"), &EmbeddedReasoner);
    assert!(!r.metrics.success);
    assert_eq!(r.outcome.name(), "target_absent", "{:?}", r.outcome);
    let found: Vec<bool> = r.finds.iter().map(|f| f.found.is_some()).collect();
    assert_eq!(found, [true, false], "{:?}", r.finds);
}

/// Two exact labels, the second one the vocabulary reads only by its head noun ("newtons
/// cradle"): verification confirms an exact match.
#[test]
fn a_pair_of_exact_labels_is_found_and_confirmed() {
    let g =
        [godhs_reason::Target::exact("magazine"), godhs_reason::Target::exact("newtons cradle")];
    let r = run_goals(&g, &EmbeddedReasoner);
    assert!(r.metrics.success, "{:?} {:?}", r.outcome, r.finds);
    assert!(!r
        .trace
        .iter()
        .any(|e| matches!(e, godhs_search::Event::Verify { accepted: false, .. })));
}

/// Every strategy searches for several goals in one run and finds them.
#[test]
fn every_strategy_finds_both_targets_of_a_request() {
    for s in Strategy::ALL {
        let cfg = SearchConfig { strategy: s, verify_finds: true, ..SearchConfig::default() };
        let mut robot = flat().robot.clone();
        let goals = request("the orange and a cup");
        let r = godhs_search::search_goals_observed(
            &mut robot,
            flat(),
            &EmbeddedReasoner,
            &goals,
            &cfg,
            None,
        )
        .unwrap();
        assert!(r.metrics.success, "{s:?}: {:?} {:?}", r.outcome, r.finds);
        assert!(r.metrics.osr > 0.0 && r.metrics.osr <= 1.0, "{s:?}");
    }
}

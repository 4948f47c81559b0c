//! Planner behaviour on small scenes: coverage and valid IK on an open table, the views find an
//! orange inside a fridge, a carrier whose way from the start leaves the planner's window, typed
//! outcomes for a boxed-in carrier, a feature out of the arm's
//! reach and an empty scan, orderings as permutations with the exact one shortest, the time
//! model agreeing with the simulator (up to the sensed map's longer paths), determinism; every
//! kept view's arm clear of the world, and the open fridge door blocking views through it; a
//! table ringed by benches planned from the fallback tier beyond the chassis ring.

use godhs_plan::EePose;
use godhs_plan::FeatureError;
use godhs_plan::{execute, SensedWorld};
use godhs_plan::{ChOrder, EeOrder, PlanConfig, PlanError, Planner, PoseMap};
use godhs_plan::{ViewConfig, FIT_TARGET_M, MAX_FIT_TARGET_M};
use godhs_robot::DetectionKind;
use godhs_robot::{arm_base_in_world, camera_from_hand};
use godhs_scene::{scene_from_str, Feature, Scene};
use godhs_sim::CarrierObservation;
use godhs_sim::{SimConfig, Simulator};

/// One 5 m x 4 m room with the given carriers and items.
fn room(start: (f64, f64), carriers: &str, items: &str) -> Scene {
    let text = format!(
        r#"{{"format": "godhs-scene/1", "name": "room",
        "robot_start": {{"x": {}, "y": {}, "yaw_rad": 0.0}},
        "rooms": [{{"id": "a", "type": "kitchen", "polygon": [[0,0],[5,0],[5,4],[0,4]]}}],
        "doors": [], "carriers": [{carriers}], "items": [{items}]}}"#,
        start.0, start.1
    );
    scene_from_str(&text, "room.json").unwrap()
}

const TABLE: &str = r#"{"id": "table", "label": "table", "room": "a", "pose": {"x": 2.5, "y": 2.0, "yaw_rad": 0.3},
    "size_m": [0.8, 1.2, 0.75], "openable": false, "features": ["top", "bottom", "sides"]}"#;
const FRIDGE: &str = r#"{"id": "fridge", "label": "fridge", "room": "a", "pose": {"x": 0.4, "y": 2.0, "yaw_rad": 0.0},
    "size_m": [0.7, 0.8, 1.8], "openable": true, "features": ["top", "sides", "inside"]}"#;
const ORANGE: &str = r#"{"id": "orange", "label": "orange", "carrier": "fridge", "feature": "inside", "position": [0.4, 2.0, 0.9]}"#;

struct Setup {
    sim: Simulator,
    planner: Planner,
    /// What the robot sensed exploring the room.
    world: SensedWorld,
}

fn setup(scene: Scene) -> Setup {
    let mut sim = Simulator::new(scene, SimConfig::default(), 3).unwrap();
    let planner = Planner::new(&sim.config().spec(), PlanConfig::default()).unwrap();
    let start = sim.state().base;
    sim.explore();
    // The robot goes back to where it started: each test plans from the start pose.
    sim.navigate_to(start).unwrap();
    let world = SensedWorld::of(&sim);
    Setup { sim, planner, world }
}

fn plan(s: &mut Setup, id: &str, feature: Feature) -> Result<PoseMap, PlanError> {
    let model = s.world.carrier_model(id).unwrap();
    let start = s.world.approach_pose(&model).unwrap_or(s.sim.start_pose());
    let views = s.world.scan_viewpoints(&model);
    let obs = s.sim.focused_scan(&id.into(), Some(&views)).unwrap();
    let shape = s.world.own_shape(&model, feature);
    s.planner.plan(s.world.world(), &model, shape, &obs, feature, start)
}

#[test]
fn an_open_table_top_is_covered_by_views_the_arm_reaches() {
    let mut s = setup(room((1.0, 1.0), TABLE, ""));
    let map = plan(&mut s, "table", Feature::Top).unwrap();
    assert!(map.coverage_met, "coverage {}", map.coverage);
    assert!(map.coverage >= 0.95);
    for stop in &map.stops {
        assert!(s.sim.true_map().is_navigable(stop.base.position()), "{stop:?}");
        for v in &stop.views {
            assert!(v.covers > 0);
            let hand = s.planner.ik().forward(&v.joints);
            let cam = arm_base_in_world(stop.base) * camera_from_hand(hand);
            let want = v.ee.camera();
            assert!((cam.translation.vector - want.translation.vector).norm() <= 1e-3);
            assert!(cam.rotation.angle_to(&want.rotation) <= 1e-2);
            assert!(s.sim.panda().within_limits(&v.joints));
        }
    }
}

#[test]
fn views_that_must_fit_a_target_are_more_and_a_target_too_big_for_any_frame_is_seen_nowhere() {
    let views = |m: &PoseMap| m.stops.iter().map(|s| s.views.len()).sum::<usize>();
    let fitting = |fit_target_m: f64| {
        let mut s = setup(room((1.0, 1.0), TABLE, ""));
        let view = ViewConfig { fit_target_m, ..ViewConfig::default() };
        s.planner =
            Planner::new(&s.sim.config().spec(), PlanConfig { view, ..PlanConfig::default() })
                .unwrap();
        plan(&mut s, "table", Feature::Top)
    };
    let plain = fitting(0.0).unwrap();
    let fit = fitting(FIT_TARGET_M).unwrap();
    // Points at a frame's edge no longer count: the cover needs more views, and still meets
    // its target on an open table top.
    assert!(fit.coverage_met, "coverage {}", fit.coverage);
    assert!(views(&fit) > views(&plain), "{} views against {}", views(&fit), views(&plain));
    // A 1 m box fits in no frame from where the arm holds the camera: nothing is covered.
    match fitting(MAX_FIT_TARGET_M) {
        Ok(m) => assert_eq!((m.covered, views(&m)), (0, 0), "{m:?}"),
        Err(e) => assert!(matches!(e, PlanError::NothingReachable { .. }), "{e:?}"),
    }
}

#[test]
fn the_inside_views_find_the_orange_in_the_fridge() {
    let mut s = setup(room((3.0, 2.0), FRIDGE, ORANGE));
    let map = plan(&mut s, "fridge", Feature::Inside).unwrap();
    assert!(map.coverage > 0.8, "{} {:?}", map.coverage, map.stats);
    let stops = map.ordered(EeOrder::Shortest, ChOrder::Shortest);
    let model = s.world.carrier_model("fridge").unwrap();
    let mut seen = false;
    let shape = s.world.own_shape(&model, Feature::Inside);
    let obstacles = s.planner.arm_obstacles(s.world.world(), &model, &shape, Feature::Inside);
    let guard = godhs_plan::ArmGuard {
        model: s.planner.collision_model(),
        chain: s.planner.chain(),
        solids: &obstacles,
        memo: None,
    };
    let run = execute(&mut s.sim, &model, Feature::Inside, &stops, Some(guard), |dets, _, _| {
        seen = dets.iter().any(|d| d.kind == DetectionKind::Item && d.label == "orange");
        seen
    })
    .unwrap();
    assert!(seen && run.stopped_early, "{run:?}");
}

#[test]
fn the_stop_the_carrier_is_opened_from_goes_first_and_no_view_is_skipped() {
    let mut s = setup(room((3.0, 2.0), FRIDGE, ORANGE));
    let map = plan(&mut s, "fridge", Feature::Inside).unwrap();
    let planned = map.ordered(EeOrder::Shortest, ChOrder::Shortest);
    let model = s.world.carrier_model("fridge").unwrap();
    // A stop 4 m from the fridge's front, out of reach for opening it, listed first, with the
    // first stop's views (the arm takes the same configurations there, in the open room).
    let far = godhs_scene::Pose2::new(4.5, 2.0, std::f64::consts::PI);
    assert!(s.world.is_navigable(far.position()));
    let mut stops = vec![godhs_plan::Stop { base: far, views: planned[0].views.clone() }];
    stops.extend(planned.iter().cloned());
    let views: usize = stops.iter().map(|st| st.views.len()).sum();
    let mut orange = 0;
    let run = execute(&mut s.sim, &model, Feature::Inside, &stops, None, |dets, _, _| {
        orange += usize::from(dets.iter().any(|d| d.label == "orange"));
        false
    })
    .unwrap();
    // Opened at the first stop within reach (the first planned one), then the far stop, then
    // the other planned stops in their order: every view taken, none skipped.
    assert_eq!(run.views, views);
    assert!(orange > 0, "{run:?}");
    let last = if planned.len() > 1 { planned[planned.len() - 1].base } else { far };
    assert_eq!(s.sim.state().base.position(), last.position());
    // Only stops out of reach: a typed error before the robot moves.
    let alone = [godhs_plan::Stop { base: far, views: Vec::new() }];
    let e = execute(&mut s.sim, &model, Feature::Inside, &alone, None, |_, _, _| false);
    assert!(matches!(e, Err(godhs_plan::ExecError::CannotOpen(_))), "{e:?}");
}

#[test]
fn predicted_time_equals_the_simulators_up_to_the_sensed_paths() {
    let mut s = setup(room((1.0, 1.0), TABLE, ""));
    let map = plan(&mut s, "table", Feature::Sides).unwrap();
    assert!(map.view_count() >= 2);
    let model = s.world.carrier_model("table").unwrap();
    for (ee, ch) in
        [(EeOrder::Generation, ChOrder::Generation), (EeOrder::Shortest, ChOrder::Shortest)]
    {
        let stops = map.ordered(ee, ch);
        let predicted = s.planner.metrics(&map, &stops);
        let mut sim = s.sim.clone();
        sim.navigate_to(map.start).unwrap();
        let run = execute(&mut sim, &model, Feature::Sides, &stops, None, |_, _, _| false).unwrap();
        // The planner measures paths on the robot's map, the simulator drives on the true
        // floor, which holds all of the sensed floor: its paths are no longer (to a tenth of a
        // millimetre: Dijkstra's queue keys are rounded to micrometres).
        assert!(
            run.base_m <= predicted.ch_path_m + 1e-4,
            "{} vs {}",
            run.base_m,
            predicted.ch_path_m
        );
        // The time model agrees with the simulator's once the paths' difference is driven.
        let speed = s.sim.config().base.linear_speed_mps;
        let driven = (predicted.ch_path_m - run.base_m) / speed;
        assert!(
            (run.time_s + driven - predicted.time_s).abs() < 1e-3,
            "{} + {driven} vs {}",
            run.time_s,
            predicted.time_s
        );
    }
}

#[test]
fn orderings_are_permutations_and_the_exact_one_is_shortest() {
    let mut s = setup(room((1.0, 1.0), TABLE, ""));
    let map = plan(&mut s, "table", Feature::Sides).unwrap();
    let key = |stops: &[godhs_plan::Stop]| {
        let mut v: Vec<String> = stops
            .iter()
            .flat_map(|st| st.views.iter().map(move |w| format!("{:?}{:?}", st.base, w.ee)))
            .collect();
        v.sort();
        v
    };
    let reference = key(&map.stops);
    let best = s.planner.metrics(&map, &map.ordered(EeOrder::Shortest, ChOrder::Shortest));
    assert!((best.ee_path_m - map.shortest_ee_path_m()).abs() < 1e-9);
    assert!((best.ch_path_m - map.shortest_ch_path_m()).abs() < 1e-9);
    for ee in
        [EeOrder::Generation, EeOrder::Lexicographic, EeOrder::LexicographicDown, EeOrder::Shortest]
    {
        for ch in [ChOrder::Generation, ChOrder::Polar, ChOrder::StartAwarePolar, ChOrder::Shortest]
        {
            let stops = map.ordered(ee, ch);
            assert_eq!(key(&stops), reference, "{ee:?} {ch:?}");
            let m = s.planner.metrics(&map, &stops);
            assert!(m.ee_path_m + 1e-9 >= best.ee_path_m && m.ch_path_m + 1e-9 >= best.ch_path_m);
        }
    }
}

#[test]
fn the_lexicographic_sorts_run_up_and_down_in_z() {
    let mut s = setup(room((1.0, 1.0), TABLE, ""));
    let mut map = plan(&mut s, "table", Feature::Sides).unwrap();
    // Three views at one stop, out of order: the sorts only reorder them.
    let v = map.stops[0].views[0];
    let at = |z: f64, y: f64| godhs_plan::View { ee: EePose { z, y, ..v.ee }, ..v };
    map.stops[0].views = vec![at(1.2, 0.0), at(0.4, 0.5), at(0.4, 0.1)];
    let zy = |stops: &[godhs_plan::Stop]| -> Vec<(f64, f64)> {
        stops[0].views.iter().map(|w| (w.ee.z, w.ee.y)).collect()
    };
    let up = map.ordered(EeOrder::Lexicographic, ChOrder::Generation);
    assert_eq!(zy(&up), [(0.4, 0.1), (0.4, 0.5), (1.2, 0.0)]);
    let down = map.ordered(EeOrder::LexicographicDown, ChOrder::Generation);
    assert_eq!(zy(&down), [(1.2, 0.0), (0.4, 0.5), (0.4, 0.1)]);
}

#[test]
fn a_carrier_boxed_in_is_seen_from_nowhere() {
    // A cabinet in the corner, walled in on its open sides by two wardrobes.
    let carriers = r#"
      {"id": "cab", "label": "cabinet", "room": "a", "pose": {"x": 0.35, "y": 0.35, "yaw_rad": 0.0},
       "size_m": [0.6, 0.6, 0.9], "openable": false, "features": ["top", "sides"]},
      {"id": "w1", "label": "wardrobe", "room": "a", "pose": {"x": 1.2, "y": 0.6, "yaw_rad": 0.0},
       "size_m": [1.0, 1.2, 2.0], "openable": false, "features": ["top"]},
      {"id": "w2", "label": "wardrobe", "room": "a", "pose": {"x": 0.4, "y": 1.3, "yaw_rad": 0.0},
       "size_m": [0.8, 1.0, 2.0], "openable": false, "features": ["top"]}"#;
    let mut s = setup(room((3.5, 3.0), carriers, ""));
    // Exploring never saw the cabinet behind the wardrobes: perception reports it here (as a
    // view from above would), and it is scanned from above, so the cloud is not empty.
    assert!(s.world.carrier_model("cab").is_none());
    let mut tracked = s.world.carriers.clone();
    tracked.push(s.sim.sighting(&"cab".into()).unwrap());
    s.world = SensedWorld::new(s.sim.map(), tracked, &s.sim.config().base, s.sim.trail());
    let model = s.world.carrier_model("cab").unwrap();
    let obs = s
        .sim
        .focused_scan(&"cab".into(), Some(&[godhs_scene::Point3::new(0.6, 0.6, 2.4)]))
        .unwrap();
    assert!(!obs.points.is_empty());
    let shape = s.world.own_shape(&model, Feature::Top);
    // Beyond the ring there is floor, but the 2 m wardrobes hide the cabinet's top from every
    // camera the arm can hold there: a typed reason with nothing seen, not a silent skip.
    let e = s
        .planner
        .plan(s.world.world(), &model, shape.clone(), &obs, Feature::Top, s.sim.start_pose())
        .unwrap_err();
    assert!(matches!(e, PlanError::NothingReachable { candidates: 0, .. }), "{e}");
    // Without the fallback tier, the ring alone has no free floor.
    let ring_only = Planner::new(
        &s.sim.config().spec(),
        PlanConfig { far_max_m: PlanConfig::default().chassis_max_m, ..PlanConfig::default() },
    )
    .unwrap();
    let e = ring_only
        .plan(s.world.world(), &model, shape, &obs, Feature::Top, s.sim.start_pose())
        .unwrap_err();
    assert!(matches!(e, PlanError::NoChassisPose { .. }), "{e}");
}

#[test]
fn a_carrier_whose_way_leaves_the_window_is_still_planned() {
    // A 10 m x 4 m room split by an 8 m shelf: the cabinet is 2.3 m from the start as the crow
    // flies, but the way round the shelf's end runs 7 m beyond the planner's window.
    let text = r#"{"format": "godhs-scene/1", "name": "split",
        "robot_start": {"x": 1.0, "y": 3.3, "yaw_rad": 0.0},
        "rooms": [{"id": "a", "type": "bedroom", "polygon": [[0,0],[10,0],[10,4],[0,4]]}],
        "doors": [],
        "carriers": [
          {"id": "cab", "label": "cabinet", "room": "a", "pose": {"x": 1.0, "y": 1.0, "yaw_rad": 0.0},
           "size_m": [0.6, 0.6, 0.8], "openable": false, "features": ["top", "sides"]},
          {"id": "shelf", "label": "shelf", "room": "a", "pose": {"x": 4.0, "y": 2.2, "yaw_rad": 0.0},
           "size_m": [8.0, 0.3, 2.0], "openable": false, "features": ["top"]}],
        "items": []}"#;
    let mut s = setup(scene_from_str(text, "split.json").unwrap());
    let model = s.world.carrier_model("cab").unwrap();
    let views = s.world.scan_viewpoints(&model);
    let obs = s.sim.focused_scan(&"cab".into(), Some(&views)).unwrap();
    let shape = s.world.own_shape(&model, Feature::Top);
    let start = s.sim.start_pose();
    let map = s.planner.plan(s.world.world(), &model, shape, &obs, Feature::Top, start).unwrap();
    assert!(!map.stops.is_empty());
    for st in &map.stops {
        // Every stop is on the cabinet's side of the shelf.
        assert!(st.base.y < 2.0, "{:?}", st.base);
    }
}

#[test]
fn a_carrier_against_walls_is_seen_from_its_free_sides() {
    let cab = r#"{"id": "cab", "label": "cabinet", "room": "a", "pose": {"x": 0.3, "y": 0.4, "yaw_rad": 0.0},
       "size_m": [0.5, 0.7, 0.9], "openable": false, "features": ["top", "sides"]}"#;
    let mut s = setup(room((3.0, 2.0), cab, ""));
    let map = plan(&mut s, "cab", Feature::Sides).unwrap();
    // The faces against the walls cannot be seen: coverage is partial and said so.
    assert!(!map.coverage_met && map.coverage > 0.2 && map.coverage < 0.95, "{}", map.coverage);
    for st in &map.stops {
        assert!(st.base.x > 0.55 || st.base.y > 0.75, "{:?}", st.base);
    }
}

#[test]
fn a_feature_out_of_the_arms_reach_is_a_typed_outcome() {
    // The top of a 2.1 m wardrobe: no camera the arm can hold is above it.
    let tall = r#"{"id": "w", "label": "wardrobe", "room": "a", "pose": {"x": 2.5, "y": 2.0, "yaw_rad": 0.0},
       "size_m": [0.6, 1.0, 2.1], "openable": false, "features": ["top", "sides"]}"#;
    let mut s = setup(room((1.0, 1.0), tall, ""));
    let e = plan(&mut s, "w", Feature::Top).unwrap_err();
    assert!(matches!(e, PlanError::NothingReachable { feature: Feature::Top, .. }), "{e}");
    // Under a low solid box (a futon, 0.28 m: no clearance under it) nothing can be seen.
    let low = r#"{"id": "b", "label": "futon", "room": "a", "pose": {"x": 2.5, "y": 2.0, "yaw_rad": 0.0},
       "size_m": [2.0, 1.4, 0.28], "openable": false, "features": ["top", "bottom"]}"#;
    let mut s = setup(room((0.6, 0.6), low, ""));
    let e = plan(&mut s, "b", Feature::Bottom).unwrap_err();
    assert!(matches!(e, PlanError::NothingReachable { feature: Feature::Bottom, .. }), "{e}");
}

#[test]
fn empty_and_degenerate_scans_are_typed_errors() {
    let s = setup(room((1.0, 1.0), TABLE, ""));
    let model = s.world.carrier_model("table").unwrap();
    let start = s.sim.start_pose();
    let empty = CarrierObservation {
        track: "table".into(),
        points: vec![],
        footprint_cells: vec![],
        resolution_m: 0.05,
    };
    let e =
        s.planner.plan(s.world.world(), &model, vec![], &empty, Feature::Top, start).unwrap_err();
    assert!(matches!(e, PlanError::Feature(FeatureError::EmptyCloud { .. })), "{e}");
    let nan = CarrierObservation {
        track: "table".into(),
        points: vec![[f64::NAN, 1.0, 0.7]],
        footprint_cells: vec![(1, 1)],
        resolution_m: 0.05,
    };
    let e = s.planner.plan(s.world.world(), &model, vec![], &nan, Feature::Top, start).unwrap_err();
    assert!(matches!(e, PlanError::Feature(FeatureError::Degenerate { .. })), "{e}");
    // A single point far from the carrier still plans or fails typed, never panics.
    let stray = CarrierObservation {
        track: "table".into(),
        points: vec![[40.0, 40.0, 0.7]],
        footprint_cells: vec![(900, 900)],
        resolution_m: 0.05,
    };
    let _ = s.planner.plan(s.world.world(), &model, vec![], &stray, Feature::Top, start);
}

#[test]
fn the_same_inputs_give_the_same_plan() {
    let a = plan(&mut setup(room((1.0, 1.0), TABLE, "")), "table", Feature::Sides).unwrap();
    let b = plan(&mut setup(room((1.0, 1.0), TABLE, "")), "table", Feature::Sides).unwrap();
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
}

#[test]
fn every_view_keeps_the_arm_clear_and_the_open_fridge_door_blocks_views_through_it() {
    let mut s = setup(room((2.5, 2.0), FRIDGE, ORANGE));
    let model = s.world.carrier_model("fridge").unwrap();
    // What the arm must keep clear of: the sensed solids and the fridge with its door open.
    let mut obstacles: Vec<godhs_robot::Solid> = s
        .world
        .world()
        .solids
        .iter()
        .filter(|o| o.owner != godhs_robot::Owner::Carrier(model.index))
        .cloned()
        .collect();
    obstacles.extend(s.world.own_shape(&model, Feature::Inside));
    let doors = godhs_robot::open_door_solids(model.index, &model.shape());
    assert_eq!(doors.len(), 2, "a 0.8 m fridge has two doors");
    obstacles.extend(doors.iter().cloned());
    let chain = s.sim.panda().chain().clone();
    let collisions = |planner: &Planner, map: &PoseMap| -> Vec<String> {
        map.stops
            .iter()
            .flat_map(|stop| stop.views.iter().map(move |v| (stop.base, v.joints)))
            .filter_map(|(base, q)| {
                planner.collision_model().collision(&chain, base, &q, &obstacles)
            })
            .map(|c| c.to_string())
            .collect()
    };
    let checked = plan(&mut s, "fridge", Feature::Inside).unwrap();
    assert!(checked.stats.ik_collisions > 0, "{:?}", checked.stats);
    assert_eq!(collisions(&s.planner, &checked), Vec::<String>::new());
    // Without the check, some kept views put the arm through the door or the fridge.
    let unchecked_planner = Planner::new(
        &s.sim.config().spec(),
        // The fallback tier off too: the fridge's inside is planned from the ring, as checked.
        PlanConfig {
            arm_collisions: false,
            far_max_m: PlanConfig::default().chassis_max_m,
            ..PlanConfig::default()
        },
    )
    .unwrap();
    let obs = s.sim.focused_scan(&"fridge".into(), Some(&s.world.scan_viewpoints(&model))).unwrap();
    let start = s.world.approach_pose(&model).unwrap();
    let shape = s.world.own_shape(&model, Feature::Inside);
    let unchecked = unchecked_planner
        .plan(s.world.world(), &model, shape, &obs, Feature::Inside, start)
        .unwrap();
    let hits = collisions(&unchecked_planner, &unchecked);
    assert!(hits.iter().any(|h| h.contains("carrier")), "{hits:?}");
    // The doors alone stand in the way of some of those views.
    let through_doors = unchecked
        .stops
        .iter()
        .flat_map(|stop| stop.views.iter().map(move |v| (stop.base, v.joints)))
        .filter(|(base, q)| {
            s.planner.collision_model().collision(&chain, *base, q, &doors).is_some()
        })
        .count();
    assert!(through_doors > 0, "{hits:?}");
}

#[test]
fn a_blocked_arm_motion_goes_through_home_and_an_unreachable_view_is_dropped() {
    use godhs_plan::{ArmGuard, Stop, View};
    use godhs_robot::HOME_JOINTS;
    use godhs_scene::Pose2;
    // The base faces the fridge 0.75 m in front of its centre.
    let mut s = setup(room((1.6, 2.0), FRIDGE, ""));
    let base = Pose2::new(1.6, 2.0, std::f64::consts::PI);
    let reach = |q1: f64| [q1, 0.6, 0.0, -0.7, 0.0, 1.3, 0.785];
    let view = |q: [f64; 7]| View {
        ee: godhs_plan::EePose::looking_at([0.0; 3], [1.0, 0.0, 0.0]),
        joints: q,
        covers: 1,
    };
    let model = s.world.carrier_model("fridge").unwrap();
    let chain = s.sim.panda().chain().clone();
    let solids = s.sim.world().arm_solids().to_vec();
    let guard =
        ArmGuard { model: s.planner.collision_model(), chain: &chain, solids: &solids, memo: None };
    let m = s.planner.collision_model();
    let clear =
        |a: &[f64; 7], b: &[f64; 7]| m.motion_collision(&chain, base, a, b, &solids).is_none();
    // Out to the left is clear by way of home; left to right straight sweeps through the
    // fridge; into the fridge is never clear.
    assert!(clear(&HOME_JOINTS, &reach(1.6)) && clear(&HOME_JOINTS, &reach(-1.6)));
    assert!(!clear(&reach(1.6), &reach(-1.6)));
    assert!(m.collision(&chain, base, &reach(0.0), &solids).is_some());
    let stops = [Stop { base, views: vec![view(reach(1.6)), view(reach(-1.6)), view(reach(0.0))] }];
    let mut taken = Vec::new();
    let run =
        godhs_plan::execute(&mut s.sim, &model, Feature::Sides, &stops, Some(guard), |_, _, at| {
            taken.push(at);
            false
        })
        .unwrap();
    assert_eq!(taken, [(0, 0), (0, 1)]);
    assert_eq!((run.views, run.detours, run.views_dropped), (2, 1, 1), "{run:?}");
    assert_eq!(s.sim.state().joints, HOME_JOINTS);
    // Without the guard the simulator's own check decides, and its refusals (the arm did not
    // move) are taken the same way: the sweep by way of home, the view into the fridge dropped
    // after the arm went home to try it, the arm home at the end.
    let refusals = |sim: &godhs_sim::Simulator| {
        sim.log().iter().filter(|e| e.action == "move_arm_refused").count()
    };
    let before = refusals(&s.sim);
    let run =
        godhs_plan::execute(&mut s.sim, &model, Feature::Sides, &stops, None, |_, _, _| false)
            .unwrap();
    assert_eq!((run.views, run.detours, run.views_dropped), (2, 2, 1), "{run:?}");
    assert_eq!(refusals(&s.sim) - before, 3);
    assert_eq!(s.sim.state().joints, HOME_JOINTS);
    // A guard whose obstacles miss the fridge (a sensed map that left it out) clears every
    // motion; the simulator refuses the same ones, with the same result.
    let blind =
        ArmGuard { model: s.planner.collision_model(), chain: &chain, solids: &[], memo: None };
    let run =
        godhs_plan::execute(&mut s.sim, &model, Feature::Sides, &stops, Some(blind), |_, _, _| {
            false
        })
        .unwrap();
    assert_eq!((run.views, run.detours, run.views_dropped), (2, 2, 1), "{run:?}");
    assert_eq!(s.sim.state().joints, HOME_JOINTS);
}

#[test]
fn an_execution_that_fails_midway_leaves_the_arm_home_and_the_carrier_closed() {
    let mut s = setup(room((3.0, 2.0), FRIDGE, ORANGE));
    let map = plan(&mut s, "fridge", Feature::Inside).unwrap();
    let planned = map.ordered(EeOrder::Shortest, ChOrder::Shortest);
    let model = s.world.carrier_model("fridge").unwrap();
    // The planned stop (the fridge opened there, its views taken), then a stop off the map.
    let off = godhs_scene::Pose2::new(40.0, 40.0, 0.0);
    let stops =
        vec![planned[0].clone(), godhs_plan::Stop { base: off, views: planned[0].views.clone() }];
    let mut views = 0;
    let e = execute(&mut s.sim, &model, Feature::Inside, &stops, None, |_, _, _| {
        views += 1;
        false
    })
    .unwrap_err();
    assert!(matches!(e, godhs_plan::ExecError::Nav(_)), "{e:?}");
    assert_eq!(views, planned[0].views.len());
    assert_eq!(s.sim.state().joints, godhs_robot::HOME_JOINTS);
    assert!(s.sim.world().open_carriers().is_empty(), "the fridge was left open");
    assert!(s.sim.log().iter().any(|e| e.action == "close"), "{:?}", s.sim.log());
}

#[test]
fn a_planner_with_a_cache_plans_exactly_what_one_without_plans_and_pays_once() {
    let mut s = setup(room((1.0, 1.0), TABLE, ""));
    let plain = plan(&mut s, "table", Feature::Top).unwrap();
    let cache = std::sync::Arc::new(godhs_plan::PlanCache::new());
    s.planner = s.planner.clone().with_cache(cache.clone());
    let first = plan(&mut s, "table", Feature::Top).unwrap();
    let after_first = cache.stats();
    let second = plan(&mut s, "table", Feature::Top).unwrap();
    let after_second = cache.stats();
    // Bit for bit: every stop, view, joint angle, distance and count.
    assert_eq!(format!("{plain:?}"), format!("{first:?}"));
    assert_eq!(format!("{plain:?}"), format!("{second:?}"));
    assert!(after_first.ik_misses > 0 && after_first.ik_hits == 0, "{after_first:?}");
    assert_eq!((after_first.plan_hits, after_first.plan_misses), (0, 1), "{after_first:?}");
    // The same problem again: the whole plan from the cache, nothing solved or looked up.
    assert_eq!((after_second.plan_hits, after_second.plan_misses), (1, 1), "{after_second:?}");
    assert_eq!(after_second.ik_misses, after_first.ik_misses, "the second plan solved nothing");
    assert_eq!(after_second.ik_hits, 0, "{after_second:?}");
    // Another start changes the plan's pose-dependent parts, never its answers' exactness.
    let model = s.world.carrier_model("table").unwrap();
    let views = s.world.scan_viewpoints(&model);
    let obs = s.sim.focused_scan(&"table".into(), Some(&views)).unwrap();
    let shape = s.world.own_shape(&model, Feature::Top);
    let elsewhere = s.sim.start_pose();
    let cached =
        s.planner.plan(s.world.world(), &model, shape.clone(), &obs, Feature::Top, elsewhere);
    let uncached = Planner::new(&s.sim.config().spec(), PlanConfig::default()).unwrap().plan(
        s.world.world(),
        &model,
        shape,
        &obs,
        Feature::Top,
        elsewhere,
    );
    assert_eq!(format!("{cached:?}"), format!("{uncached:?}"));
    // Another start is another problem: planned afresh.
    let after_elsewhere = cache.stats();
    assert_eq!(after_elsewhere.plan_misses, 2, "{after_elsewhere:?}");
}

#[test]
fn a_table_ringed_by_benches_is_seen_from_beyond_the_ring() {
    // A dining table boxed in by four low benches 0.85 m deep: no free floor lies within the
    // chassis ring (1.0 m of the table), but the top can be seen over the benches from farther.
    let carriers = r#"
      {"id": "table", "label": "dining table", "room": "a", "pose": {"x": 2.5, "y": 2.0, "yaw_rad": 0.0},
       "size_m": [1.2, 0.8, 0.75], "openable": false, "features": ["top", "sides"]},
      {"id": "bn", "label": "bench", "room": "a", "pose": {"x": 2.5, "y": 2.875, "yaw_rad": 0.0},
       "size_m": [2.9, 0.85, 0.45], "openable": false, "features": ["top"]},
      {"id": "bs", "label": "bench", "room": "a", "pose": {"x": 2.5, "y": 1.125, "yaw_rad": 0.0},
       "size_m": [2.9, 0.85, 0.45], "openable": false, "features": ["top"]},
      {"id": "bw", "label": "bench", "room": "a", "pose": {"x": 1.425, "y": 2.0, "yaw_rad": 0.0},
       "size_m": [0.85, 0.9, 0.45], "openable": false, "features": ["top"]},
      {"id": "be", "label": "bench", "room": "a", "pose": {"x": 3.575, "y": 2.0, "yaw_rad": 0.0},
       "size_m": [0.85, 0.9, 0.45], "openable": false, "features": ["top"]}"#;
    let mut s = setup(room((0.4, 0.4), carriers, ""));
    let map = plan(&mut s, "table", Feature::Top).unwrap();
    assert_eq!(map.stats.fallback, Some(godhs_plan::Fallback::NoRingPose), "{:?}", map.stats);
    assert!(map.stats.far_views > 0 && map.coverage > 0.5, "{} {:?}", map.coverage, map.stats);
    for st in &map.stops {
        assert!(s.sim.true_map().is_navigable(st.base.position()), "{st:?}");
        // Beyond the ring: more than 1.0 m from the table's box.
        let dx = ((st.base.x - 2.5).abs() - 0.6).max(0.0);
        let dy = ((st.base.y - 2.0).abs() - 0.4).max(0.0);
        assert!(dx.hypot(dy) > 1.0, "{st:?}");
    }
    // Without the fallback tier the same top has no chassis pose, as before.
    s.planner = Planner::new(
        &s.sim.config().spec(),
        PlanConfig { far_max_m: PlanConfig::default().chassis_max_m, ..PlanConfig::default() },
    )
    .unwrap();
    let e = plan(&mut s, "table", Feature::Top).unwrap_err();
    assert!(matches!(e, PlanError::NoChassisPose { .. }), "{e}");
}

/// The aimed view of `point` on `id`'s `feature`, reported from `from`, checked: the camera at
/// one of the aim's distances from the point and looking straight at it, far enough from
/// `from`, the arm's joints putting it there within their limits and clear of the look's
/// obstacles, the base on free floor. Returns the stop.
fn aimed(
    s: &mut Setup,
    id: &str,
    feature: Feature,
    point: [f64; 3],
    from: [f64; 3],
) -> godhs_plan::Stop {
    let model = s.world.carrier_model(id).unwrap();
    let shape = s.world.own_shape(&model, feature);
    let obstacles = s.planner.arm_obstacles(s.world.world(), &model, &shape, feature);
    let detector = godhs_robot::DetectorModel::preset("realistic").unwrap();
    let aim = godhs_plan::Aim { point, reported_from: from };
    let start = s.world.approach_pose(&model).unwrap();
    let stop = s
        .planner
        .aimed_view(s.world.world(), &model, shape, &obstacles, feature, aim, &detector, start)
        .unwrap();
    assert_eq!(stop.views.len(), 1);
    let v = &stop.views[0];
    let eye = v.ee.position();
    let d =
        ((eye[0] - point[0]).powi(2) + (eye[1] - point[1]).powi(2) + (eye[2] - point[2]).powi(2))
            .sqrt();
    assert!(godhs_plan::AIM_DISTANCES_M.iter().any(|a| (a - d).abs() < 1e-6), "{d}");
    let dir = v.ee.direction();
    let along = (0..3).map(|k| dir[k] * (point[k] - eye[k]) / d).sum::<f64>();
    assert!(along > 1.0 - 1e-9, "the camera looks {along} along the way to the point");
    let apart = (0..3).map(|k| (eye[k] - from[k]).powi(2)).sum::<f64>().sqrt();
    assert!(apart >= godhs_plan::AIM_APART_M, "{apart}");
    let hand = s.planner.ik().forward(&v.joints);
    let cam = arm_base_in_world(stop.base) * camera_from_hand(hand);
    assert!((cam.translation.vector - v.ee.camera().translation.vector).norm() <= 1e-3);
    assert!(cam.rotation.angle_to(&v.ee.camera().rotation) <= 1e-2);
    assert!(s.sim.panda().within_limits(&v.joints));
    let chain = s.sim.panda().chain().clone();
    let hit = s.planner.collision_model().collision(&chain, stop.base, &v.joints, &obstacles);
    assert!(hit.is_none(), "{hit:?}");
    assert!(s.sim.true_map().is_navigable(stop.base.position()), "{stop:?}");
    stop
}

#[test]
fn an_aimed_view_looks_straight_at_the_point_from_another_pose() {
    let mut s = setup(room((1.0, 1.0), TABLE, ""));
    let top = s.world.carrier_model("table").unwrap().to_world([0.1, 0.2, 0.76]);
    // Reported from the aim's first camera position (nearest, steepest, azimuth 0): that one
    // and those round it within the aim's spacing are left out.
    let (d, el) = (godhs_plan::AIM_DISTANCES_M[0], godhs_plan::AIM_ELEVATIONS_DEG[0].to_radians());
    let from = [top[0] + d * el.cos(), top[1], top[2] + d * el.sin()];
    let stop = aimed(&mut s, "table", Feature::Top, top, from);
    // The nearest distance and a steep view are reachable over an open table.
    let eye = stop.views[0].ee.position();
    assert!(eye[2] - top[2] > 0.3, "{eye:?}");
    // The same request, the same view.
    let again = aimed(&mut s, "table", Feature::Top, top, from);
    assert_eq!(format!("{stop:?}"), format!("{again:?}"));
}

#[test]
fn an_aimed_view_into_the_fridge_opens_it_and_sees_the_orange() {
    let mut s = setup(room((3.0, 2.0), FRIDGE, ORANGE));
    let orange = [0.4, 2.0, 0.9];
    // Reported from straight in front of the fridge's opening.
    let stop = aimed(&mut s, "fridge", Feature::Inside, orange, [1.3, 2.0, 0.9]);
    let model = s.world.carrier_model("fridge").unwrap();
    let front = model.pose.transform(godhs_scene::Point2::new(model.size_m[0] / 2.0, 0.0));
    assert!(stop.base.position().distance(front) <= godhs_robot::OPEN_REACH_M);
    let mut seen = false;
    let run = execute(&mut s.sim, &model, Feature::Inside, &[stop], None, |dets, _, _| {
        seen = dets.iter().any(|d| d.kind == DetectionKind::Item && d.label == "orange");
        seen
    })
    .unwrap();
    assert!(seen && run.views == 1, "{run:?}");
}

#[test]
fn a_point_no_camera_can_look_at_is_a_typed_outcome() {
    let s = setup(room((1.0, 1.0), TABLE, ""));
    let model = s.world.carrier_model("table").unwrap();
    let shape = s.world.own_shape(&model, Feature::Top);
    let obstacles = s.planner.arm_obstacles(s.world.world(), &model, &shape, Feature::Top);
    let detector = godhs_robot::DetectorModel::default();
    let start = s.world.approach_pose(&model).unwrap();
    // 3 m above the table: every camera position round it is above the arm's highest view.
    let high = model.to_world([0.0, 0.0, 3.0]);
    for point in [high, [f64::NAN, 2.0, 0.8]] {
        let aim = godhs_plan::Aim { point, reported_from: [0.0; 3] };
        let e = s.planner.aimed_view(
            s.world.world(),
            &model,
            shape.clone(),
            &obstacles,
            Feature::Top,
            aim,
            &detector,
            start,
        );
        assert!(
            matches!(e, Err(godhs_plan::AimError::NoView { positions: 0, .. })),
            "{point:?}: {e:?}"
        );
        assert!(e.unwrap_err().to_string().contains("no camera pose sees the point"));
    }
}

//! Simulator behaviour: determinism, typed outcomes for bad starts and unreachable goals, a
//! must-terminate world, camera visibility (frustum, range, occlusion, closed containers), noise,
//! actions and their time costs.

use godhs_robot::{camera_looking_at, DetectionKind};
use godhs_robot::{score_segmentation, segment_robot};
use godhs_scene::{scene_from_str, CarrierId, Point3, Scene};
use godhs_sim::NoiseConfig;
use godhs_sim::{ActionError, NavError, SimConfig, SimError, Simulator};

fn flat() -> Scene {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json"))
            .unwrap();
    scene_from_str(&text, "flat.json").unwrap()
}

/// Two rooms side by side; `door` adds a doorway between them; extra JSON for carriers/items.
fn two_rooms(door: bool, start: (f64, f64), carriers: &str, items: &str) -> Scene {
    let doors = if door {
        r#"[{"id": "d", "rooms": ["a", "b"], "center": [4, 1.5], "width_m": 1.0}]"#
    } else {
        "[]"
    };
    let text = format!(
        r#"{{"format": "godhs-scene/1", "name": "two rooms",
        "robot_start": {{"x": {}, "y": {}, "yaw_rad": 0.0}},
        "rooms": [{{"id": "a", "type": "kitchen", "polygon": [[0,0],[4,0],[4,3],[0,3]]}},
                  {{"id": "b", "type": "bedroom", "polygon": [[4,0],[8,0],[8,3],[4,3]]}}],
        "doors": {doors}, "carriers": [{carriers}], "items": [{items}]}}"#,
        start.0, start.1
    );
    scene_from_str(&text, "two-rooms.json").unwrap()
}

const FRIDGE: &str = r#"{"id": "fridge", "label": "fridge", "room": "a", "pose": {"x": 0.5, "y": 1.5, "yaw_rad": 0.0},
    "size_m": [0.7, 0.8, 1.8], "openable": true, "features": ["top", "sides", "inside"]}"#;
const ORANGE: &str = r#"{"id": "orange", "label": "orange", "carrier": "fridge", "feature": "inside", "position": [0.5, 1.5, 1.0]}"#;

#[test]
fn same_seed_same_log_byte_for_byte() {
    let mut cfg = SimConfig {
        noise: NoiseConfig {
            miss_probability: 0.2,
            miss_per_m: 0.05,
            confusion_probability: 0.1,
            ..Default::default()
        },
        ..Default::default()
    };
    cfg.lidar.range_noise_m = 0.01;
    let run = |seed| {
        let mut sim = Simulator::new(flat(), cfg, seed).unwrap();
        sim.explore();
        let cam = camera_looking_at(Point3::new(-4.2, -4.5, 1.2), Point3::new(-5.5, -4.5, 1.0));
        let dets = sim.detect_from(&cam);
        (sim.log_jsonl(), format!("{dets:?}"), format!("{:?}", sim.seen_carriers()))
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3).0, run(4).0, "noise must depend on the seed");
}

#[test]
fn the_flat_is_explored_and_segmented() {
    let mut sim = Simulator::new(flat(), SimConfig::default(), 0).unwrap();
    let report = sim.explore();
    assert!(report.coverage >= 0.98, "{report:?}");
    let seg = segment_robot(&sim);
    let score = score_segmentation(&sim.scene().layout().rooms, &seg);
    assert_eq!(score.found_rooms, 7);
    assert!(score.mean_iou > 0.85, "{score:?}");
    let kitchen = seg.rooms.iter().find(|r| r.objects.iter().any(|o| o.label == "fridge")).unwrap();
    assert!(kitchen.objects.iter().any(|o| o.label == "oven"));
    assert!(!kitchen.objects.iter().any(|o| o.label == "bed"));
}

#[test]
fn exploring_step_by_step_is_exploring_to_completion() {
    use godhs_robot::{ExploreStep, Robot};
    let scene = two_rooms(true, (2.0, 1.5), FRIDGE, ORANGE);
    let mut whole = Simulator::new(scene.clone(), SimConfig::default(), 5).unwrap();
    let report = whole.explore();
    let mut steps = Simulator::new(scene, SimConfig::default(), 5).unwrap();
    let mut goals = 0;
    let end = loop {
        match steps.explore_step() {
            ExploreStep::Drove { travel, .. } => {
                assert!(travel.length_m >= 0.0 && travel.time_s >= 0.0);
                goals += 1;
            }
            ExploreStep::Finished(end) => break end,
        }
    };
    assert_eq!((end, goals), (report.outcome, report.goals));
    assert_eq!(steps.log_jsonl(), whole.log_jsonl());
    assert_eq!(steps.map().states(), whole.map().states());
    // The robot's own view of exploration knows no reachable floor; the simulator's does.
    let mut own =
        Simulator::new(two_rooms(true, (2.0, 1.5), FRIDGE, ORANGE), SimConfig::default(), 5)
            .unwrap();
    let mine = godhs_robot::explore_to_completion(&mut own);
    assert_eq!((mine.goals, mine.coverage, mine.reachable_free_m2), (report.goals, 0.0, 0.0));
    // A view from a pose the camera is not at: the simulator renders it, costing nothing.
    let cam =
        godhs_robot::camera_looking_at(Point3::new(2.0, 1.5, 1.2), Point3::new(0.5, 1.5, 1.0));
    let t = Robot::time_s(&own);
    assert!(Robot::look_from(&mut own, &cam).unwrap().iter().any(|d| d.label == "fridge"));
    assert_eq!(Robot::time_s(&own), t);
}

#[test]
fn a_world_without_doors_terminates_and_stays_in_its_room() {
    let mut sim =
        Simulator::new(two_rooms(false, (2.0, 1.5), "", ""), SimConfig::default(), 0).unwrap();
    let report = sim.explore();
    assert_eq!(report.outcome, godhs_sim::ExploreOutcome::Complete);
    assert!(report.coverage >= 0.98);
    assert!(report.reachable_free_m2 < 12.0);
    assert_eq!(segment_robot(&sim).rooms.len(), 1);
    let err = sim.navigate_to(godhs_scene::Pose2::new(6.0, 1.5, 0.0)).unwrap_err();
    assert!(matches!(err, NavError::Unreachable { .. }), "{err}");
}

#[test]
fn a_start_with_no_free_floor_is_a_typed_error() {
    let text = r#"{"format": "godhs-scene/1", "name": "closet", "robot_start": {"x": 0.3, "y": 0.3, "yaw_rad": 0},
        "rooms": [{"id": "c", "type": "closet", "polygon": [[0,0],[0.6,0],[0.6,0.6],[0,0.6]]}], "carriers": []}"#;
    match Simulator::new(scene_from_str(text, "closet.json").unwrap(), SimConfig::default(), 0) {
        Err(SimError::StartBlocked { .. }) => {}
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("a closet smaller than the robot was accepted"),
    }
}

#[test]
fn a_start_inside_furniture_is_moved_and_logged() {
    let table = r#"{"id": "t", "label": "table", "room": "a", "pose": {"x": 2.0, "y": 1.5, "yaw_rad": 0.0},
        "size_m": [0.6, 0.6, 0.75], "openable": false, "features": ["top"]}"#;
    let sim =
        Simulator::new(two_rooms(true, (2.0, 1.5), table, ""), SimConfig::default(), 0).unwrap();
    assert_eq!(sim.log()[0].action, "start_adjusted");
    assert!(sim.true_map().is_navigable(sim.start_pose().position()));
}

#[test]
fn a_carrier_blocking_the_doorway_makes_the_other_room_unreachable() {
    let block = r#"{"id": "wardrobe", "label": "wardrobe", "room": "b", "pose": {"x": 4.4, "y": 1.5, "yaw_rad": 0.0},
        "size_m": [0.6, 1.4, 2.0], "openable": true, "features": ["inside"]}"#;
    let mut sim =
        Simulator::new(two_rooms(true, (2.0, 1.5), block, ""), SimConfig::default(), 0).unwrap();
    let report = sim.explore();
    assert_eq!(report.outcome, godhs_sim::ExploreOutcome::Complete);
    let err = sim.navigate_to(godhs_scene::Pose2::new(6.5, 1.5, 0.0)).unwrap_err();
    assert!(matches!(err, NavError::Unreachable { .. }), "{err}");
    let err = sim.navigate_to(godhs_scene::Pose2::new(4.4, 1.5, 0.0)).unwrap_err();
    assert!(matches!(err, NavError::GoalBlocked { .. }), "{err}");
    let err = sim.navigate_to(godhs_scene::Pose2::new(f64::NAN, 1.5, 0.0)).unwrap_err();
    assert_eq!(err, NavError::NotFinite);
}

#[test]
fn a_closed_fridge_hides_the_orange_until_opened() {
    let mut sim =
        Simulator::new(two_rooms(true, (1.6, 1.5), FRIDGE, ORANGE), SimConfig::default(), 0)
            .unwrap();
    let cam = camera_looking_at(Point3::new(1.6, 1.5, 1.2), Point3::new(0.5, 1.5, 1.0));
    let items =
        |d: &[godhs_robot::Detection]| d.iter().filter(|d| d.kind == DetectionKind::Item).count();
    assert_eq!(items(&sim.detect_from(&cam)), 0);
    assert!(sim
        .detect_from(&cam)
        .iter()
        .any(|d| d.label == "fridge" && d.track.as_deref() == Some("fridge")));
    sim.set_open(&CarrierId::from("fridge"), true).unwrap();
    let dets = sim.detect_from(&cam);
    let orange = dets
        .iter()
        .find(|d| d.kind == DetectionKind::Item)
        .expect("the orange is seen once the fridge is open");
    assert_eq!(orange.label, "orange");
    assert!(orange.track.is_none(), "items carry no ids");
    // Out of range, behind the camera, or behind a wall: not seen.
    let far = camera_looking_at(Point3::new(3.9, 1.5, 1.2), Point3::new(0.5, 1.5, 1.0));
    assert_eq!(items(&sim.detect_from(&far)), 0);
    let away = camera_looking_at(Point3::new(1.6, 1.5, 1.2), Point3::new(3.0, 1.5, 1.0));
    assert_eq!(items(&sim.detect_from(&away)), 0);
}

#[test]
fn full_miss_noise_hides_everything() {
    let cfg = SimConfig {
        noise: NoiseConfig { miss_probability: 1.0, ..Default::default() },
        ..Default::default()
    };
    let mut sim = Simulator::new(two_rooms(true, (1.6, 1.5), FRIDGE, ORANGE), cfg, 1).unwrap();
    sim.set_open(&CarrierId::from("fridge"), true).unwrap();
    let cam = camera_looking_at(Point3::new(1.6, 1.5, 1.2), Point3::new(0.5, 1.5, 1.0));
    assert!(sim.detect_from(&cam).is_empty());
}

#[test]
fn opening_needs_an_openable_carrier_in_reach() {
    let table = r#"{"id": "t", "label": "table", "room": "b", "pose": {"x": 6.0, "y": 1.5, "yaw_rad": 0.0},
        "size_m": [0.6, 0.6, 0.75], "openable": false, "features": ["top"]}"#;
    let carriers = format!("{FRIDGE}, {table}");
    let mut sim =
        Simulator::new(two_rooms(true, (3.0, 1.5), &carriers, ORANGE), SimConfig::default(), 0)
            .unwrap();
    assert!(matches!(
        sim.set_open(&CarrierId::from("fridge"), true),
        Err(ActionError::OutOfReach { .. })
    ));
    assert!(matches!(sim.set_open(&CarrierId::from("t"), true), Err(ActionError::NotOpenable(_))));
    assert!(matches!(
        sim.set_open(&CarrierId::from("nope"), true),
        Err(ActionError::UnknownCarrier(_))
    ));
    let t0 = sim.time_s();
    sim.navigate_to(godhs_scene::Pose2::new(1.6, 1.5, std::f64::consts::PI)).unwrap();
    assert!(sim.time_s() > t0);
    let t1 = sim.time_s();
    sim.set_open(&CarrierId::from("fridge"), true).unwrap();
    assert!((sim.time_s() - t1 - sim.config().time.open_close_s).abs() < 1e-9);
}

#[test]
fn arm_moves_respect_limits_and_cost_time() {
    let mut sim = Simulator::new(flat(), SimConfig::default(), 0).unwrap();
    let mut q = godhs_robot::HOME_JOINTS;
    q[3] = 0.5; // joint 4 must stay below -0.0698
    assert!(matches!(sim.move_arm(q), Err(ActionError::JointLimit { joint: 3, .. })));
    let mut q = godhs_robot::HOME_JOINTS;
    q[0] = 1.0;
    let t = sim.move_arm(q).unwrap();
    // 1 rad at half of 2.175 rad/s.
    assert!((t - 1.0 / (2.175 * 0.5)).abs() < 1e-9, "{t}");
    let cam = sim.camera_pose();
    assert!(cam.translation.vector.z > 0.6, "the camera is above the arm's mount");
}

#[test]
fn focused_scan_returns_the_visible_surface_and_footprint() {
    let mut sim =
        Simulator::new(two_rooms(true, (1.8, 1.5), FRIDGE, ORANGE), SimConfig::default(), 0)
            .unwrap();
    let obs = sim.focused_scan(&CarrierId::from("fridge"), None).unwrap();
    assert!(obs.points.len() > 100, "{} points", obs.points.len());
    // Only the front (+x) face and the top are visible from in front of it.
    assert!(obs.points.iter().all(|p| p[0] >= 0.5 - 0.35 - 1e-6));
    assert!(
        obs.points.iter().any(|p| (p[2] - 1.8).abs() < 1e-6),
        "the top is seen from 1.4 m? {}",
        obs.points.len()
    );
    assert!(!obs.footprint_cells.is_empty());
    assert!(matches!(
        sim.focused_scan(&CarrierId::from("x"), None),
        Err(ActionError::UnknownCarrier(_))
    ));
}

#[test]
fn items_are_reported_during_exploration_only_when_switched_on() {
    let scene = || {
        two_rooms(
            true,
            (2.0, 1.5),
            r#"{"id": "t", "label": "table", "room": "a", "pose": {"x": 1.0, "y": 1.0, "yaw_rad": 0.0},
        "size_m": [0.6, 0.6, 0.75], "openable": false, "features": ["top"]}"#,
            r#"{"id": "cup", "label": "cup", "carrier": "t", "feature": "top", "position": [1.0, 1.0, 0.8]}"#,
        )
    };
    let mut sim = Simulator::new(scene(), SimConfig::default(), 0).unwrap();
    sim.explore();
    assert!(sim.seen_items().is_empty());
    let cfg = SimConfig {
        items_only_in_inspection: godhs_sim::ItemsOnlyInInspection(false),
        ..Default::default()
    };
    let mut sim = Simulator::new(scene(), cfg, 0).unwrap();
    sim.explore();
    assert_eq!(sim.seen_items().len(), 1);
    assert_eq!(sim.seen_items()[0].label, "cup");
}

/// The cells where the sensed floor ([`godhs_robot::navigable`], what the searcher and
/// the planner use) lets the base stand, and how many of them the truth blocks.
fn sensed_against_truth(sim: &Simulator) -> (usize, usize) {
    use godhs_robot::Robot;
    let nav = godhs_robot::navigable(sim.map(), &sim.carriers(), &sim.config().base, sim.trail());
    let truth = &sim.true_map().navigable;
    let standing = nav.iter().filter(|n| **n).count();
    let blocked = nav.iter().zip(truth).filter(|(n, t)| **n && !**t).count();
    (standing, blocked)
}

#[test]
fn where_the_sensed_floor_lets_the_base_stand_the_truth_does_too() {
    let mut sim = Simulator::new(flat(), SimConfig::default(), 0).unwrap();
    sim.explore();
    let (standing, blocked) = sensed_against_truth(&sim);
    let truth = sim.true_map().navigable.iter().filter(|n| **n).count();
    assert_eq!(blocked, 0, "{blocked} of {standing} sensed-navigable cells are blocked in truth");
    // Conservative, not empty: most of the true floor is usable.
    assert!(standing as f64 >= 0.9 * truth as f64, "{standing} of {truth}");
}

#[test]
fn the_arm_does_not_move_into_the_furniture() {
    use godhs_robot::HOME_JOINTS;
    use godhs_scene::Pose2;
    // The base faces a fridge 0.75 m in front of its centre.
    let mut sim =
        Simulator::new(two_rooms(false, (1.6, 1.5), FRIDGE, ""), SimConfig::default(), 0).unwrap();
    sim.navigate_to(Pose2::new(1.6, 1.5, std::f64::consts::PI)).unwrap();
    let reach = |q1: f64| [q1, 0.6, 0.0, -0.7, 0.0, 1.3, 0.785];
    let (t, before) = (sim.time_s(), sim.state());
    let e = sim.move_arm(reach(0.0)).unwrap_err();
    assert!(matches!(e, ActionError::Collision(_)), "{e}");
    assert!(e.to_string().contains("carrier 0"), "{e}");
    // Nothing moved, no time passed, and the refusal is in the log.
    assert_eq!((sim.state(), sim.time_s()), (before, t));
    assert_eq!(sim.log().last().map(|l| l.action.as_str()), Some("move_arm_refused"));
    // Reaching out sideways is fine; swinging from one side to the other sweeps through the
    // fridge and is refused though both ends are clear; going back home is fine.
    let turned = |q1: f64| {
        let mut q = HOME_JOINTS;
        q[0] = q1;
        q
    };
    assert!(sim.move_arm(turned(1.6)).is_ok());
    assert!(sim.move_arm(reach(1.6)).is_ok());
    let e = sim.move_arm(reach(-1.6)).unwrap_err();
    assert!(matches!(e, ActionError::Collision(_)), "{e}");
    assert_eq!(sim.state().joints, reach(1.6));
    assert!(sim.move_arm(turned(1.6)).is_ok());
    assert!(sim.move_arm(HOME_JOINTS).is_ok());
}

#[test]
fn a_noisier_preset_misses_more_and_reports_ghosts_and_similar_labels() {
    use godhs_robot::DetectorModel;
    use std::collections::BTreeMap;
    use std::sync::Arc;
    // The open fridge's orange, from 1.1 m: how often each preset reports it over many views.
    let seen = |preset: &str| {
        let cfg = SimConfig { noise: DetectorModel::preset(preset).unwrap(), ..Default::default() };
        let mut sim = Simulator::new(two_rooms(true, (1.6, 1.5), FRIDGE, ORANGE), cfg, 7).unwrap();
        let table: BTreeMap<String, Vec<String>> =
            [("orange".to_owned(), vec!["tangerine".to_owned()])].into_iter().collect();
        sim = sim.with_similar_labels(Arc::new(table));
        sim.set_open(&CarrierId::from("fridge"), true).unwrap();
        let cam = camera_looking_at(Point3::new(1.6, 1.5, 1.2), Point3::new(0.5, 1.5, 1.0));
        let (mut oranges, mut others) = (0, 0);
        for _ in 0..400 {
            for d in sim.detect_from(&cam).iter().filter(|d| d.kind == DetectionKind::Item) {
                if d.label == "orange" && (d.position[0] - 0.5).abs() < 0.3 {
                    oranges += 1;
                } else {
                    assert!(d.label == "tangerine" || d.label == "orange", "{d:?}");
                    others += 1;
                }
            }
        }
        (oranges, others)
    };
    let (none, realistic, harsh) = (seen("none"), seen("realistic"), seen("harsh"));
    assert_eq!(none, (400, 0), "the perfect detector sees it every time and nothing else");
    assert!(realistic.0 < 400 && harsh.0 < realistic.0, "{realistic:?} {harsh:?}");
    assert!(harsh.1 > 0, "confusions and false detections appear: {harsh:?}");
}

#[test]
fn a_views_draws_do_not_depend_on_the_views_before_it() {
    use godhs_robot::DetectorModel;
    let cfg = SimConfig { noise: DetectorModel::preset("harsh").unwrap(), ..Default::default() };
    let eyes = [(-4.2, -4.5), (-4.0, -4.2), (-4.4, -4.8)];
    let cams: Vec<_> = eyes
        .iter()
        .map(|&(x, y)| camera_looking_at(Point3::new(x, y, 1.2), Point3::new(-5.5, -4.5, 1.0)))
        .collect();
    // Twenty rounds over the three poses, with or without other views first.
    let rounds = |detour: bool| {
        let mut sim = Simulator::new(flat(), cfg, 11).unwrap();
        if detour {
            let other = camera_looking_at(Point3::new(2.0, 1.0, 1.2), Point3::new(3.0, 1.0, 0.8));
            for _ in 0..7 {
                sim.detect_from(&other);
            }
        }
        (0..20).map(|_| cams.iter().map(|c| sim.detect_from(c)).collect::<Vec<_>>()).collect()
    };
    let plain: Vec<Vec<_>> = rounds(false);
    assert_eq!(format!("{plain:?}"), format!("{:?}", rounds(true)));
    // The same pose seen again draws anew.
    let first: Vec<_> = plain.iter().map(|r| format!("{:?}", r[0])).collect();
    assert!(first.iter().any(|f| *f != first[0]), "repeated views must not repeat their draws");
}

#[test]
fn an_items_draws_do_not_depend_on_what_else_is_in_view() {
    use godhs_robot::DetectorModel;
    // An apple on the fridge's top stays in view; the orange inside shows only when it is
    // open. The apple's reports are the same either way.
    let apple = r#"{"id": "apple", "label": "apple", "carrier": "fridge", "feature": "top", "position": [0.5, 1.5, 1.85]}"#;
    let items = format!("{ORANGE}, {apple}");
    let cfg = SimConfig { noise: DetectorModel::preset("harsh").unwrap(), ..Default::default() };
    let cam = camera_looking_at(Point3::new(1.6, 1.5, 2.2), Point3::new(0.5, 1.5, 1.4));
    let apples = |open: bool| {
        let mut sim = Simulator::new(two_rooms(true, (1.6, 1.5), FRIDGE, &items), cfg, 5).unwrap();
        sim.set_open(&CarrierId::from("fridge"), open).unwrap();
        let mut oranges = 0;
        let mut seen = Vec::new();
        for _ in 0..60 {
            let dets = sim.detect_from(&cam);
            oranges += dets.iter().filter(|d| d.label == "orange" && d.position[2] < 1.5).count();
            let near = |d: &&godhs_robot::Detection| {
                d.kind == DetectionKind::Item && (d.position[2] - 1.85).abs() < 0.2
            };
            seen.push(format!("{:?}", dets.iter().filter(near).collect::<Vec<_>>()));
        }
        (oranges, seen)
    };
    let (closed, open) = (apples(false), apples(true));
    assert_eq!(closed.0, 0);
    assert!(open.0 > 0, "the open fridge shows the orange");
    assert_eq!(closed.1, open.1);
    assert!(closed.1.iter().any(|s| s != "[]") && closed.1.iter().any(|s| s == "[]"));
}

#[test]
fn a_detector_seed_redraws_the_noise_and_zero_keeps_the_default_draw() {
    use godhs_robot::DetectorModel;
    let cfg = SimConfig { noise: DetectorModel::preset("harsh").unwrap(), ..Default::default() };
    let cam = camera_looking_at(Point3::new(-4.2, -4.5, 1.2), Point3::new(-5.5, -4.5, 1.0));
    let draws = |detector_seed: Option<u64>| {
        let mut sim = Simulator::new(flat(), cfg, 3).unwrap();
        if let Some(d) = detector_seed {
            sim.set_detector_seed(d);
        }
        format!("{:?}", (0..30).map(|_| sim.detect_from(&cam)).collect::<Vec<_>>())
    };
    assert_eq!(draws(None), draws(Some(0)));
    assert_eq!(draws(Some(1)), draws(Some(1)));
    assert_ne!(draws(None), draws(Some(1)));
    assert_ne!(draws(Some(1)), draws(Some(2)));
}

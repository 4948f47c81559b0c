//! Import of the hand-written ProcTHOR-format fixture (`tests/fixtures/procthor-mini.jsonl`):
//! axes, yaw, doors, open passages, sizes and the feature rule.

use std::path::Path;

use godhs_scene::{import_house, AssetDatabase};
use godhs_scene::{DoorKind, Feature, SceneError};

fn db() -> AssetDatabase {
    AssetDatabase::load(Path::new("tests/fixtures/assets-mini.json")).unwrap()
}

fn mini() -> godhs_scene::Scene {
    import_house(Path::new("tests/fixtures/procthor-mini.jsonl"), 0, &db()).unwrap().0
}

#[test]
fn counts_match_the_house() {
    let (scene, _, report) =
        import_house(Path::new("tests/fixtures/procthor-mini.jsonl"), 0, &db()).unwrap();
    assert_eq!(scene.layout().rooms.len(), 3);
    assert_eq!(scene.layout().carriers.len(), 6);
    assert_eq!(scene.ground_truth().items.len(), 6);
    assert_eq!(report.carriers_sized_by_rule, 2);
    assert_eq!(report.items_sized_by_rule, 1);
    assert_eq!(
        scene.ground_truth().room_types.values().cloned().collect::<Vec<_>>(),
        ["Kitchen", "LivingRoom", "Bedroom"]
    );
}

#[test]
fn y_up_becomes_z_up_and_yaw_points_out_of_the_front() {
    let s = mini();
    let fridge = s.layout().carriers.iter().find(|c| c.label == "Fridge").unwrap();
    // ProcTHOR (x 0.4, z 1.5), rotated 90 degrees: its front faces +x, into the kitchen.
    assert!((fridge.pose.x - 0.4).abs() < 1e-9 && (fridge.pose.y - 1.5).abs() < 1e-9);
    assert!(fridge.pose.yaw_rad.abs() < 1e-9);
    // Box (x 0.8, y 1.8, z 0.7) becomes depth 0.7, width 0.8, height 1.8; centre y 0.9 -> floor.
    assert_eq!(fridge.size_m, [0.7, 0.8, 1.8]);
    assert!(fridge.elevation_m.abs() < 1e-9);
    assert!(fridge.openable);
    let start = s.layout().robot_start;
    assert!((start.x - 5.0).abs() < 1e-9 && (start.y - 2.0).abs() < 1e-9);
    // Agent rotation 270 degrees: facing ProcTHOR -x, our yaw pi.
    assert!((start.yaw_rad.abs() - std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn doors_passages_and_exterior_doors() {
    let s = mini();
    let doors = &s.layout().doors;
    assert_eq!(doors.len(), 4);
    let d12 = doors.iter().find(|d| d.id.as_str() == "door|1|2").unwrap();
    assert!((d12.center.x - 4.0).abs() < 1e-9 && (d12.center.y - 1.5).abs() < 1e-9);
    assert!((d12.width_m - 1.0).abs() < 1e-9);
    let outside = doors.iter().find(|d| d.id.as_str() == "door|0|1").unwrap();
    assert_eq!(outside.rooms.len(), 1);
    let open: Vec<_> = doors.iter().filter(|d| d.kind == DoorKind::OpenPassage).collect();
    assert_eq!(open.len(), 1);
    assert_eq!(open[0].rooms.iter().map(|r| r.as_str()).collect::<Vec<_>>(), ["room|2", "room|3"]);
    // The two copies of every shared wall are merged.
    let shared = s.layout().walls.iter().filter(|w| w.rooms.len() == 2).count();
    assert_eq!(shared, 3);
}

#[test]
fn features_follow_the_documented_rule() {
    let s = mini();
    let feature =
        |id: &str| s.ground_truth().items.iter().find(|i| i.id.as_str() == id).unwrap().feature;
    assert_eq!(feature("Apple|1|1"), Feature::Inside);
    assert_eq!(feature("ObjaAvocado|1|2"), Feature::Top);
    assert_eq!(feature("Mug|1|4"), Feature::Top);
    assert_eq!(feature("BaseballBat|2|1"), Feature::Sides);
    assert_eq!(feature("Book|2|2"), Feature::Bottom);
    assert_eq!(feature("Pillow|3|2"), Feature::Top);
}

#[test]
fn unknown_assets_are_sized_by_rule() {
    let s = mini();
    let painting = s.layout().carriers.iter().find(|c| c.label == "ObjaPainting").unwrap();
    assert_eq!(painting.size_m, [0.08, 0.6, 0.6]);
    assert!((painting.elevation_m - 1.3).abs() < 1e-9);
    assert_eq!(painting.features.iter().collect::<Vec<_>>(), [Feature::Sides]);
    let bucket = s.layout().carriers.iter().find(|c| c.label == "ObjaBucket").unwrap();
    assert!((bucket.size_m[2] - 0.4).abs() < 1e-9);
    let avocado = s.ground_truth().items.iter().find(|i| i.label == "ObjaAvocado").unwrap();
    assert!((avocado.size_m[2] - 0.1).abs() < 1e-6, "{:?}", avocado.size_m);
}

#[test]
fn index_skips_blank_lines_and_out_of_range_says_how_many() {
    let (scene, _, _) =
        import_house(Path::new("tests/fixtures/procthor-mini.jsonl"), 1, &db()).unwrap();
    assert_eq!(scene.name(), "procthor-procthor-mini-1");
    let err = import_house(Path::new("tests/fixtures/procthor-mini.jsonl"), 5, &db()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("no house at index 5") && msg.contains("holds 2 houses"), "{msg}");
    assert!(matches!(err, SceneError::Parse { .. }));
}

#[test]
fn a_corrupt_line_names_file_line_and_path() {
    let dir = std::env::temp_dir().join(format!("godhs-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.jsonl");
    let good = std::fs::read_to_string("tests/fixtures/procthor-mini.jsonl").unwrap();
    let first = good.lines().next().unwrap();
    std::fs::write(&path, format!("{first}\n{}\n", &first[..first.len() / 2])).unwrap();
    let err = import_house(&path, 1, &db()).unwrap_err().to_string();
    assert!(err.contains("bad.jsonl:2:"), "{err}");
    assert!(err.contains("truncated"), "{err}");
    std::fs::write(&path, first.replace("\"roomType\":\"Kitchen\"", "\"roomType\":7")).unwrap();
    let err = import_house(&path, 0, &db()).unwrap_err().to_string();
    assert!(err.contains("/rooms/0/roomType"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_carriers_features_come_from_its_structure_and_items_elsewhere_go_to_the_nearest() {
    use godhs_scene::{structural_features, unit_for};
    // A desk offers no inside, whatever lies in it: an item between its top and the floor is
    // found through the floor under it.
    let desk = structural_features(0.0, false, "Desk");
    assert!(!desk.contains(Feature::Inside) && desk.contains(Feature::Bottom));
    assert_eq!(unit_for(Feature::Inside, desk), Feature::Bottom);
    // A raised carrier offers only its sides (elevation 0.3 m: no top within reach, no floor).
    let raised = structural_features(0.3, false, "Desk");
    assert_eq!(raised.iter().collect::<Vec<_>>(), [Feature::Sides]);
    assert_eq!(unit_for(Feature::Top, raised), Feature::Sides);
    assert_eq!(unit_for(Feature::Inside, raised), Feature::Sides);
    // What a carrier offers is kept.
    let fridge = structural_features(0.0, true, "Fridge");
    assert_eq!(unit_for(Feature::Inside, fridge), Feature::Inside);
    let s = mini();
    for c in &s.layout().carriers {
        assert_eq!(
            c.features,
            structural_features(c.elevation_m, c.openable, &c.label),
            "{}",
            c.id
        );
    }
    for i in &s.ground_truth().items {
        let c = s.layout().carrier(&i.carrier).unwrap();
        assert!(c.features.contains(i.feature), "{}", i.id);
    }
}

//! Dataset tests against the real ProcTHOR houses in `../shared` (ignored by default; run with
//! `scripts/dataset-tests`, which passes `--ignored`). They fail loudly when the data is missing.
//! Set `GODHS_SHARED` to use another copy of `shared/`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use godhs_scene::{house_to_raw, import_house, AssetDatabase};
use godhs_scene::{validate, Feature};

fn shared() -> PathBuf {
    let dir = std::env::var_os("GODHS_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let houses = dir.join("data/procthor/houses-val.jsonl");
    assert!(
        houses.exists(),
        "dataset tests need the shared data: {} is missing (set GODHS_SHARED to the shared/ folder)",
        houses.display()
    );
    dir
}

fn assets() -> AssetDatabase {
    let path = shared().join("data/procthor/asset-database.json");
    let db = AssetDatabase::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(db.len() > 1000, "the asset database looks wrong: {} assets", db.len());
    db
}

#[test]
#[ignore = "needs ../shared; run scripts/dataset-tests"]
fn every_procthor_house_imports_validates_and_keeps_its_counts() {
    let db = assets();
    let (mut rooms, mut carriers, mut items) = (0, 0, 0);
    let mut per_feature: BTreeMap<Feature, usize> = BTreeMap::new();
    let (mut sized_c, mut sized_i, mut houses) = (0, 0, 0);
    for split in ["train", "val"] {
        let (mut off_items, mut off_carriers) = (0, 0);
        let path = shared().join(format!("data/procthor/houses-{split}.jsonl"));
        let text = std::fs::read_to_string(&path).unwrap();
        for (index, line) in text.lines().filter(|l| !l.trim().is_empty()).enumerate() {
            // Independent count straight from the raw JSON.
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            let n_rooms = v["rooms"].as_array().unwrap().len();
            let objects = v["objects"].as_array().unwrap();
            let n_children: usize =
                objects.iter().map(|o| o["children"].as_array().map_or(0, Vec::len)).sum();
            let (scene, _, report) = import_house(&path, index, &db)
                .unwrap_or_else(|e| panic!("{split} house {index} failed to import: {e}"));
            assert_eq!(scene.layout().rooms.len(), n_rooms, "{split} {index}: rooms");
            assert_eq!(scene.layout().carriers.len(), objects.len(), "{split} {index}: carriers");
            assert_eq!(scene.ground_truth().items.len(), n_children, "{split} {index}: items");
            for i in &scene.ground_truth().items {
                *per_feature.entry(i.feature).or_default() += 1;
            }
            rooms += n_rooms;
            carriers += objects.len();
            items += n_children;
            sized_c += report.carriers_sized_by_rule;
            sized_i += report.items_sized_by_rule;
            off_items += report.items_off_unit;
            off_carriers += report.carriers_with_items_off_unit;
            houses += 1;
            // A carrier's features come from its structure, never from what lies on it.
            for c in &scene.layout().carriers {
                let want = godhs_scene::structural_features(c.elevation_m, c.openable, &c.label);
                assert_eq!(c.features, want, "{split} {index}: {}", c.id);
            }
        }
        println!(
            "{split}: {off_carriers} carriers hold {off_items} items on a feature their structure \
             does not offer (given the nearest it does)"
        );
    }
    println!("houses {houses}: rooms {rooms}, carriers {carriers}, items {items}");
    println!("items per feature: {per_feature:?}");
    println!("sized by rule: {sized_c} carriers, {sized_i} items");
    assert_eq!(houses, 200);
    assert_eq!((rooms, carriers, items), (1091, 9631, 14958));
}

#[test]
#[ignore = "needs ../shared; run scripts/dataset-tests"]
fn truncated_and_corrupt_real_lines_give_errors_not_panics() {
    let db = assets();
    let path = shared().join("data/procthor/houses-val.jsonl");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut errors = 0;
    for (k, line) in text.lines().take(20).enumerate() {
        for cut in (0..line.len()).step_by(line.len() / 50 + 1) {
            if house_to_raw(&line[..cut], &db, "cut", "cut", k).is_err() {
                errors += 1;
            }
        }
        let mut bytes = line.as_bytes().to_vec();
        for j in (0..bytes.len()).step_by(997) {
            bytes[j] = b'#';
            if let Ok((raw, _)) = house_to_raw(&String::from_utf8_lossy(&bytes), &db, "x", "x", k) {
                let _ = validate(&raw, "x");
            }
        }
    }
    assert!(errors >= 20 * 50, "every truncation must be an error ({errors})");
}

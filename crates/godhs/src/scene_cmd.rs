//! `godhs scene ...`: validate, info, import, generate.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use godhs_scene::polygon_area;
use godhs_scene::{import_house, AssetDatabase};
use godhs_scene::{load_scene, raw_to_json, Feature, Scene, SceneError};
use serde_json::json;

use crate::write_output;

fn summary(scene: &Scene) -> String {
    let l = scene.layout();
    format!(
        "{} rooms, {} walls, {} doors, {} carriers, {} features, {} items",
        l.rooms.len(),
        l.walls.len(),
        l.doors.len(),
        l.carriers.len(),
        l.feature_count(),
        scene.ground_truth().items.len()
    )
}

pub(crate) fn validate(file: &Path, as_json: bool) -> Result<ExitCode> {
    match load_scene(file) {
        Ok(scene) => {
            if as_json {
                let v = json!({"file": file.display().to_string(), "valid": true, "issues": []});
                write_output(None, &format!("{v:#}\n"))?;
            } else {
                println!("{}: valid: {}", file.display(), summary(&scene));
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(e) if as_json => {
            let issues: Vec<_> = e
                .issues()
                .iter()
                .map(|i| json!({"path": i.path, "problem": i.problem, "fix": i.fix}))
                .collect();
            let v = json!({"file": file.display().to_string(), "valid": false, "error": e.to_string(), "issues": issues});
            write_output(None, &format!("{v:#}\n"))?;
            Ok(ExitCode::from(2))
        }
        Err(e) => Err(e.into()),
    }
}

fn features_str(set: godhs_scene::FeatureSet) -> String {
    set.iter().map(Feature::as_str).collect::<Vec<_>>().join(",")
}

pub(crate) use godhs_bench::text_table as table;

pub(crate) fn info_text(scene: &Scene) -> String {
    let l = scene.layout();
    let t = scene.ground_truth();
    let mut out = format!("scene {}: {}\n", scene.name(), summary(scene));
    let s = l.robot_start;
    let _ =
        writeln!(out, "robot start: x {:.2} m, y {:.2} m, yaw {:.3} rad\n", s.x, s.y, s.yaw_rad);
    let rows: Vec<Vec<String>> = l
        .rooms
        .iter()
        .map(|r| {
            let carriers: Vec<_> = l.carriers_in(&r.id).collect();
            let items =
                t.items.iter().filter(|i| carriers.iter().any(|c| c.id == i.carrier)).count();
            vec![
                r.id.to_string(),
                t.room_types.get(&r.id).cloned().unwrap_or_default(),
                format!("{:.1}", polygon_area(&r.polygon)),
                carriers.len().to_string(),
                items.to_string(),
            ]
        })
        .collect();
    out.push_str(&table(&["ROOM", "TYPE (truth)", "AREA m2", "CARRIERS", "ITEMS"], &rows));
    out.push('\n');
    let rows: Vec<Vec<String>> = l
        .carriers
        .iter()
        .map(|c| {
            vec![
                c.id.to_string(),
                c.label.clone(),
                c.room.to_string(),
                format!("{:.2},{:.2},{:.2}", c.pose.x, c.pose.y, c.pose.yaw_rad),
                format!("{:.2}x{:.2}x{:.2}", c.size_m[0], c.size_m[1], c.size_m[2]),
                if c.openable { "yes" } else { "no" }.to_owned(),
                features_str(c.features),
                t.items.iter().filter(|i| i.carrier == c.id).count().to_string(),
            ]
        })
        .collect();
    out.push_str(&table(
        &["CARRIER", "LABEL", "ROOM", "X,Y,YAW", "SIZE m", "OPENS", "FEATURES", "ITEMS"],
        &rows,
    ));
    out.push('\n');
    let rows: Vec<Vec<String>> = t
        .items
        .iter()
        .map(|i| {
            vec![
                i.id.to_string(),
                i.label.clone(),
                i.carrier.to_string(),
                i.feature.to_string(),
                format!("{:.2},{:.2},{:.2}", i.position.x, i.position.y, i.position.z),
            ]
        })
        .collect();
    out.push_str(&table(&["ITEM (truth)", "LABEL", "CARRIER", "FEATURE", "X,Y,Z"], &rows));
    out
}

pub(crate) fn info_json(scene: &Scene) -> serde_json::Value {
    let l = scene.layout();
    let t = scene.ground_truth();
    json!({
        "name": scene.name(),
        "robot_start": {"x": l.robot_start.x, "y": l.robot_start.y, "yaw_rad": l.robot_start.yaw_rad},
        "counts": {
            "rooms": l.rooms.len(), "walls": l.walls.len(), "doors": l.doors.len(),
            "carriers": l.carriers.len(), "features": l.feature_count(), "items": t.items.len(),
        },
        "rooms": l.rooms.iter().map(|r| json!({
            "id": r.id, "type": t.room_types.get(&r.id), "area_m2": polygon_area(&r.polygon),
            "carriers": l.carriers_in(&r.id).count(),
        })).collect::<Vec<_>>(),
        "carriers": l.carriers.iter().map(|c| json!({
            "id": c.id, "label": c.label, "room": c.room,
            "pose": {"x": c.pose.x, "y": c.pose.y, "yaw_rad": c.pose.yaw_rad},
            "size_m": c.size_m, "elevation_m": c.elevation_m, "openable": c.openable,
            "features": c.features.iter().map(Feature::as_str).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "items": t.items.iter().map(|i| json!({
            "id": i.id, "label": i.label, "carrier": i.carrier, "feature": i.feature,
            "position": [i.position.x, i.position.y, i.position.z],
        })).collect::<Vec<_>>(),
    })
}

pub(crate) fn info(file: &Path, as_json: bool) -> Result<ExitCode> {
    let scene = load_scene(file)?;
    if as_json {
        write_output(None, &format!("{:#}\n", info_json(&scene)))?;
    } else {
        write_output(None, &info_text(&scene))?;
    }
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn import_procthor(
    houses: &Path,
    index: usize,
    assets: &Path,
    out: Option<&PathBuf>,
    as_json: bool,
) -> Result<ExitCode> {
    let db = AssetDatabase::load(assets)?;
    if db.is_empty() {
        return Err(SceneError::Parse {
            file: assets.display().to_string(),
            line: 0,
            column: 0,
            path: "/".into(),
            message: "the asset database lists no assets".into(),
            fix: "pass the ProcTHOR asset-database.json with --assets".into(),
        }
        .into());
    }
    let (scene, imported, report) = import_house(houses, index, &db)?;
    let mut raw = godhs_scene::to_raw(&scene);
    raw.source = imported.source;
    write_output(out, &raw_to_json(&raw))?;
    let per_feature: serde_json::Map<String, serde_json::Value> =
        report.items_per_feature.iter().map(|(f, n)| (f.to_string(), json!(n))).collect();
    let rep = json!({
        "house": index, "name": scene.name(), "rooms": report.rooms, "doors": report.doors,
        "carriers": report.carriers, "items": report.items,
        "carriers_sized_by_rule": report.carriers_sized_by_rule,
        "items_sized_by_rule": report.items_sized_by_rule, "items_per_feature": per_feature,
        "items_off_unit": report.items_off_unit,
        "carriers_with_items_off_unit": report.carriers_with_items_off_unit,
    });
    if as_json {
        if out.is_some() {
            write_output(None, &format!("{rep:#}\n"))?;
        } else {
            eprintln!("{rep:#}");
        }
    } else {
        let dest = out.map(|p| p.display().to_string()).unwrap_or_else(|| "standard output".into());
        eprintln!("imported house {index} to {dest}: {}", summary(&scene));
    }
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn generate(rooms: usize, seed: u64, out: Option<&PathBuf>) -> Result<ExitCode> {
    let raw = godhs_scene::generate_raw(&godhs_scene::GenerateConfig { rooms, seed })?;
    write_output(out, &raw_to_json(&raw))?;
    Ok(ExitCode::SUCCESS)
}

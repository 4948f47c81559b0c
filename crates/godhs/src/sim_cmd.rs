//! `godhs sim ...`: run the simulator.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use godhs_robot::{score_segmentation, segment_robot};
use godhs_scene::{import_house, AssetDatabase};
use godhs_scene::{load_scene, Scene};
use godhs_sim::{SimConfig, Simulator};
use serde_json::json;

use crate::scene_cmd::table;
use crate::{write_output, InputError, SceneSource};

/// Loads the scene a `--scene` flag names: native JSON, or house `--index` of a ProcTHOR JSONL.
pub(crate) fn load_source(src: &SceneSource) -> Result<Scene> {
    let is_jsonl = src.scene.extension().is_some_and(|e| e == "jsonl");
    if is_jsonl {
        let Some(assets) = &src.assets else {
            eprintln!("error: {} is a ProcTHOR JSONL; pass the asset database with --assets (e.g. ../shared/data/procthor/asset-database.json)", src.scene.display());
            return Err(InputError.into());
        };
        let db = AssetDatabase::load(assets)?;
        let (scene, _, _) = import_house(&src.scene, src.index, &db)?;
        return Ok(scene);
    }
    Ok(load_scene(&src.scene)?)
}

pub(crate) fn explore(
    src: &SceneSource,
    seed: u64,
    as_json: bool,
    svg: Option<&PathBuf>,
    log: Option<&PathBuf>,
) -> Result<ExitCode> {
    let scene = load_source(src)?;
    let mut sim = match Simulator::new(scene, SimConfig::default(), seed) {
        Ok(s) => s,
        Err(e) => {
            eprintln!(
                "error: {}: {e}\n  fix: move the scene's robot_start onto free floor",
                src.scene.display()
            );
            return Err(InputError.into());
        }
    };
    let report = sim.explore();
    let seg = segment_robot(&sim);
    let score = score_segmentation(&sim.scene().layout().rooms, &seg);
    if let Some(path) = svg {
        write_output(Some(path), &godhs_sim::map_svg(&sim, Some(&seg)))?;
    }
    if let Some(path) = log {
        write_output(Some(path), &sim.log_jsonl())?;
    }
    if as_json {
        let v = json!({
            "scene": sim.scene().name(),
            "exploration": report,
            "rooms": seg.rooms,
            "segmentation_vs_truth": score,
        });
        write_output(None, &format!("{v:#}\n"))?;
    } else {
        let mut out = format!(
            "explored {} ({:?}): {:.1} m2 of {:.1} m2 reachable free floor ({:.1}%), {} frontier goals\n",
            sim.scene().name(),
            report.outcome,
            report.explored_free_m2,
            report.reachable_free_m2,
            100.0 * report.coverage,
            report.goals
        );
        out.push_str(&format!(
            "path {:.1} m, simulated time {:.1} s\n\n",
            report.path_m, report.time_s
        ));
        let rows: Vec<Vec<String>> = seg
            .rooms
            .iter()
            .map(|r| {
                let mut labels: Vec<&str> = r.objects.iter().map(|o| o.label.as_str()).collect();
                labels.sort_unstable();
                vec![
                    r.id.to_string(),
                    format!("{:.1}", r.area_m2),
                    format!("{:.2},{:.2}", r.centroid[0], r.centroid[1]),
                    labels.join(", "),
                ]
            })
            .collect();
        out.push_str(&table(&["ROOM", "AREA m2", "CENTRE", "OBJECTS SEEN"], &rows));
        out.push_str(&format!(
            "\nsegmentation vs truth: {} rooms found, {} true, mean IoU {:.3}\n",
            score.found_rooms, score.true_rooms, score.mean_iou
        ));
        write_output(None, &out)?;
    }
    Ok(ExitCode::SUCCESS)
}

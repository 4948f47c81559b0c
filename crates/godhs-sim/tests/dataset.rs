//! Simulator checks on the real ProcTHOR val houses, ignored by default:
//! - `exploration_completes_on_the_first_val_houses` (run by `scripts/dataset-tests` in CI): the
//!   first 10 houses are explored to at least 98% and segmented, without a hang, and fewer than
//!   one in a thousand cells where the sensed floor lets the base stand is blocked in truth;
//! - `val_figures` (run by `scripts/sim-figures`, a benchmark): all 100 houses; prints exploration
//!   coverage, room-count accuracy, mean IoU and time, and fails when a target is missed.
//!
//! Set `GODHS_SHARED` to use another copy of `shared/`.

use std::path::PathBuf;
use std::time::Instant;

use godhs_robot::{score_segmentation, segment_robot};
use godhs_scene::{import_house, AssetDatabase};
use godhs_sim::{SimConfig, Simulator};

fn shared() -> PathBuf {
    let dir = std::env::var_os("GODHS_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    assert!(
        dir.join("data/procthor/houses-val.jsonl").exists(),
        "dataset tests need ../shared/data/procthor/houses-val.jsonl (set GODHS_SHARED)"
    );
    dir
}

#[test]
#[ignore = "needs ../shared; run scripts/dataset-tests"]
fn exploration_completes_on_the_first_val_houses() {
    let dir = shared();
    let db = AssetDatabase::load(&dir.join("data/procthor/asset-database.json")).unwrap();
    let houses = dir.join("data/procthor/houses-val.jsonl");
    let (mut standing, mut blocked) = (0usize, 0usize);
    for index in 0..10 {
        let (scene, _, _) = import_house(&houses, index, &db).unwrap();
        let mut sim = Simulator::new(scene, SimConfig::default(), index as u64).unwrap();
        let report = sim.explore();
        assert_eq!(report.outcome, godhs_sim::ExploreOutcome::Complete, "house {index}");
        assert!(report.coverage >= 0.98, "house {index}: coverage {:.3}", report.coverage);
        assert!(!segment_robot(&sim).rooms.is_empty(), "house {index}: no rooms");
        let nav = godhs_robot::navigable(
            sim.map(),
            &sim.seen_carriers(),
            &sim.config().base,
            sim.trail(),
        );
        standing += nav.iter().filter(|n| **n).count();
        blocked += nav.iter().zip(&sim.true_map().navigable).filter(|(n, t)| **n && !**t).count();
    }
    // The ends of wall pieces at door gaps can escape the 2D scan: a few cells near them are
    // free on the robot's map and blocked in truth (the base is then stopped, a typed failure).
    eprintln!("sensed-navigable cells blocked in truth: {blocked} of {standing}");
    assert!((blocked as f64) < 1e-3 * standing as f64, "{blocked} of {standing}");
}

#[test]
#[ignore = "a benchmark over all val houses: run scripts/sim-figures"]
fn val_figures() {
    let dir = shared();
    let db = AssetDatabase::load(&dir.join("data/procthor/asset-database.json")).unwrap();
    let houses = dir.join("data/procthor/houses-val.jsonl");
    let limit: usize =
        std::env::var("GODHS_SIM_HOUSES").ok().and_then(|v| v.parse().ok()).unwrap_or(100);
    let (mut n, mut worst_cov, mut count_ok, mut iou_sum) = (0, 1.0f64, 0, 0.0);
    let mut below = Vec::new();
    let mut start_problems = Vec::new();
    let mut secs = Vec::new();
    for index in 0..limit {
        let (scene, _, _) = import_house(&houses, index, &db).unwrap();
        let t = Instant::now();
        let mut sim = match Simulator::new(scene, SimConfig::default(), index as u64) {
            Ok(s) => s,
            Err(e) => {
                start_problems.push(format!("house {index}: {e}"));
                continue;
            }
        };
        if sim.log().iter().any(|e| e.action == "start_adjusted") {
            start_problems.push(format!("house {index}: {}", sim.log()[0].detail));
        }
        let report = sim.explore();
        let seg = segment_robot(&sim);
        secs.push(t.elapsed().as_secs_f64());
        let score = score_segmentation(&sim.scene().layout().rooms, &seg);
        n += 1;
        worst_cov = worst_cov.min(report.coverage);
        if report.coverage < 0.98 {
            below.push(format!("house {index}: coverage {:.3}", report.coverage));
        }
        if score.mean_iou < 0.75 {
            println!(
                "house {index}: low IoU {:.3} per room {:?}",
                score.mean_iou,
                score.iou_per_room.iter().map(|v| (v * 100.0).round() / 100.0).collect::<Vec<_>>()
            );
        }
        if score.found_rooms == score.true_rooms {
            count_ok += 1;
        } else {
            println!(
                "house {index}: {} rooms found, {} true, IoU {:.3}",
                score.found_rooms, score.true_rooms, score.mean_iou
            );
        }
        iou_sum += score.mean_iou;
    }
    secs.sort_by(f64::total_cmp);
    let median = secs.get(secs.len() / 2).copied().unwrap_or(0.0);
    println!("houses explored: {n}; start poses adjusted or invalid: {}", start_problems.len());
    for p in &start_problems {
        println!("  {p}");
    }
    println!("coverage: worst {worst_cov:.4}; houses below 98%: {}", below.len());
    for b in &below {
        println!("  {b}");
    }
    println!("room count correct: {count_ok}/{n} ({:.1}%)", 100.0 * count_ok as f64 / n as f64);
    println!("mean IoU: {:.3}", iou_sum / n as f64);
    println!("explore + segment wall time per house (this build): median {median:.3} s");
    assert!(below.is_empty(), "exploration reached less than 98% in {} houses", below.len());
    assert!(count_ok as f64 >= 0.9 * n as f64, "room count correct in only {count_ok}/{n}");
    assert!(iou_sum / n as f64 >= 0.85, "mean IoU {:.3}", iou_sum / n as f64);
}

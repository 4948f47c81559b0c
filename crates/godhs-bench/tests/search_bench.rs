//! The search benchmark on the example flat: records come in order and repeat exactly, a rerun
//! from the written episode list gives the same results, a house that cannot be loaded and an
//! episode that times out are failed records while the run goes on, the summary's tables and
//! checks are computed from the records, and the pictures render (SVG snapshot, PNG pixels).

use std::path::PathBuf;
use std::sync::OnceLock;

use godhs_bench::explore_in_simulator;
use godhs_bench::render_svg;
use godhs_bench::VisibilityConfig;
use godhs_bench::{choose_episodes, report_html};
use godhs_bench::{eligible_targets, is_fixture, HouseRef};
use godhs_bench::{run_benchmark, HouseJob, Message, Provenance, Record, RunOptions};
use godhs_bench::{summarize, summary_csv, summary_markdown};
use godhs_reason::EmbeddedReasoner;
use godhs_robot::segment_robot;
use godhs_search::{search_explored, Explored, SearchConfig, Strategy};
use godhs_sim::{SimConfig, Simulator};

fn flat_path() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json"))
}

fn opts(strategies: &[Strategy], k: usize) -> RunOptions {
    RunOptions {
        strategies: strategies.to_vec(),
        targets_per_house: k,
        targets_kind: godhs_bench::TargetsKind::Label,
        seed: 0,
        search: SearchConfig::default(),
        record: None,
        visibility: Some(VisibilityConfig::default()),
        noise: godhs_bench::perfect_detector(),
        detector_seed: 0,
    }
}

fn collect(jobs: &[HouseJob], o: &RunOptions) -> Vec<Record> {
    let mut out = Vec::new();
    run_benchmark(jobs, None, &EmbeddedReasoner, o, &|| {}, |m| {
        if let Message::Record(r) = m {
            out.push(*r);
        }
    });
    out
}

fn flat_job(house_no: usize) -> HouseJob {
    HouseJob {
        house: HouseRef { source: flat_path(), index: 0 },
        house_no,
        given: None,
        first_episode: house_no * 2,
    }
}

/// Two flats and a missing house between them, two targets, two strategies: run once.
fn records() -> &'static Vec<Record> {
    static R: OnceLock<Vec<Record>> = OnceLock::new();
    R.get_or_init(|| {
        let missing = HouseJob {
            house: HouseRef { source: PathBuf::from("/nonexistent/house.json"), index: 0 },
            house_no: 1,
            given: None,
            first_episode: 2,
        };
        collect(
            &[flat_job(0), missing, flat_job(2)],
            &opts(&[Strategy::Godhs, Strategy::Oracle], 2),
        )
    })
}

fn stable(r: &Record) -> String {
    let mut v = serde_json::to_value(&r.metrics).unwrap();
    if let Some(m) = v.as_object_mut() {
        m.retain(|k, _| !k.starts_with("wall_"));
    }
    format!("{} {} {} {v}", r.episode.episode, r.episode.target, r.strategy.as_str())
}

#[test]
fn records_come_in_house_episode_strategy_order() {
    let recs = records();
    // 2 targets x 2 strategies for each flat, 2 failed records (one per strategy) between.
    assert_eq!(recs.len(), 10, "{:#?}", recs.iter().map(stable).collect::<Vec<_>>());
    let houses: Vec<usize> = recs.iter().map(|r| r.episode.house_no).collect();
    assert_eq!(houses, [0, 0, 0, 0, 1, 1, 2, 2, 2, 2]);
    let strategies: Vec<&str> = recs[..4].iter().map(|r| r.strategy.as_str()).collect();
    assert_eq!(strategies, ["godhs", "oracle", "godhs", "oracle"]);
    assert_eq!(recs[0].episode.episode, 0);
    assert_eq!(recs[2].episode.episode, 1);
    assert_eq!(recs[6].episode.episode, 4);
}

#[test]
fn a_house_that_does_not_load_is_a_failed_record_and_the_run_goes_on() {
    let recs = records();
    let failed: Vec<&Record> = recs.iter().filter(|r| !r.ok()).collect();
    assert_eq!(failed.len(), 2);
    for r in &failed {
        assert_eq!(r.status, "failed");
        let why = r.failure.as_deref().unwrap();
        assert!(why.contains("did not load") && why.contains("nonexistent"), "{why}");
    }
    assert!(recs.iter().filter(|r| r.episode.house_no == 2).all(|r| r.ok() && r.metrics.is_some()));
}

#[test]
fn the_same_run_gives_the_same_records_and_every_target_is_found() {
    let again = collect(&[flat_job(0)], &opts(&[Strategy::Godhs, Strategy::Oracle], 2));
    let first: Vec<String> =
        records().iter().filter(|r| r.episode.house_no == 0).map(stable).collect();
    let second: Vec<String> = again.iter().map(stable).collect();
    assert_eq!(first, second);
    for r in records().iter().filter(|r| r.ok()) {
        assert!(r.metrics.as_ref().unwrap().success, "{}", stable(r));
        assert!(!is_fixture(&r.episode.target));
    }
}

#[test]
fn a_rerun_from_the_episode_list_repeats_the_results() {
    let eps: Vec<_> = records()
        .iter()
        .filter(|r| r.episode.house_no == 0 && r.strategy == Strategy::Godhs)
        .map(|r| r.episode.clone())
        .collect();
    let text: String = eps.iter().map(|e| serde_json::to_string(e).unwrap() + "\n").collect();
    let dir = std::env::temp_dir().join(format!("godhs-bench-rerun-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("targets.jsonl");
    std::fs::write(&path, text).unwrap();
    let list = godhs_bench::read_episodes(&path).unwrap();
    assert_eq!(list, eps);
    let job =
        HouseJob { house: list[0].house.clone(), house_no: 0, first_episode: 0, given: Some(list) };
    let again = collect(&[job], &opts(&[Strategy::Godhs, Strategy::Oracle], 2));
    let first: Vec<String> =
        records().iter().filter(|r| r.episode.house_no == 0).map(stable).collect();
    assert_eq!(first, again.iter().map(stable).collect::<Vec<_>>());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_episode_past_its_wall_clock_limit_is_a_failed_timeout() {
    let mut o = opts(&[Strategy::Coverage], 1);
    o.search.max_wall_s = Some(0.0);
    let recs = collect(&[flat_job(0)], &o);
    assert_eq!(recs.len(), 1);
    assert!(recs[0].failure.as_deref().unwrap().starts_with("timed out"), "{:?}", recs[0].failure);
}

#[test]
fn the_summary_tables_follow_the_records() {
    let recs = records();
    let s = summarize(recs, &[Strategy::Godhs, Strategy::Oracle], Provenance::default(), 1.0);
    assert_eq!(s.houses, 3);
    assert_eq!(s.episodes, 4);
    assert_eq!(s.failed.len(), 2);
    let all = &s.groups[0];
    assert_eq!(all.rows[0].episodes, 4);
    let mean = |st: Strategy| {
        let v: Vec<f64> = recs
            .iter()
            .filter(|r| r.strategy == st && r.ok())
            .map(|r| r.metrics.as_ref().unwrap().osr * 100.0)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!((all.rows[0].osr.mean - mean(Strategy::Godhs)).abs() < 1e-9);
    assert!((all.rows[1].osr.mean - mean(Strategy::Oracle)).abs() < 1e-9);
    assert!(
        all.rows[1].osr.lo <= all.rows[1].osr.mean && all.rows[1].osr.mean <= all.rows[1].osr.hi
    );
    // The flat has 7 rooms: both groups hold it.
    assert_eq!(s.groups[1].rows[0].episodes, 4);
    let md = summary_markdown(&s);
    assert!(md.contains("paper: GPT-4o") && md.contains("21.03"), "{md}");
    assert!(md.contains("Failed episodes: 2"));
    assert_eq!(summary_csv(&s).lines().count(), 1 + 2 * 2);
    assert!(s.checks.iter().any(|(what, _)| what.starts_with("Oracle OSR")));
    // The visibility bound judged the 4 episodes that ran (each flat target is in plain view).
    let v = s.visibility.as_ref().unwrap();
    assert_eq!((v.bounded, v.visible), (4, 4), "{v:?}");
    assert_eq!((all.rows[1].bounded, all.rows[1].visible), (4, 4));
    let sv = all.rows[1].success_visible.as_ref().unwrap();
    // The Oracle finds every flat target it searched for.
    assert!((sv.mean - 100.0).abs() < 1e-9, "{sv:?}");
    assert!(md.contains("over visible (%)") && md.contains("4 of 4 episodes visible"), "{md}");
    assert!(s.checks.iter().any(|(what, _)| what.starts_with("Oracle success over the 4 visible")));
    let page = report_html(&s, &[]);
    assert!(
        page.starts_with("<!DOCTYPE html>") && page.contains("<svg") && !page.contains("<script")
    );
    let chosen = choose_episodes(recs, Strategy::Godhs);
    assert!(!chosen.is_empty() && chosen[0].0 == "best");
}

#[test]
fn a_failed_episode_counts_as_not_found_and_drops_out_of_the_paired_means() {
    let mut recs: Vec<Record> =
        records().iter().filter(|r| r.episode.house_no == 0).cloned().collect();
    // The Oracle's first episode fails, as a panic or a wall-clock timeout would.
    let failed = recs.iter().position(|r| r.strategy == Strategy::Oracle).unwrap();
    let lost = recs[failed].episode.episode;
    recs[failed].failure = Some("timed out after 0.0 s".into());
    recs[failed].status = "failed".into();
    recs[failed].metrics = None;
    recs[failed].outcome = None;
    let s = summarize(&recs, &[Strategy::Godhs, Strategy::Oracle], Provenance::default(), 1.0);
    let g = &s.groups[0];
    let (godhs, oracle) = (&g.rows[0], &g.rows[1]);
    assert_eq!((godhs.episodes, godhs.failed), (2, 0));
    assert_eq!((oracle.episodes, oracle.failed), (2, 1));
    assert_eq!((g.paired, godhs.paired, oracle.paired), (1, 1, 1));
    let of = |st: Strategy, f: &dyn Fn(&godhs_search::Metrics) -> f64| -> f64 {
        recs.iter()
            .filter(|r| r.strategy == st && r.ok() && r.episode.episode != lost)
            .map(|r| f(r.metrics.as_ref().unwrap()))
            .sum()
    };
    // The Oracle's OSR: its completed episode, and 100% for the failed one.
    let osr = (of(Strategy::Oracle, &|m| m.osr * 100.0) + 100.0) / 2.0;
    assert!((oracle.osr.mean - osr).abs() < 1e-9, "{} against {osr}", oracle.osr.mean);
    assert!((oracle.success.mean - 50.0).abs() < 1e-9);
    // Time is over the one episode both completed, for both strategies.
    assert!((godhs.time_s.mean - of(Strategy::Godhs, &|m| m.time.total_s)).abs() < 1e-9);
    assert!((oracle.time_s.mean - of(Strategy::Oracle, &|m| m.time.total_s)).abs() < 1e-9);
    let md = summary_markdown(&s);
    assert!(md.contains("over the 1 episodes every strategy completed"), "{md}");
    // A wall-clock timeout is reported apart from the search's own results.
    assert_eq!(s.wall_timeouts, 1);
    assert!(md.contains("1 of them reached the wall-clock safety limit"), "{md}");
    // Without reasoning charged, search time with and without it are the same.
    assert!((godhs.time_s.mean - godhs.time_without_reasoning_s.mean).abs() < 1e-9);
}

#[test]
fn eligible_targets_exclude_fixtures_and_need_a_reachable_instance() {
    let text = std::fs::read_to_string(flat_path()).unwrap();
    let scene = godhs_scene::scene_from_str(&text, "flat.json").unwrap();
    let sim = Simulator::new(scene, SimConfig::default(), 0).unwrap();
    let t = eligible_targets(&sim.referee(), sim.state().base);
    assert!(t.iter().any(|l| l == "orange"), "{t:?}");
    assert!(t.iter().all(|l| !is_fixture(l)));
}

fn flat_explored() -> &'static Explored<Simulator> {
    static E: OnceLock<Explored<Simulator>> = OnceLock::new();
    E.get_or_init(|| {
        let text = std::fs::read_to_string(flat_path()).unwrap();
        explore_in_simulator(godhs_scene::scene_from_str(&text, "flat.json").unwrap(), 0).unwrap()
    })
}

fn orange_svg() -> String {
    let e = flat_explored();
    let cfg = SearchConfig { strategy: Strategy::Godhs, ..SearchConfig::default() };
    let r = search_explored(e, &EmbeddedReasoner, "orange", &cfg).unwrap();
    render_svg(&e.robot, &segment_robot(&e.robot), Some(&r.trace))
}

#[test]
fn the_search_picture_is_stable() {
    let svg = orange_svg();
    assert!(svg.contains("#d62728"), "the search route is drawn");
    assert!(svg.contains("target found"));
    assert!(svg.contains("(true: kitchen)") || svg.contains("(true: Kitchen)"), "true room types");
    for legend in ["search route", "view: chassis pose, camera", "target found", "1 m"] {
        assert!(svg.contains(legend), "the legend names {legend}");
    }
    // The map cells (thousands of rects, the simulator's own drawing) are left out of the
    // snapshot; every other element (rooms, walls, doors, routes, poses, order, find) is in.
    let overlay: String =
        svg.lines().filter(|l| !l.starts_with("<rect x=")).map(|l| format!("{l}\n")).collect();
    assert!(svg.lines().filter(|l| l.starts_with("<rect x=")).count() > 100, "the map is drawn");
    insta::assert_snapshot!("flat_orange_godhs_svg", overlay);
}

#[test]
fn the_png_has_the_svg_size_and_known_pixels() {
    let svg = orange_svg();
    let png = godhs_bench::svg_to_png(&svg).unwrap();
    let img = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
    let head = svg.lines().next().unwrap();
    let attr = |name: &str| -> u32 {
        let at = head.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        head[at..].split('"').next().unwrap().parse().unwrap()
    };
    assert_eq!((img.width(), img.height()), (attr("width"), attr("height")));
    // The title strip is white; the map's top-left corner below it is the background
    // (#f4f4f4): outside the house, never mapped.
    let c = img.pixel(0, 0).unwrap();
    assert_eq!((c.red(), c.green(), c.blue()), (0xff, 0xff, 0xff));
    let top = godhs_bench::RENDER_HEADER_PX as u32;
    let c = img.pixel(0, top + 1).unwrap();
    assert_eq!((c.red(), c.green(), c.blue()), (0xf4, 0xf4, 0xf4));
    // The middle of a wall is drawn black.
    let e = flat_explored();
    let px = godhs_sim::to_px(&e.robot);
    let wall = godhs_sim::wall_pieces(e.robot.scene()).into_iter().next().unwrap();
    let (x, y) = px((wall.a.x + wall.b.x) / 2.0, (wall.a.y + wall.b.y) / 2.0);
    let y = y + godhs_bench::RENDER_HEADER_PX;
    let w = img.pixel(x.round() as u32, y.round() as u32).unwrap();
    assert!(w.red() < 0x40 && w.green() < 0x40 && w.blue() < 0x40, "{w:?} at {x},{y}");
}

#[test]
fn the_visibility_bound_sees_a_cup_on_a_table_but_not_a_book_on_a_tall_wardrobe() {
    use godhs_bench::{visibility, Unseen};
    use godhs_plan::{PlanConfig, Planner};
    // A room with a table and a 2.2 m wardrobe: the cup on the table is in plain view, the book
    // on the wardrobe's top lies above every camera the arm can hold (1.9 m) near it.
    let text = r#"{"format": "godhs-scene/1", "name": "room",
        "robot_start": {"x": 0.6, "y": 0.6, "yaw_rad": 0.0},
        "rooms": [{"id": "a", "type": "bedroom", "polygon": [[0,0],[5,0],[5,4],[0,4]]}],
        "doors": [],
        "carriers": [
          {"id": "table", "label": "table", "room": "a", "pose": {"x": 2.5, "y": 1.2, "yaw_rad": 0.0},
           "size_m": [1.0, 0.7, 0.75], "openable": false, "features": ["top", "bottom", "sides"]},
          {"id": "wardrobe", "label": "wardrobe", "room": "a", "pose": {"x": 4.3, "y": 3.2, "yaw_rad": 0.0},
           "size_m": [1.0, 0.6, 2.2], "openable": false, "features": ["top"]}],
        "items": [
          {"id": "cup", "label": "cup", "carrier": "table", "feature": "top", "position": [2.5, 1.2, 0.8]},
          {"id": "book", "label": "book", "carrier": "wardrobe", "feature": "top", "position": [4.3, 3.2, 2.25]}]}"#;
    let scene = godhs_scene::scene_from_str(text, "room.json").unwrap();
    let sim = Simulator::new(scene, SimConfig::default(), 0).unwrap();
    let spec = sim.config().spec();
    let planner = Planner::new(&spec, PlanConfig::default()).unwrap();
    let referee = sim.referee();
    let start = sim.state().base;
    let cfg = VisibilityConfig::default();
    let bound = |target: &str| visibility(&referee, start, &planner, &spec.camera, target, &cfg);

    let cup = bound("cup");
    assert!(cup.visible, "{cup:?}");
    assert_eq!(cup.why, None);
    assert_eq!(cup.carrier.as_deref(), Some("table"));
    assert!(cup.ik_calls >= 1 && cup.poses_seeing >= 1, "{cup:?}");
    // The base that holds the view stands on free floor, off the table.
    let b = cup.base.unwrap();
    assert!((b[0] - 2.5).abs() > 0.5 || (b[1] - 1.2).abs() > 0.35, "{b:?}");
    let cam = cup.camera.unwrap();
    assert!(cam[2] <= cfg.camera_top_m, "{cam:?}");

    let book = bound("book");
    assert!(!book.visible, "{book:?}");
    // Cameras 2 m off and near the top of the arm's reach glimpse it, looking up past the top's
    // edge, but no base pose holds one of them.
    assert_eq!(book.why, Some(Unseen::OutOfReach), "{book:?}");
    assert!(book.poses_seeing > 0 && book.camera.is_none(), "{book:?}");
    assert!(!book.budget_spent);

    let none = bound("umbrella");
    assert_eq!((none.visible, none.why), (false, Some(Unseen::NoInstance)));
    // From a start off the house's grid: said so, not "no instance".
    let off = godhs_scene::Pose2::new(-50.0, -50.0, 0.0);
    let v = visibility(&referee, off, &planner, &spec.camera, "cup", &cfg);
    assert_eq!((v.visible, v.why), (false, Some(Unseen::NoStart)), "{v:?}");

    // The same inputs, the same verdict.
    assert_eq!(bound("cup"), cup);
}

/// Category and pair episodes: every strategy runs the same ones; a category is found by any
/// member, a pair when both are; the kind is written with the episode and a rerun repeats it.
#[test]
fn category_and_pair_episodes_run_for_every_strategy() {
    for kind in [godhs_bench::TargetsKind::Category, godhs_bench::TargetsKind::Pairs] {
        let o =
            RunOptions { targets_kind: kind, ..opts(&[Strategy::Godhs, Strategy::Coverage], 2) };
        let recs = collect(&[flat_job(0)], &o);
        assert_eq!(recs.len(), 4, "{kind:?}");
        for r in &recs {
            assert_eq!(r.episode.kind, kind);
            assert!(
                r.visibility.as_ref().is_some_and(|v| v.visible),
                "{kind:?}: {:?}",
                r.visibility
            );
            let m = r.metrics.as_ref().unwrap();
            assert!(m.success, "{kind:?} {} {:?}: {:?}", r.episode.target, r.strategy, r.outcome);
        }
        if kind == godhs_bench::TargetsKind::Pairs {
            assert!(recs.iter().all(|r| r.episode.target.contains(godhs_bench::PAIR_SEPARATOR)));
        } else {
            let first = &recs[0].episode.target;
            assert!(godhs_reason::category_target(first).is_some(), "{first} is a category");
        }
        let line = serde_json::to_string(&recs[0].episode).unwrap();
        let back: godhs_bench::Episode = serde_json::from_str(&line).unwrap();
        assert_eq!(back, recs[0].episode);
    }
}

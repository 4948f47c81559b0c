//! The `godhs` binary end to end: exit codes, messages, tables, determinism, help.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn godhs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_godhs"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("godhs-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn validate_accepts_the_flat() {
    let o = godhs(&["scene", "validate", "examples/flat.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("valid: 7 rooms"), "{}", stdout(&o));
}

#[test]
fn invalid_input_exits_2_with_path_and_fix() {
    let o = godhs(&[
        "scene",
        "validate",
        "crates/godhs-scene/tests/corpus/scene/item-floating-2m.json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("/items/1/position/2") && e.contains("fix:"), "{e}");

    let o = godhs(&[
        "scene",
        "validate",
        "--json",
        "crates/godhs-scene/tests/corpus/scene/many-problems.json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["valid"], false);
    assert_eq!(v["issues"].as_array().unwrap().len(), 4);

    let o = godhs(&["scene", "info", "no/such/file.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/file.json"));
}

#[test]
fn info_prints_tables_and_json() {
    let o = godhs(&["scene", "info", "examples/flat.json"]);
    assert!(o.status.success());
    insta::assert_snapshot!("info_flat", stdout(&o));
    let o = godhs(&["scene", "info", "--json", "examples/flat.json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["counts"]["rooms"], 7);
    assert_eq!(v["counts"]["items"], 49);
    let orange = v["items"].as_array().unwrap().iter().find(|i| i["id"] == "orange").unwrap();
    assert_eq!(orange["carrier"], "fridge");
    assert_eq!(orange["feature"], "inside");
}

#[test]
fn generate_is_deterministic_and_valid() {
    let a = godhs(&["scene", "generate", "--rooms", "5", "--seed", "11"]);
    let b = godhs(&["scene", "generate", "--rooms", "5", "--seed", "11"]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    let out = tmp("gen.json");
    let o = godhs(&[
        "scene",
        "generate",
        "--rooms",
        "9",
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = godhs(&["scene", "validate", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = godhs(&["scene", "generate", "--rooms", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn schema_command_prints_the_committed_schema() {
    let o = godhs(&["scene", "schema"]);
    assert!(o.status.success());
    let committed = std::fs::read_to_string(root().join("schema/scene.schema.json")).unwrap();
    assert_eq!(stdout(&o), committed);
}

#[test]
fn import_procthor_writes_a_valid_scene() {
    let out = tmp("mini.json");
    let o = godhs(&[
        "scene",
        "import",
        "procthor",
        "crates/godhs-scene/tests/fixtures/procthor-mini.jsonl",
        "--index",
        "0",
        "--assets",
        "crates/godhs-scene/tests/fixtures/assets-mini.json",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(report["items"], 6);
    assert_eq!(report["items_per_feature"]["sides"], 1);
    let o = godhs(&["scene", "validate", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = godhs(&[
        "scene",
        "import",
        "procthor",
        "crates/godhs-scene/tests/fixtures/procthor-mini.jsonl",
        "--index",
        "9",
        "--assets",
        "crates/godhs-scene/tests/fixtures/assets-mini.json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds 2 houses"), "{}", stderr(&o));
}

#[test]
fn help_documents_every_flag_and_bad_flags_exit_2() {
    for (cmd, flags) in [
        (vec!["scene", "validate"], vec!["--json"]),
        (vec!["scene", "info"], vec!["--json"]),
        (vec!["scene", "import", "procthor"], vec!["--index", "--assets", "--out", "--json"]),
        (vec!["scene", "generate"], vec!["--rooms", "--seed", "--out"]),
        (vec!["scene", "schema"], vec!["--out"]),
    ] {
        let mut args = cmd.clone();
        args.push("--help");
        let o = godhs(&args);
        assert!(o.status.success());
        let text = stdout(&o);
        for f in flags {
            assert!(text.contains(f), "`{}` does not document {f}:\n{text}", cmd.join(" "));
        }
    }
    let o = godhs(&["scene", "validate", "--frobnicate", "x"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn sim_explore_maps_the_flat_and_draws_it() {
    let svg = tmp("flat.svg");
    let o = godhs(&[
        "sim",
        "explore",
        "--scene",
        "examples/flat.json",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["exploration"]["coverage"].as_f64().unwrap() >= 0.98);
    assert_eq!(v["rooms"].as_array().unwrap().len(), 7);
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.starts_with("<svg") && drawing.contains("polyline"));
    let o = godhs(&[
        "sim",
        "explore",
        "--scene",
        "crates/godhs-scene/tests/fixtures/procthor-mini.jsonl",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--assets"), "{}", stderr(&o));
    let o = godhs(&["sim", "explore", "--help"]);
    for f in ["--scene", "--index", "--assets", "--seed", "--json", "--svg", "--log"] {
        assert!(stdout(&o).contains(f), "sim explore --help lacks {f}");
    }
}

#[test]
fn ask_answers_with_the_order_reasoner_and_replays_recordings() {
    let o = godhs(&[
        "ask",
        "sort-rooms",
        "--target",
        "orange",
        "--rooms",
        "kitchen,bathroom",
        "--json",
        "--reasoner",
        "order",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["decision"]["order"], serde_json::json!(["kitchen", "bathroom"]));
    assert_eq!(v["decision"]["provenance"]["uninformed"], true);

    // Record with a scripted model, then replay through the CLI.
    use godhs_reason::{CacheMode, Recorded};
    use godhs_reason::{LlmReasoner, Reasoner};
    use godhs_reason::{Reply, Scripted};
    let dir = tmp("recording");
    let _ = std::fs::remove_dir_all(&dir);
    let model = Scripted::new(vec![Reply::Text(r#"{"order": ["r2", "r1"]}"#.into())]);
    let rec = LlmReasoner::new(
        Recorded::new(Some(model), "scripted", &dir, CacheMode::Record).unwrap(),
        "m1",
    );
    rec.sort_rooms(
        "orange",
        &[("kitchen".into(), "kitchen".into()), ("bathroom".into(), "bathroom".into())],
    )
    .unwrap();
    let spec = format!("replay:{}", dir.display());
    let o = godhs(&[
        "ask",
        "sort-rooms",
        "--target",
        "orange",
        "--rooms",
        "kitchen,bathroom",
        "--reasoner",
        &spec,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("decision: bathroom, kitchen") && text.contains("recorded true"),
        "{text}"
    );
    // A question never recorded: no valid decision, non-zero exit.
    let o = godhs(&[
        "ask",
        "sort-rooms",
        "--target",
        "towel",
        "--rooms",
        "kitchen,bathroom",
        "--reasoner",
        &spec,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no recorded answer"), "{}", stderr(&o));
}

#[test]
fn ask_rejects_bad_input_with_exit_2() {
    for args in [
        vec!["ask", "sort-rooms", "--target", "orange"],
        vec!["ask", "sort-rooms", "--target", "orange", "--rooms", "a", "--reasoner", "gpt"],
        vec![
            "ask",
            "reason-features",
            "--target",
            "orange",
            "--carrier",
            "fridge",
            "--features",
            "front",
        ],
        vec!["ask", "classify-carrier", "--target", "x", "--objects", "Floor,Wall"],
        vec!["ask", "frobnicate"],
    ] {
        let o = godhs(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("error"), "{args:?}");
    }
}

#[test]
fn ask_defaults_to_the_embedded_reasoner() {
    let o =
        godhs(&["ask", "reason-features", "--target", "orange", "--carrier", "Fridge", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["decision"]["provenance"]["backend"], "embedded");
    assert_eq!(v["decision"]["order"][0], "inside");
}

#[test]
fn search_finds_the_orange_in_the_fridge_and_writes_trace_and_map() {
    let trace = tmp("search-trace.jsonl");
    let svg = tmp("search-map.svg");
    let o = godhs(&[
        "search",
        "--scene",
        "examples/flat.json",
        "--target",
        "orange",
        "--trace",
        trace.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("FOUND orange") && out.contains("searching fridge inside"), "{out}");
    assert!(out.contains("outcome: found") && out.contains("OSR"), "{out}");
    let t = std::fs::read_to_string(&trace).unwrap();
    assert!(t.lines().all(|l| serde_json::from_str::<serde_json::Value>(l).is_ok()));
    assert!(t.contains("\"event\":\"found\""));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let j = godhs(&["search", "--scene", "examples/flat.json", "--target", "orange", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
    assert_eq!(v["outcome"]["outcome"], "found");
    assert_eq!(v["metrics"]["success"], true);
}

#[test]
fn search_seed_draws_the_search_anew_on_the_same_exploration() {
    let run = |extra: &[&str]| {
        let args = [
            &["search", "--scene", "examples/flat.json", "--target", "orange"][..],
            &["--strategy", "random", "--seed", "3", "--json"],
            extra,
        ]
        .concat();
        let o = godhs(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let m = &v["metrics"];
        (m["exploration_path_m"].clone(), m["units"].clone(), m["base_path_m"].clone())
    };
    let own = run(&[]);
    assert_eq!(own, run(&["--search-seed", "3"]), "the default is --seed");
    let draws: Vec<_> = (4..7).map(|s| run(&["--search-seed", &s.to_string()])).collect();
    assert!(draws.iter().all(|d| d.0 == own.0), "the exploration keeps --seed");
    assert!(draws.iter().any(|d| d != &own), "another search seed, another random order");
}

#[test]
fn search_charges_reasoning_time_by_default_and_as_told() {
    let reasoning = |extra: &[&str]| {
        let mut args = vec!["search", "--scene", "examples/flat.json", "--target", "orange"];
        args.extend(extra);
        args.push("--json");
        let o = godhs(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let m = &v["metrics"];
        let calls = m["reasoner_calls"].as_f64().unwrap();
        assert!(calls > 0.0);
        (m["time"]["reasoning_s"].as_f64().unwrap() / calls, m["time"]["total_s"].as_f64().unwrap())
    };
    let (per_call, total) = reasoning(&[]);
    assert!((per_call - 2.0).abs() < 1e-6, "{per_call}");
    let (per_call, total_free) = reasoning(&["--reasoning-s", "0"]);
    assert_eq!(per_call, 0.0);
    assert!(total_free < total, "{total_free} vs {total}");
    let cfg = tmp("reasoning.toml");
    std::fs::write(&cfg, "[reasoner]\nreasoning_s = 0.5\n").unwrap();
    let (per_call, _) = reasoning(&["--config", cfg.to_str().unwrap()]);
    assert!((per_call - 0.5).abs() < 1e-6, "{per_call}");
    let (per_call, _) = reasoning(&["--config", cfg.to_str().unwrap(), "--reasoning-s", "3"]);
    assert!((per_call - 3.0).abs() < 1e-6, "the flag wins: {per_call}");
}

#[test]
fn views_that_fit_a_target_take_more_views_and_find_the_orange_too() {
    let search = |extra: &[&str]| {
        let mut all = vec!["search", "--scene", "examples/flat.json", "--target", "orange"];
        all.extend(extra);
        all.push("--json");
        let o = godhs(&all);
        assert!(o.status.success(), "{all:?}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["outcome"]["outcome"], "found", "{all:?}: {}", v["outcome"]);
        v["metrics"]["views"].as_u64().unwrap()
    };
    let (point, fit) = (search(&[]), search(&["--fit-target-m", "0.15"]));
    assert!(fit > point, "{fit} views with the fit, {point} without");
}

#[test]
fn a_searchs_detector_seed_redraws_the_noise_and_the_same_seed_repeats_it() {
    // The views' reports under the harsh detector, in order.
    let views = |seed: &str| {
        let trace = tmp(&format!("detector-seed-{seed}.jsonl"));
        let mut all = vec!["search", "--scene", "examples/flat.json", "--target", "orange"];
        all.extend(["--noise", "harsh", "--detector-seed", seed, "--max-time-s", "900"]);
        all.extend(["--json", "--trace", trace.to_str().unwrap()]);
        let o = godhs(&all);
        assert!(o.status.success(), "{all:?}: {}", stderr(&o));
        let text = std::fs::read_to_string(&trace).unwrap();
        let reports: Vec<String> = text
            .lines()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
            .filter(|e| e["event"] == "view")
            .map(|e| format!("{} {} {}", e["camera"], e["detections"], e["target_seen"]))
            .collect();
        assert!(!reports.is_empty(), "no views under seed {seed}");
        reports
    };
    let own = views("0");
    assert_eq!(own, views("0"), "the same draw twice");
    assert_ne!(own, views("7"), "another detector seed, the same draws");
}

#[test]
fn search_rejects_bad_input_with_exit_2() {
    for (args, needle) in [
        (vec!["--target", "orange", "--strategy", "bogus"], "unknown strategy"),
        (vec!["--target", " "], "--target is empty"),
        (vec!["--target", "orange", "--reasoner", "nonsense:x"], "--reasoner"),
        (vec!["--target", "orange", "--max-time-s=-1"], "--max-time-s"),
        (vec!["--target", "orange", "--max-time-s", "soon"], "invalid value"),
        (vec!["--target", "orange", "--reasoning-s=-1"], "--reasoning-s"),
        (vec!["--target", "orange", "--reasoning-s", "inf"], "--reasoning-s"),
        (vec!["--target", "orange", "--noise", "noisy"], "not a detector preset"),
        (vec!["--target", "orange", "--noise", "none,harsh"], "one preset"),
        (vec!["--target", "orange", "--detector-seed=-1"], "--detector-seed"),
        (vec!["--target", "orange", "--detector-seed", "lots"], "invalid value"),
        (vec!["--target", "orange", "--objective", "fast"], "--objective"),
        (vec!["--target", "orange", "--confirm-view", "twice"], "use again or aimed"),
        (vec!["--target", "orange", "--fit-target-m=-0.1"], "--fit-target-m: -0.1 is not"),
        (vec!["--target", "orange", "--fit-target-m", "2"], "in [0, 1] metres"),
        (vec!["--target", "orange", "--fit-target-m", "NaN"], "--fit-target-m"),
    ] {
        let mut all = vec!["search", "--scene", "examples/flat.json"];
        all.extend(args);
        let o = godhs(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{all:?}: {}", stderr(&o));
    }
    let o = godhs(&["search", "--scene", "no-such-file.json", "--target", "orange"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // Detector keys out of range, and unknown ones, are refused naming the key and the range.
    for (toml, needle) in [
        ("[detector]\npreset = \"realistic\"\nmiss_per_m = 1.5\n", "detector.miss_per_m"),
        ("[detector]\nposition_sigma_m = -0.1\n", "detector.position_sigma_m"),
        ("[detector]\nfalse_per_view = 50\n", "[0, 20]"),
        ("[detector]\npreset = \"blurry\"\n", "detector.preset"),
        ("[detector]\nmiss_rate = 0.1\n", "miss_rate"),
    ] {
        let cfg = tmp("detector.toml");
        std::fs::write(&cfg, toml).unwrap();
        let c = cfg.display().to_string();
        let o = godhs(&[
            "search",
            "--scene",
            "examples/flat.json",
            "--target",
            "orange",
            "--config",
            &c,
        ]);
        assert_eq!(o.status.code(), Some(2), "{toml}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{toml}: {}", stderr(&o));
    }
}

/// `godhs bench search` on the example flat, one target, the given strategies, into `out`.
fn bench_flat(strategies: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "bench",
        "search",
        "--houses",
        "examples/flat.json",
        "--targets-per-house",
        "1",
        "--strategies",
        strategies,
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    godhs(&args)
}

#[test]
fn bench_sweeps_the_detector_presets_on_the_same_episodes() {
    let out = tmp("noise-sweep");
    let o = bench_flat("godhs,godhs-plus", &out, &["--noise", "none,harsh", "--no-pictures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let records = std::fs::read_to_string(out.join("episodes.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> =
        records.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 4, "1 episode x 2 strategies x 2 presets");
    let harsh = lines.iter().filter(|r| r["noise"] == "harsh").count();
    assert_eq!(harsh, 2, "records of the perfect detector carry no noise field");
    assert_eq!(lines[0]["target"], lines[3]["target"], "the same episode under each preset");
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("## Robustness") && md.contains("| harsh | godhs-plus |"), "{md}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("OSR (%) against the detector preset"), "the sweep is plotted");
    // Another draw of the detector: the perfect detector's records stay, the noisy ones move.
    let redrawn = tmp("noise-sweep-redrawn");
    let args = ["--noise", "none,harsh", "--no-pictures", "--detector-seed", "5"];
    let o = bench_flat("godhs,godhs-plus", &redrawn, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let again: Vec<serde_json::Value> = std::fs::read_to_string(redrawn.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(again[0]["provenance"]["detector_seed"], 5);
    assert!(lines[0]["provenance"].get("detector_seed").is_none());
    let metrics = |r: &serde_json::Value| {
        let mut m = r["metrics"].as_object().unwrap().clone();
        m.retain(|k, _| !k.starts_with("wall_"));
        m
    };
    for (a, b) in lines.iter().zip(&again) {
        if a["noise"].is_null() {
            assert_eq!(metrics(a), metrics(b), "a perfect detector draws nothing");
        }
    }
    let moved = lines.iter().zip(&again).filter(|(a, b)| metrics(a) != metrics(b)).count();
    assert!(moved > 0, "harsh's records are a new draw");
    let o = bench_flat("godhs", &tmp("noise-bad"), &["--noise", "none,loud"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("loud") && stderr(&o).contains("fix:"), "{}", stderr(&o));
}

#[test]
fn bench_compare_pairs_two_runs_and_refuses_what_it_cannot_pair() {
    let (a, b) = (tmp("compare-a"), tmp("compare-b"));
    assert!(bench_flat("godhs,oracle", &a, &[]).status.success());
    let again = ["--episodes", &format!("{}/targets.jsonl", a.display()), "--no-dynamic"];
    assert!(bench_flat("godhs", &b, &again).status.success());
    let o = godhs(&["bench", "compare", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = stdout(&o);
    assert!(md.contains("## godhs (1 episodes") && md.contains("left out: oracle"), "{md}");
    let o = godhs(&["bench", "compare", a.to_str().unwrap(), b.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["strategies"][0]["metrics"][0]["metric"], "osr");
    // Two strategies of one run, paired.
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    let args = ["bench", "compare", a_s, a_s, "--strategy-a", "oracle", "--strategy-b", "godhs"];
    let o = godhs(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("## godhs - oracle (1 episodes"), "{}", stdout(&o));
    let args = ["bench", "compare", a_s, b_s, "--strategy-a", "godhs", "--strategy-b", "oracle"];
    let o = godhs(&args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`oracle`") && stderr(&o).contains("fix:"), "{}", stderr(&o));
    let o = godhs(&["bench", "compare", a_s, a_s, "--strategy-a", "godhs"]);
    assert_eq!(o.status.code(), Some(2), "--strategy-a needs --strategy-b: {}", stderr(&o));
    let o = godhs(&["bench", "compare", a.to_str().unwrap(), "no/such/run"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no/such/run") && stderr(&o).contains("fix:"), "{}", stderr(&o));
}

#[test]
fn bench_search_writes_every_output_on_the_flat() {
    let out = tmp("bench-search");
    let o = bench_flat("oracle,flat", &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("| oracle | 1 |"), "{}", stdout(&o));
    for f in [
        "episodes.jsonl",
        "targets.jsonl",
        "summary.md",
        "summary.csv",
        "summary.json",
        "report.html",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let lines = std::fs::read_to_string(out.join("episodes.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 2);
    let first: serde_json::Value = serde_json::from_str(lines.lines().next().unwrap()).unwrap();
    assert_eq!(first["provenance"]["reasoner"], "embedded");
    assert!(first["metrics"]["osr"].is_number());
    // Each record names the revision the binary was built from, the one `--version` prints.
    let version = stdout(&godhs(&["--version"]));
    let build = first["provenance"]["build"].as_str().expect("provenance.build");
    assert!(!build.is_empty());
    assert!(version.trim().ends_with(&format!("(git {build})")), "{version} against {build}");
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("Chosen episodes") && page.contains("oracle (best)"), "pictures");
    // Rerunning the written episode list gives the same table.
    let again = godhs(&[
        "bench",
        "search",
        "--episodes",
        out.join("targets.jsonl").to_str().unwrap(),
        "--strategies",
        "oracle,flat",
        "--no-pictures",
        "--out",
        tmp("bench-search-again").to_str().unwrap(),
    ]);
    assert!(again.status.success(), "{}", stderr(&again));
    // The result tables (the wall-time table after them varies run to run).
    let table = |s: &str| {
        s.lines()
            .take_while(|l| !l.starts_with("## Where the wall time goes"))
            .filter(|l| l.starts_with("| oracle") || l.starts_with("| flat"))
            .map(str::to_owned)
            .collect::<Vec<_>>()
    };
    assert_eq!(table(&stdout(&o)), table(&stdout(&again)));
    let md = stdout(&o);
    assert!(md.contains("## Where the wall time goes"), "{md}");
    assert!(md.contains("Simulated time over wall time per core"), "{md}");
    assert!(md.contains("| plan: IK |"), "{md}");
}

#[test]
fn bench_search_ablations_are_written_in_the_provenance_and_the_summary() {
    let run = |extra: &[&str], name: &str| {
        let out = tmp(name);
        let o = bench_flat("godhs", &out, &[&["--no-pictures"], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let lines = std::fs::read_to_string(out.join("episodes.jsonl")).unwrap();
        let first: serde_json::Value = serde_json::from_str(lines.lines().next().unwrap()).unwrap();
        (first["provenance"].clone(), stdout(&o))
    };
    let (p, table) = run(&[], "bench-ablation-none");
    assert_eq!((p["dynamic"].as_bool(), p["leftovers"].as_bool()), (Some(true), Some(true)));
    assert!(!table.contains("GODHS ablated"), "{table}");
    assert_eq!(p["reasoning_s_per_call"].as_f64(), Some(2.0));
    assert!(table.contains("charges 2 s of simulated time per reasoner call"), "{table}");
    let (p, table) = run(&["--no-dynamic", "--no-leftovers"], "bench-ablation-both");
    assert_eq!((p["dynamic"].as_bool(), p["leftovers"].as_bool()), (Some(false), Some(false)));
    assert!(table.contains("GODHS ablated: dynamic updates and leftovers off."), "{table}");
}

#[test]
fn bench_search_rejects_bad_flags_with_exit_2() {
    for (args, needle) in [
        (vec!["--houses", "examples/flat.json", "--strategies", "godhs,bogus"], "--strategies"),
        (vec!["--houses", "examples/flat.json", "--targets-per-house", "0"], "--targets-per-house"),
        (vec!["--houses", "examples/flat.json", "--episode-timeout-s", "0"], "--episode-timeout-s"),
        (vec!["--strategies", "godhs"], "--houses"),
        (vec!["--houses", "examples/flat.json", "--reasoner", "nope"], "--reasoner"),
        (vec!["--episodes", "examples/flat.json"], "--episodes"),
        (vec!["--houses", "examples/flat.json", "--reasoning-s", "NaN"], "--reasoning-s"),
    ] {
        let mut full = vec!["bench", "search", "--out"];
        let out = tmp("bench-bad");
        full.push(out.to_str().unwrap());
        full.extend(args.iter().copied());
        let o = godhs(&full);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn bench_search_counts_a_missing_house_as_failed_and_goes_on() {
    let out = tmp("bench-missing");
    let o = godhs(&[
        "bench",
        "search",
        "--houses",
        "no/such/house.json",
        "examples/flat.json",
        "--targets-per-house",
        "1",
        "--strategies",
        "oracle",
        "--no-pictures",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = stdout(&o);
    assert!(md.contains("Failed episodes: 1"), "{md}");
    assert!(md.contains("no/such/house.json"), "{md}");
    assert!(md.contains("| oracle | 1 |"), "{md}");
}

#[test]
fn render_draws_a_trace_as_svg_and_png() {
    let trace = tmp("render-trace.jsonl");
    let o = godhs(&[
        "search",
        "--scene",
        "examples/flat.json",
        "--target",
        "orange",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = tmp("render.svg");
    let o = godhs(&[
        "render",
        "--scene",
        "examples/flat.json",
        "--trace",
        trace.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("target found"));
    let png = tmp("render.png");
    let o = godhs(&["render", "--scene", "examples/flat.json", "--out", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn render_rejects_bad_input_with_exit_2() {
    let bad = tmp("bad-trace.jsonl");
    std::fs::write(&bad, "{\"event\": \"nonsense\"}\n").unwrap();
    for (args, needle) in [
        (vec!["--scene", "examples/flat.json", "--out", "x.txt"], ".svg or a .png"),
        (
            vec!["--scene", "examples/flat.json", "--trace", "no/such.jsonl", "--out", "x.svg"],
            "cannot read",
        ),
        (
            vec![
                "--scene",
                "examples/flat.json",
                "--trace",
                bad.to_str().unwrap(),
                "--out",
                "x.svg",
            ],
            "line 1",
        ),
    ] {
        let mut full = vec!["render"];
        full.extend(args.iter().copied());
        let o = godhs(&full);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn bench_search_reruns_a_subset_of_the_episode_list_exactly() {
    let out = tmp("bench-subset");
    let o = godhs(&[
        "bench",
        "search",
        "--houses",
        "examples/flat.json",
        "--targets-per-house",
        "2",
        "--strategies",
        "random",
        "--seed",
        "3",
        "--no-pictures",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let list = std::fs::read_to_string(out.join("targets.jsonl")).unwrap();
    assert_eq!(list.lines().count(), 2);
    let second = tmp("bench-subset-second.jsonl");
    std::fs::write(&second, format!("{}\n", list.lines().nth(1).unwrap())).unwrap();
    let again = tmp("bench-subset-again");
    let o = godhs(&[
        "bench",
        "search",
        "--episodes",
        second.to_str().unwrap(),
        "--strategies",
        "random",
        "--no-pictures",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let metrics = |dir: &Path, n: usize| -> serde_json::Value {
        let text = std::fs::read_to_string(dir.join("episodes.jsonl")).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(text.lines().nth(n).unwrap()).unwrap();
        v["metrics"].as_object_mut().unwrap().retain(|k, _| !k.starts_with("wall_"));
        v["metrics"].clone()
    };
    assert_eq!(metrics(&out, 1), metrics(&again, 0));
}

#[test]
fn lm_reasoners_explain_what_they_need() {
    let o = godhs(&[
        "search",
        "--scene",
        "examples/flat.json",
        "--target",
        "orange",
        "--reasoner",
        "lm:no/such/model.gguf",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    if cfg!(feature = "llm") {
        assert!(err.contains("no/such/model.gguf") && err.contains("model fetch"), "{err}");
    } else {
        assert!(err.contains("`llm` feature") && err.contains("cmake"), "{err}");
    }
    let o = godhs(&[
        "ask",
        "sort-rooms",
        "--target",
        "orange",
        "--rooms",
        "kitchen",
        "--reasoner",
        "lm:",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("GGUF"), "{}", stderr(&o));
}

/// A full search with each language-model reasoner on the example flat (scripts/lm-tests).
#[cfg(feature = "llm")]
#[test]
#[ignore = "needs a GGUF model: set GODHS_TEST_GGUF (godhs model fetch smollm2 prints a path)"]
fn searches_with_a_real_language_model() {
    let model = std::env::var("GODHS_TEST_GGUF").expect("set GODHS_TEST_GGUF to a .gguf file");
    let model = std::fs::canonicalize(&model).expect("the model file exists");
    for kind in ["lm", "embedded+lm"] {
        let spec = format!("{kind}:{}", model.display());
        let o = godhs(&[
            "search",
            "--scene",
            "examples/flat.json",
            "--target",
            "orange",
            "--reasoner",
            &spec,
        ]);
        assert!(o.status.success(), "{kind}: {}", stderr(&o));
        let out = stdout(&o);
        assert!(out.contains("outcome: found"), "{kind}: {out}");
        println!(
            "{kind}: {}",
            out.lines()
                .filter(|l| l.contains("OSR") || l.contains("outcome"))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
}

#[test]
fn reasoner_eval_scores_levels_and_breaks_down_the_losses() {
    let args = [
        "reasoner",
        "eval",
        "--houses",
        "crates/godhs-scene/tests/fixtures/procthor-mini.jsonl",
        "--assets",
        "crates/godhs-scene/tests/fixtures/assets-mini.json",
    ];
    let o = godhs(&[&args[..], &["--breakdown"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for want in [
        "room top-1",
        "room top-1, types asked once",
        "FREQ. x COUNT",
        "carrier MRR, types asked once",
        "InferRoom, 10 types",
        "room level, largest losses",
        "TARGET IN ITS TRUE ROOM TYPE",
        "carrier level, largest losses",
    ] {
        assert!(text.contains(want), "{want} missing:\n{text}");
    }
    let o = godhs(&[&args[..], &["--json"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["houses"], 2);
    assert_eq!(v["infer_room"]["search_types"], 10);
    let acc = v["infer_room"]["accuracy_search_types"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&acc));
    assert!(v["room"]["top1"].as_f64().unwrap() > v["room"]["uniform_top1"].as_f64().unwrap());
    for key in ["frequency_per_room_top1", "types_asked_once_top1", "types_asked_once_mrr"] {
        let x = v["room"][key].as_f64().unwrap_or(-1.0);
        assert!((0.0..=1.0).contains(&x), "{key}: {x}");
    }
    for key in ["frequency_per_carrier_mrr", "types_asked_once_mrr"] {
        let x = v["carrier"][key].as_f64().unwrap_or(-1.0);
        assert!((0.0..=1.0).contains(&x), "carrier {key}: {x}");
    }
}

/// The records of a run without the fields that depend on the machine (wall times, and the
/// provenance's shard): what must be equal between a run and its merged shards.
fn comparable_records(dir: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("episodes.jsonl")).unwrap();
    text.lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            let o = v.as_object_mut().unwrap();
            o.remove("wall_ms");
            o.remove("explore_wall_ms");
            o["provenance"].as_object_mut().unwrap().remove("shard");
            if let Some(m) = o.get_mut("metrics").and_then(|m| m.as_object_mut()) {
                m.retain(|k, _| !k.starts_with("wall_"));
            }
            v
        })
        .collect()
}

#[test]
fn three_merged_shards_equal_one_run_episode_by_episode() {
    let mut scenes = Vec::new();
    for seed in 0..4 {
        let p = tmp(&format!("shard-scene-{seed}.json"));
        let o = godhs(
            &["scene", "generate", "--rooms", "2", "--seed", &seed.to_string(), "--out"]
                .into_iter()
                .chain([p.to_str().unwrap()])
                .collect::<Vec<_>>(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        scenes.push(p.to_str().unwrap().to_owned());
    }
    let bench = |out: &Path, extra: &[&str]| {
        let mut args = vec!["bench", "search", "--houses"];
        args.extend(scenes.iter().map(String::as_str));
        args.extend([
            "--strategies",
            "godhs,coverage,oracle",
            "--targets-per-house",
            "1",
            "--no-pictures",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]);
        args.extend(extra);
        let o = godhs(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    };
    let whole = tmp("shard-whole");
    bench(&whole, &[]);
    let parts: Vec<PathBuf> = (1..=3).map(|k| tmp(&format!("shard-{k}"))).collect();
    for (k, p) in parts.iter().enumerate() {
        bench(p, &["--shard", &format!("{}/3", k + 1)]);
    }
    // Shard 1 holds houses 0 and 3, shard 2 house 1, shard 3 house 2.
    assert_eq!(comparable_records(&parts[0]).len(), 2 * 3);
    let merged = tmp("shard-merged");
    // Given in any order.
    let o = godhs(&[
        "bench",
        "merge",
        parts[2].to_str().unwrap(),
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(comparable_records(&merged), comparable_records(&whole));
    let targets = |d: &Path| std::fs::read_to_string(d.join("targets.jsonl")).unwrap();
    assert_eq!(targets(&merged), targets(&whole));
    let table = |d: &Path| {
        let s = std::fs::read_to_string(d.join("summary.md")).unwrap();
        // The result tables (the wall-time table after them varies run to run).
        s.lines()
            .take_while(|l| !l.starts_with("## Where the wall time goes"))
            .filter(|l| l.starts_with("| godhs") || l.starts_with("| oracle"))
            .map(str::to_owned)
            .collect::<Vec<_>>()
    };
    assert_eq!(table(&merged), table(&whole));
    // A run summarised again from its records gives the same tables.
    let again = tmp("shard-whole-again");
    let o = godhs(&[
        "bench",
        "summarize",
        whole.join("episodes.jsonl").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(table(&again), table(&whole));
    let o = godhs(&["bench", "summarize", "no-such-run"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no-such-run"), "{}", stderr(&o));

    // Refusals: a shard missing, a shard twice, shards of different runs, a whole run.
    let refuse = |dirs: &[&Path], needle: &str| {
        let mut args = vec!["bench", "merge"];
        args.extend(dirs.iter().map(|d| d.to_str().unwrap()));
        let out = tmp("shard-refused");
        args.extend(["--out", out.to_str().unwrap()]);
        let o = godhs(&args);
        assert_eq!(o.status.code(), Some(2), "{dirs:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{dirs:?}: {}", stderr(&o));
    };
    refuse(&[&parts[0], &parts[1]], "shard 3/3 is missing");
    refuse(&[&parts[0], &parts[0], &parts[1], &parts[2]], "given twice");
    refuse(&[&whole], "run without --shard");
    let broken = tmp("shard-broken");
    std::fs::create_dir_all(&broken).unwrap();
    std::fs::write(broken.join("episodes.jsonl"), "{\"house_no\": 0, trunc").unwrap();
    refuse(&[&parts[0], &broken, &parts[2]], "episodes.jsonl:1: not JSON");
    let other = tmp("shard-other-seed");
    bench(&other, &["--shard", "2/3", "--seed", "7"]);
    refuse(&[&parts[0], &other, &parts[2]], "differ in seed");
    for bad in ["3/2", "0/0", "a/b"] {
        let out = tmp("shard-bad");
        let o = godhs(&[
            "bench",
            "search",
            "--houses",
            &scenes[0],
            "--shard",
            bad,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--shard"), "{bad}: {}", stderr(&o));
    }
}

#[test]
fn a_search_is_recorded_read_back_and_refused_where_it_cannot_be_written() {
    let path = tmp("flat.mcap");
    let p = path.to_str().unwrap();
    let o =
        godhs(&["search", "--scene", "examples/flat.json", "--target", "orange", "--record", p]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = godhs(&["record", "info", p]);
    assert!(o.status.success(), "{}", stderr(&o));
    let info = stdout(&o);
    for want in ["state:     complete", "/tf", "/map", "/godhs/markers", "outcome: found"] {
        assert!(info.contains(want), "{want}: {info}");
    }
    // the picture from the recording, carriers labelled
    let svg = tmp("from-record.svg");
    let o = godhs(&[
        "render",
        "--scene",
        "examples/flat.json",
        "--record",
        p,
        "--labels",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.contains(">fridge</tspan>"), "carrier labels");
    assert!(drawing.contains("orange: godhs"), "the title from the recorded trace");
    // a copy cut short is reported as such, with what it holds
    let bytes = std::fs::read(&path).unwrap();
    let cut = tmp("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = godhs(&["record", "info", "--json", cut.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["truncated"].is_string(), "{v}");
    assert_eq!(v["metadata"]["godhs"]["target"], "orange");
    // not a recording at all
    let o = godhs(&["record", "info", "examples/flat.json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not an MCAP file"), "{}", stderr(&o));
    // a path that cannot be written: refused before the search, which prints nothing
    let o = godhs(&[
        "search",
        "--scene",
        "examples/flat.json",
        "--target",
        "orange",
        "--record",
        "/nonexistent-dir/run.mcap",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--record /nonexistent-dir/run.mcap"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty(), "{}", stdout(&o));
    let o = godhs(&[
        "render",
        "--scene",
        "examples/flat.json",
        "--record",
        p,
        "--trace",
        p,
        "--out",
        "x.svg",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn bench_search_records_the_chosen_strategies_episodes_and_changes_no_result() {
    let scene = tmp("rec-scene.json");
    let o = godhs(&[
        "scene",
        "generate",
        "--rooms",
        "2",
        "--seed",
        "3",
        "--out",
        scene.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let run = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "bench",
            "search",
            "--houses",
            scene.to_str().unwrap(),
            "--strategies",
            "godhs,coverage",
            "--targets-per-house",
            "2",
            "--no-pictures",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        godhs(&args)
    };
    let (plain, recorded, files) = (tmp("rec-plain"), tmp("rec-recorded"), tmp("rec-files"));
    let o = run(&plain, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let files_arg = files.to_str().unwrap();
    let o = run(&recorded, &["--record-episodes", files_arg, "--record-strategies", "godhs"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut names: Vec<String> = std::fs::read_dir(&files)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["episode-00000-godhs.mcap", "episode-00001-godhs.mcap"]);
    let o = godhs(&["record", "info", files.join(&names[0]).to_str().unwrap()]);
    assert!(stdout(&o).contains("state:     complete"), "{}", stdout(&o));
    let results = |dir: &Path| -> Vec<serde_json::Value> {
        std::fs::read_to_string(dir.join("episodes.jsonl"))
            .unwrap()
            .lines()
            .map(|l| {
                let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
                // wall-clock fields differ from run to run
                let m = v["metrics"].as_object_mut().unwrap();
                m.retain(|k, _| !k.starts_with("wall_"));
                serde_json::json!([v["episode"], v["strategy"], v["outcome"], v["metrics"]])
            })
            .collect()
    };
    assert_eq!(results(&plain), results(&recorded), "recording changes no result");
    let o =
        run(&tmp("rec-bad"), &["--record-episodes", files_arg, "--record-strategies", "oracle"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not among --strategies"), "{}", stderr(&o));
}

#[test]
fn search_reads_a_request_in_words_and_says_how_before_searching() {
    let o = godhs(&["search", "--scene", "examples/flat.json", "--request", "the orange"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let read = out.find("read as:").expect("the reading is said");
    let found = out.find("FOUND orange").expect("the orange is found");
    assert!(read < found, "{out}");
    assert!(out.contains("verify-find"), "{out}");
    let o = godhs(&["search", "--scene", "examples/flat.json", "--request", "some fruit"]);
    assert!(stdout(&o).contains("fruit (category:"), "{}", stdout(&o));
    assert!(stdout(&o).contains("outcome: found"), "{}", stdout(&o));
    let o = godhs(&["search", "--scene", "examples/flat.json", "--target", "the orange"]);
    assert!(stderr(&o).contains("use --request"), "{}", stderr(&o));
}

#[test]
fn bad_requests_get_clear_messages() {
    let search = |request: &str, extra: &[&str]| {
        let mut args = vec!["search", "--scene", "examples/flat.json", "--request", request];
        args.extend_from_slice(extra);
        godhs(&args)
    };
    for (request, says) in
        [("   ", "empty"), ("the my please", "names no object"), ("\u{7}\u{1b}", "empty")]
    {
        let o = search(request, &[]);
        assert_eq!(o.status.code(), Some(2), "{request:?}");
        assert!(stderr(&o).contains(says), "{request:?}: {}", stderr(&o));
    }
    let long = "orange ".repeat(1500);
    let o = search(&long, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("characters long"), "{}", stderr(&o));
    let o = search("a unicorn", &["--strict"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unicorn") && stderr(&o).contains("--strict"), "{}", stderr(&o));
    let o = godhs(&["search", "--scene", "examples/flat.json", "--request", "x", "--target", "y"]);
    assert_eq!(o.status.code(), Some(2));
    let o = godhs(&["search", "--scene", "examples/flat.json"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn bench_requests_reports_the_corpora() {
    let o = godhs(&["bench", "requests", "--repeat", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("development corpus: ") && stdout(&o).contains("held-out corpus"));
    let o = godhs(&["bench", "requests", "--corpus", "no/such.tsv"]);
    assert_eq!(o.status.code(), Some(2));
}

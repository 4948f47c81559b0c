//! `godhs bench compare` on synthetic runs written as `episodes.jsonl`: identical runs differ by
//! nothing, a run better on every episode is better with an interval that excludes 0, failures
//! count as not found, and runs over different episodes or broken files are refused by name.

use std::path::PathBuf;

use godhs_bench::{compare, comparison_markdown, read_run, CompareError};

fn line(house: usize, ep: usize, strategy: &str, osr: f64, time: f64, ok: bool) -> String {
    let metrics = if ok {
        format!(
            r#","metrics":{{"osr":{osr},"r_r":{osr},"r_c":{osr},"r_i":{osr},"success":true,"spl":0.5,"base_path_m":10.0,"time":{{"total_s":{time},"reasoning_s":0.0}},"reasoner_calls":3}}"#
        )
    } else {
        String::new()
    };
    format!(
        r#"{{"house_no":{house},"episode":{ep},"target":"t{ep}","strategy":"{strategy}","status":"{}","provenance":{{"git":"abc"}}{metrics}}}"#,
        if ok { "ok" } else { "failed" }
    )
}

fn write(name: &str, lines: &[String]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("godhs-compare-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("episodes.jsonl"), lines.join("\n") + "\n").unwrap();
    dir
}

/// 20 houses of 3 episodes; OSR `base + shift` (house-dependent base), time `100 + 10 shift`.
fn run(name: &str, shift: f64, strategies: &[&str]) -> PathBuf {
    let mut lines = Vec::new();
    for h in 0..20 {
        for e in 0..3 {
            for s in strategies {
                let base = 0.1 + 0.02 * (h % 7) as f64;
                lines.push(line(h, h * 3 + e, s, base + shift, 100.0 + 10.0 * shift, true));
            }
        }
    }
    write(name, &lines)
}

#[test]
fn identical_runs_differ_by_nothing() {
    let a = read_run(&run("same-a", 0.0, &["godhs", "coverage"])).unwrap();
    let b = read_run(&run("same-b", 0.0, &["godhs", "coverage"])).unwrap();
    let c = compare(&a, &b, 0).unwrap();
    assert_eq!((c.episodes, c.houses, c.strategies.len()), (60, 20, 2));
    for s in &c.strategies {
        for m in &s.metrics {
            assert_eq!((m.better, m.worse, m.equal), (0, 0, 60), "{}", m.metric);
            assert_eq!(m.diff.mean, 0.0);
            assert_eq!(m.sign_p, 1.0);
        }
    }
}

#[test]
fn a_run_better_on_every_episode_is_better_beyond_its_interval() {
    let a = read_run(&run("better-a", 0.05, &["godhs"])).unwrap();
    let b = read_run(&run("better-b", 0.0, &["godhs"])).unwrap();
    let c = compare(&a, &b, 0).unwrap();
    let osr = &c.strategies[0].metrics[0];
    assert_eq!(osr.metric, "osr");
    assert_eq!((osr.better, osr.worse, osr.equal), (60, 0, 0));
    assert!((osr.diff.mean + 0.05).abs() < 1e-9 && osr.diff.hi < 0.0, "{:?}", osr.diff);
    assert!(osr.sign_p < 1e-15);
    let time = c.strategies[0].metrics.iter().find(|m| m.metric == "time_s").unwrap();
    assert!((time.diff.mean + 0.5).abs() < 1e-9);
    let md = comparison_markdown(&c);
    assert!(md.contains("| -5.000 [-5.000, -5.000] | 60 | 0 | 0 |"), "{md}");
}

#[test]
fn a_failed_episode_counts_as_not_found_and_leaves_time_out() {
    let a = write(
        "fail-a",
        &[line(0, 0, "godhs", 0.2, 50.0, true), line(1, 1, "godhs", 0.4, 70.0, true)],
    );
    let b = write(
        "fail-b",
        &[line(0, 0, "godhs", 0.2, 40.0, true), line(1, 1, "godhs", 0.0, 0.0, false)],
    );
    let c = compare(&read_run(&a).unwrap(), &read_run(&b).unwrap(), 0).unwrap();
    let s = &c.strategies[0];
    assert_eq!((s.failed_a, s.failed_b), (0, 1));
    let osr = &s.metrics[0];
    assert_eq!((osr.pairs, osr.better, osr.worse, osr.equal), (2, 0, 1, 1));
    assert!((osr.mean_b - 0.6).abs() < 1e-12, "(0.2 + 1.0) / 2");
    let time = s.metrics.iter().find(|m| m.metric == "time_s").unwrap();
    assert_eq!((time.pairs, time.better), (1, 1));
    assert!((time.diff.mean + 10.0).abs() < 1e-12);
}

#[test]
fn runs_over_different_episodes_are_refused_with_examples() {
    let a = read_run(&run("diff-a", 0.0, &["godhs"])).unwrap();
    let b = write("diff-b", &[line(0, 0, "godhs", 0.1, 1.0, true)]);
    let e = compare(&a, &read_run(&b).unwrap(), 0).unwrap_err();
    assert!(matches!(e, CompareError::EpisodesDiffer { only_a: 59, only_b: 0, .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("A: house 0 episode 1 (t1)") && msg.contains("--episodes"), "{msg}");
    let other = read_run(&run("diff-c", 0.0, &["flat"])).unwrap();
    let e = compare(&a, &other, 0).unwrap_err();
    assert!(e.to_string().contains("no strategy is in both runs (A: godhs; B: flat)"), "{e}");
}

#[test]
fn broken_files_are_named_with_their_line() {
    let missing = std::env::temp_dir().join("godhs-compare-no-such-run");
    let e = read_run(&missing).unwrap_err().to_string();
    assert!(e.contains("godhs-compare-no-such-run") && e.contains("fix:"), "{e}");
    let cut =
        write("cut", &[line(0, 0, "godhs", 0.1, 1.0, true), "{\"house_no\": 1, \"epis".into()]);
    let e = read_run(&cut).unwrap_err().to_string();
    assert!(e.contains("episodes.jsonl:2: not JSON"), "{e}");
    let no_field = write("nofield", &[r#"{"house_no":0,"episode":0,"strategy":"godhs"}"#.into()]);
    let e = read_run(&no_field).unwrap_err().to_string();
    assert!(e.contains(":1: no `target`"), "{e}");
    let twice =
        write("twice", &[line(0, 0, "godhs", 0.1, 1.0, true), line(0, 0, "godhs", 0.2, 1.0, true)]);
    let e = read_run(&twice).unwrap_err().to_string();
    assert!(e.contains(":2: house 0 episode 0 (t0), godhs appears twice"), "{e}");
    let empty = write("empty", &[]);
    assert!(matches!(read_run(&empty), Err(CompareError::Empty { .. })));
}

#[test]
fn a_run_is_named_by_the_binary_that_made_it_where_its_records_say() {
    let older = read_run(&run("revision-older", 0.0, &["godhs"])).unwrap();
    assert_eq!(older.git, "abc", "a record without `build` is named by its work tree");
    let stamped: Vec<String> =
        std::fs::read_to_string(run("revision-stamped", 0.0, &["godhs"]).join("episodes.jsonl"))
            .unwrap()
            .lines()
            .map(|l| l.replace(r#"{"git":"abc"}"#, r#"{"git":"abc","build":"def-dirty"}"#))
            .collect();
    let stamped = read_run(&write("revision-stamped", &stamped)).unwrap();
    assert_eq!(stamped.git, "def-dirty");
}

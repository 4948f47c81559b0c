//! The ROS 2 bridge end to end over DDS on this machine (feature `ros2`): `godhs sim ros2`
//! serves the example flat, `godhs ros2 search` finds the orange through it, looking at the same
//! rooms, carriers and features in the same order as `godhs search`; and with no robot on the
//! domain the search stops within its timeout, naming the topic. Every process is bounded: the
//! server serves for a fixed time, the client's waits all have timeouts.
#![cfg(feature = "ros2")]

use std::path::PathBuf;
use std::process::{Command, Stdio};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_godhs")
}

fn flat() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/flat.json")
}

/// A DDS domain of this test run's own, so parallel runs do not meet.
fn domain(offset: u32) -> String {
    (20 + (std::process::id() + offset) % 200).to_string()
}

/// The units a trace looked at, in order: rooms entered, carriers scanned, views, the find.
fn units(trace: &str) -> Vec<(String, String, String)> {
    trace
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|e| {
            matches!(e["event"].as_str(), Some("enter_room" | "scan" | "view" | "found" | "skip"))
        })
        .map(|e| {
            let s = |k: &str| e[k].as_str().map(str::to_owned).unwrap_or_else(|| e[k].to_string());
            (s("event"), s("room"), format!("{} {}", s("carrier"), s("feature")))
        })
        .collect()
}

/// What the search decided, in order: rooms entered, units looked at (a unit's views merged)
/// and the find. Over DDS the base settles within `ARRIVED_M` of each goal, so which carrier is
/// nearest for the next focused scan, and how many of a unit's views pass before the find, may
/// differ from the in-process robot's exact poses (seen on 2026-12-23: 3 of 4 runs scanned the
/// kitchen in another order and saw the orange one view earlier); the scans are compared as a
/// set.
fn decided(u: &[(String, String, String)]) -> Vec<(String, String, String)> {
    let mut out: Vec<(String, String, String)> = Vec::new();
    for x in u.iter().filter(|x| x.0 != "scan") {
        if out.last().is_some_and(|l| l.0 == "view" && x.0 == "view" && l.2 == x.2) {
            continue;
        }
        out.push(x.clone());
    }
    out
}

/// `godhs sim ros2` serving the flat on domain `d` for `serve_s` seconds, with `faults`.
fn serve_flat(d: &str, serve_s: &str, faults: &[&str]) -> std::process::Child {
    serve_flat_with(d, serve_s, faults, None)
}

/// [`serve_flat`] with a godhs.toml for the server.
fn serve_flat_with(
    d: &str,
    serve_s: &str,
    faults: &[&str],
    config: Option<&std::path::Path>,
) -> std::process::Child {
    let mut cmd = Command::new(bin());
    cmd.args(["sim", "ros2", "--serve-s", serve_s, "--scene"]).arg(flat()).env("ROS_DOMAIN_ID", d);
    if let Some(c) = config {
        cmd.arg("--config").arg(c);
    }
    for f in faults {
        cmd.args(["--fault", f]);
    }
    cmd.stderr(Stdio::null()).spawn().unwrap()
}

#[test]
fn the_orange_is_found_over_dds_in_the_same_order_as_in_process() {
    let dir = tempfile_dir("ros2-e2e");
    let in_trace = dir.join("in.jsonl");
    let out = Command::new(bin())
        .args(["search", "--target", "orange", "--trace"])
        .arg(&in_trace)
        .arg("--scene")
        .arg(flat())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let d = domain(0);
    let mut server = serve_flat(&d, "90", &[]);
    let ros_trace = dir.join("ros2.jsonl");
    let t0 = std::time::Instant::now();
    let out = Command::new(bin())
        .args(["ros2", "search", "--target", "orange", "--trace"])
        .arg(&ros_trace)
        .arg("--scene")
        .arg(flat())
        .env("ROS_DOMAIN_ID", &d)
        .output()
        .unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let _ = server.kill();
    let _ = server.wait();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("found orange") || stdout.contains("found"), "{stdout}");
    let a = units(&std::fs::read_to_string(&in_trace).unwrap());
    let b = units(&std::fs::read_to_string(&ros_trace).unwrap());
    assert!(a.iter().any(|u| u.0 == "found" && u.2.starts_with("fridge")), "{a:?}");
    assert_eq!(decided(&a), decided(&b), "in process (left) and over ROS 2 (right)");
    let scanned = |u: &[(String, String, String)]| {
        let mut v: Vec<String> = u.iter().filter(|x| x.0 == "scan").map(|x| x.2.clone()).collect();
        v.sort();
        v
    };
    assert_eq!(scanned(&a), scanned(&b), "the same carriers scanned: {a:?}\n{b:?}");
    eprintln!("two-process search over DDS: {wall:.2} s wall; {stderr}");
}

/// Runs `ros2 search` for the orange on the flat with `toml` as its godhs.toml, on a domain of
/// its own where no robot answers; its exit code, stderr and wall seconds.
fn search_without_robot(name: &str, toml: &str, offset: u32) -> (Option<i32>, String, f64) {
    let dir = tempfile_dir(name);
    let cfg = dir.join("godhs.toml");
    std::fs::write(&cfg, toml).unwrap();
    let t0 = std::time::Instant::now();
    let out = Command::new(bin())
        .args(["ros2", "search", "--target", "orange", "--config"])
        .arg(&cfg)
        .arg("--scene")
        .arg(flat())
        .env("ROS_DOMAIN_ID", domain(offset))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (out.status.code(), stderr, t0.elapsed().as_secs_f64())
}

#[test]
fn with_no_robot_the_search_stops_in_time_naming_the_map_topic() {
    let (code, stderr, wall_s) =
        search_without_robot("ros2-none", "[ros2]\nmap_timeout_s = 2.0\n", 1);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("/map") && stderr.contains("fix:"), "{stderr}");
    assert!(wall_s < 30.0);
}

#[test]
fn bad_flags_are_refused_with_a_fix_before_anything_starts() {
    for args in [
        &["ros2", "search", "--target", "orange", "--max-time-s=-1"][..],
        &["ros2", "serve", "--serve-s", "0"][..],
        &["ros2", "search", "--target", " "][..],
        &["ros2", "find", "--target", "orange", "--timeout-s", "nan"][..],
        &["sim", "ros2", "--serve-s=-5", "--scene", "examples/flat.json"][..],
        &["sim", "ros2", "--fault", "explode:1", "--scene", "examples/flat.json"][..],
        &["sim", "ros2", "--fault", "reject-nav:0", "--scene", "examples/flat.json"][..],
    ] {
        let out = Command::new(bin())
            .args(args)
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
            .env("ROS_DOMAIN_ID", domain(9))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("fix") || stderr.contains("name the object"), "{args:?}: {stderr}");
    }
}

#[test]
fn a_bad_ros2_table_is_refused_before_anything_starts() {
    let dir = tempfile_dir("ros2-bad");
    let cfg = dir.join("godhs.toml");
    std::fs::write(&cfg, "[ros2]\nservice_mapping = \"zenoh\"\n").unwrap();
    let out = Command::new(bin())
        .args(["sim", "ros2", "--serve-s", "1", "--config"])
        .arg(&cfg)
        .arg("--scene")
        .arg(flat())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("ros2.service_mapping") && stderr.contains("fix:"), "{stderr}");
}

/// Serves the flat with `faults` on a domain of its own, runs one search for the orange against
/// it with short timeouts, and gives the search's exit code, stdout, stderr and trace.
fn search_against(faults: &[&str], offset: u32) -> (Option<i32>, String, String, String) {
    search_with(faults, "", offset)
}

/// [`search_against`] with more `[ros2]` keys for the client.
fn search_with(faults: &[&str], keys: &str, offset: u32) -> (Option<i32>, String, String, String) {
    search_served(faults, keys, offset, false)
}

/// [`search_with`], the server given the client's godhs.toml too when `shared`.
fn search_served(
    faults: &[&str],
    keys: &str,
    offset: u32,
    shared: bool,
) -> (Option<i32>, String, String, String) {
    let dir = tempfile_dir(&format!("ros2-fault-{offset}"));
    let cfg = dir.join("godhs.toml");
    // The server explores the flat before it publishes: on a slow or loaded machine that took
    // over 20 s here once. A healthy run returns as soon as the map and carriers arrive.
    std::fs::write(&cfg, format!("[ros2]\nresponse_timeout_s = 2.0\nmap_timeout_s = 60.0\n{keys}"))
        .unwrap();
    let d = domain(offset);
    let mut server = serve_flat_with(&d, "60", faults, shared.then_some(cfg.as_path()));
    let trace = dir.join("trace.jsonl");
    let out = Command::new(bin())
        .args(["ros2", "search", "--target", "orange", "--config"])
        .arg(&cfg)
        .arg("--trace")
        .arg(&trace)
        .arg("--scene")
        .arg(flat())
        .env("ROS_DOMAIN_ID", &d)
        .output()
        .unwrap();
    let _ = server.kill();
    let _ = server.wait();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        std::fs::read_to_string(&trace).unwrap_or_default(),
    )
}

#[test]
fn a_rejected_navigation_goal_is_skipped_and_the_search_goes_on() {
    let (code, stdout, stderr, _) = search_against(&["reject-nav:1"], 2);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("rejected the goal"), "{stdout}");
    assert!(stdout.contains("outcome: found"), "{stdout}");
    assert!(failed_goals(&stderr, "navigate_to_pose") >= 1, "{stderr}");
}

#[test]
fn an_aborted_arm_goal_is_skipped_and_the_search_goes_on() {
    let (code, stdout, stderr, _) = search_against(&["abort-arm:1"], 3);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("ended Aborted") && stdout.contains("code -4"), "{stdout}");
    assert!(failed_goals(&stderr, "follow_joint_trajectory") >= 1, "{stderr}");
    assert!(stdout.contains("outcome:"), "{stdout}");
}

#[test]
fn a_robot_that_vanishes_ends_the_search_as_a_robot_fault_with_its_trace() {
    let t0 = std::time::Instant::now();
    let (code, stdout, stderr, trace) = search_against(&["vanish-after:3"], 4);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("outcome: robot_fault"), "{stdout}");
    assert!(trace.lines().count() > 3 && trace.contains("\"event\":\"end\""), "{trace}");
    assert!(t0.elapsed().as_secs_f64() < 45.0, "bounded: {:?}", t0.elapsed());
}

#[test]
fn malformed_messages_are_refused_and_named_and_the_search_goes_on() {
    let (code, stdout, stderr, _) = search_against(&["malformed"], 5);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("outcome: found"), "{stdout}");
    assert!(
        stderr.contains("refused: /tf: map -> base_link is not a finite transform"),
        "{stderr}"
    );
    assert!(stderr.contains("refused: /joint_states: 7 names but 6 positions"), "{stderr}");
    assert!(stderr.contains("refused: /godhs/trail: the path is in frame `odom`"), "{stderr}");
}

#[test]
fn a_robot_that_cannot_open_carriers_skips_insides_and_says_so() {
    let (code, stdout, stderr, _) = search_with(&[], "open_service = \"\"\n", 7);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("opening carriers") && stdout.contains("not supported"), "{stdout}");
    assert!(stdout.contains("outcome:"), "{stdout}");
}

#[test]
fn a_search_told_its_detector_misses_confirms_its_find() {
    // The served detector is perfect; the search takes it to be `realistic` (the [detector]
    // table), so the orange it sees must be seen again before it counts.
    let (code, stdout, stderr, trace) =
        search_with(&[], "\n[detector]\npreset = \"realistic\"\n", 10);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("outcome: found"), "{stdout}");
    // A perfect model ends the search at the first view that shows the orange.
    let seen = trace.matches("\"target_seen\":true").count();
    assert!(seen >= 2, "the find was seen again before it counted ({seen} views): {trace}");
}

#[test]
fn a_served_detector_that_misses_is_searched_with_its_model() {
    // The simulator serves `realistic` and the search is told so (the same [detector] table):
    // every find is seen twice, and a bad preset is refused before anything is served.
    let (code, stdout, stderr, trace) =
        search_served(&[], "\n[detector]\npreset = \"realistic\"\n", 12, true);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("outcome:"), "{stdout}");
    if stdout.contains("outcome: found") {
        let seen = trace.matches("\"target_seen\":true").count();
        assert!(seen >= 2, "the find was seen again before it counted ({seen} views): {trace}");
    }
    // Bad presets are refused (exit 2) before serving; the flag alone (no file) picks the
    // served model, and the server says which.
    for (flag, serve_s, code, needle) in [
        ("blurry", "1", 2, "not a detector preset"),
        ("none,harsh", "1", 2, "one preset"),
        ("harsh", "0.5", 0, "detector harsh"),
        ("none", "0.5", 0, "detector perfect"),
    ] {
        let o = Command::new(bin())
            .args(["sim", "ros2", "--serve-s", serve_s, "--noise", flag, "--scene"])
            .arg(flat())
            .env("ROS_DOMAIN_ID", domain(13))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{flag}: {err}");
        assert!(err.contains(needle), "{flag}: {err}");
    }
}

#[test]
fn a_bad_detector_table_is_refused_before_waiting_for_a_robot() {
    let toml = "[ros2]\nmap_timeout_s = 60.0\n[detector]\nmiss_per_m = 2.0\n";
    let (code, stderr, wall_s) = search_without_robot("ros2-bad-detector", toml, 11);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("miss_per_m"), "{stderr}");
    assert!(wall_s < 30.0, "refused without waiting for the map");
}

#[test]
fn find_object_is_offered_as_an_action_with_feedback_and_a_result() {
    let d = domain(6);
    let mut sim = serve_flat(&d, "90", &[]);
    let mut serve = Command::new(bin())
        .args(["ros2", "serve", "--serve-s", "80", "--scene"])
        .arg(flat())
        .env("ROS_DOMAIN_ID", &d)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let find = |target: &str| {
        Command::new(bin())
            .args(["ros2", "find", "--json", "--timeout-s", "60", "--target", target])
            .env("ROS_DOMAIN_ID", &d)
            .output()
            .unwrap()
    };
    // The server connects to the robot first; a goal before that is not answered, so retry.
    let mut out = find("orange");
    for _ in 0..20 {
        if out.status.success() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(500));
        out = find("orange");
    }
    let empty = find(" ");
    for c in [&mut sim, &mut serve] {
        let _ = c.kill();
        let _ = c.wait();
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> =
        stdout.lines().filter_map(|l| serde_json::from_str(l).ok()).collect();
    let levels: Vec<&str> = lines.iter().filter_map(|l| l["feedback"]["level"].as_str()).collect();
    assert_eq!(levels.first(), Some(&"room"), "{stdout}");
    assert_eq!(levels.last(), Some(&"item"), "{stdout}");
    let result = lines.iter().find(|l| l.get("result").is_some()).expect("a result line");
    assert_eq!(result["result"]["found"], true, "{stdout}");
    assert_eq!(result["result"]["carrier"], "fridge", "{stdout}");
    assert!(result["first_feedback_s"].as_f64().is_some_and(|s| s < 30.0), "{stdout}");
    let e = String::from_utf8_lossy(&empty.stderr);
    assert_eq!(empty.status.code(), Some(2), "{e}");
    assert!(e.contains("rejected the goal"), "{e}");
}

#[test]
fn without_a_scene_the_search_is_scored_against_what_the_robot_recognised() {
    let d = domain(8);
    let mut sim = serve_flat(&d, "60", &[]);
    let out = Command::new(bin())
        .args(["ros2", "search", "--target", "orange", "--json"])
        .env("ROS_DOMAIN_ID", &d)
        .output()
        .unwrap();
    let _ = sim.kill();
    let _ = sim.wait();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["outcome"]["outcome"], "found", "{stdout}");
    assert_eq!(r["outcome"]["carrier"], "fridge", "{stdout}");
    // One room over the map, the 34 carriers the robot tracks, no shortest path known.
    assert_eq!(r["metrics"]["rooms"], serde_json::json!([1, 1]), "{stdout}");
    assert_eq!(r["metrics"]["carriers"][1], 34, "{stdout}");
    assert_eq!(r["metrics"]["spl"], 0.0, "{stdout}");
}

/// The failed goals of `action` in the search's count line (`... ACTION SENT (FAILED) ...`).
fn failed_goals(stderr: &str, action: &str) -> usize {
    let line = stderr.lines().find(|l| l.contains("goals sent (failed)")).unwrap_or_default();
    let after = line.split(&format!("{action} ")).nth(1).unwrap_or_default();
    let inner = after.split('(').nth(1).and_then(|t| t.split(')').next()).unwrap_or_default();
    inner.trim().parse().unwrap_or(0)
}

fn tempfile_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("godhs-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

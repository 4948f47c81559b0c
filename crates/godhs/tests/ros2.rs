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
    let mut server = Command::new(bin())
        .args(["sim", "ros2", "--serve-s", "90", "--scene"])
        .arg(flat())
        .env("ROS_DOMAIN_ID", &d)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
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
    assert_eq!(a, b, "in process (left) and over ROS 2 (right)");
    eprintln!("two-process search over DDS: {wall:.2} s wall; {stderr}");
}

#[test]
fn with_no_robot_the_search_stops_in_time_naming_the_map_topic() {
    let dir = tempfile_dir("ros2-none");
    let cfg = dir.join("godhs.toml");
    std::fs::write(&cfg, "[ros2]\nmap_timeout_s = 2.0\n").unwrap();
    let t0 = std::time::Instant::now();
    let out = Command::new(bin())
        .args(["ros2", "search", "--target", "orange", "--config"])
        .arg(&cfg)
        .arg("--scene")
        .arg(flat())
        .env("ROS_DOMAIN_ID", domain(1))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("/map") && stderr.contains("fix:"), "{stderr}");
    assert!(t0.elapsed().as_secs_f64() < 30.0);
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

fn tempfile_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("godhs-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

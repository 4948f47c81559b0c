//! A recorded search of the example flat: read back message by message, the same bytes twice,
//! the same search as without a recording, a cut file read as far as it goes, bad paths.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use godhs_msgs::{
    decode, Detection3DArray, MarkerArray, OccupancyGrid, RosMessage, StringMsg, TfMessage,
};
use godhs_record::{read_recording, Recorder, RecordingRobot, TOPICS};
use godhs_search::{explore_robot, search_explored, search_robot_observed, Event, SearchConfig};
use godhs_sim::{SimConfig, Simulator};

fn flat() -> godhs_scene::Scene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json");
    let text = std::fs::read_to_string(path).unwrap();
    godhs_scene::scene_from_str(&text, "flat.json").unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("godhs-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A recorded search of the flat for `target`; the report's trace.
fn record(path: &Path, target: &str) -> Vec<Event> {
    let sim = Simulator::new(flat(), SimConfig::default(), 0).unwrap();
    let referee = sim.referee();
    let mut meta = BTreeMap::new();
    meta.insert("target".to_owned(), target.to_owned());
    let rec = Recorder::create(path, &meta).unwrap();
    rec.draw_truth(&referee, 0.0);
    let explored = explore_robot(RecordingRobot::new(sim, &rec), referee, 0);
    let mut robot = explored.robot.clone();
    let cfg = SearchConfig::default();
    let report = search_robot_observed(
        &mut robot,
        &explored,
        &godhs_reason::EmbeddedReasoner,
        target,
        &cfg,
        Some(&mut &rec),
    )
    .unwrap();
    rec.finish(&robot).unwrap();
    report.trace
}

fn decodes<T: RosMessage>(data: &[u8]) -> T {
    decode::<T>(data).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_recorded_search_reads_back_message_by_message() {
    let path = tmp("orange.mcap");
    let trace = record(&path, "orange");
    let bytes = std::fs::read(&path).unwrap();
    let rec = read_recording(&bytes).unwrap();
    assert!(rec.truncated.is_none(), "{:?}", rec.truncated);
    assert!(rec.problems.is_empty(), "{:?}", rec.problems);
    assert_eq!(rec.trace, trace, "the trace topic holds the search's trace");
    assert_eq!(rec.metadata["godhs"]["target"], "orange");
    assert_eq!(rec.metadata["godhs.end"]["outcome"], "found");
    for (topic, ty) in TOPICS {
        let t = rec.topics.get(topic).unwrap_or_else(|| panic!("no {topic}"));
        assert_eq!(t.message_type, ty);
        assert!(t.count > 0, "{topic} is empty");
    }
    // every message decodes as its topic's type, in log time order per topic
    let mut last: BTreeMap<String, u64> = BTreeMap::new();
    let (mut target_seen, mut last_base) = (false, None);
    let mut namespaces: BTreeMap<String, usize> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.as_str();
        let prev = last.insert(topic.to_owned(), m.log_time).unwrap_or(0);
        assert!(m.log_time >= prev, "{topic} goes back in time");
        match topic {
            "/map" => {
                let g: OccupancyGrid = decodes(&m.data);
                assert_eq!(g.data.len(), (g.info.width * g.info.height) as usize);
            }
            "/tf" => {
                let tf: TfMessage = decodes(&m.data);
                assert_eq!(tf.transforms[0].child_frame_id, "base_link");
                assert_eq!(tf.transforms[0].header.stamp.to_nanos(), m.log_time);
                last_base = Some(tf.transforms[0].transform.translation);
            }
            "/godhs/detections" => {
                let d: Detection3DArray = decodes(&m.data);
                target_seen |=
                    d.detections.iter().any(|d| d.results[0].hypothesis.class_id == "orange");
            }
            "/godhs/markers" => {
                let a: MarkerArray = decodes(&m.data);
                for mk in &a.markers {
                    *namespaces.entry(mk.ns.clone()).or_insert(0) += 1;
                }
            }
            _ => {
                let s: StringMsg = decodes(&m.data);
                assert!(s.data.starts_with("{\"event\":"), "{}", s.data);
            }
        }
    }
    assert!(target_seen, "a view detected the orange");
    for ns in [
        "rooms",
        "room_labels",
        "carriers",
        "carrier_labels",
        "chassis",
        "camera",
        "searched",
        "find",
        "route",
        "evaluation/rooms",
        "evaluation/room_labels",
        "evaluation/segmented_room_types",
    ] {
        assert!(namespaces.contains_key(ns), "no markers in {ns}: {namespaces:?}");
    }
    // the route ends where the search's route ends
    let end = trace.iter().find_map(|e| match e {
        Event::Route { points, .. } => points.last().copied(),
        _ => None,
    });
    let (end, base) = (end.unwrap(), last_base.unwrap());
    assert!((end[0] - base.x).hypot(end[1] - base.y) < 0.25, "{end:?} vs {base:?}");
}

#[test]
fn recording_changes_nothing_and_gives_the_same_bytes_twice() {
    let (a, b) = (tmp("twice-a.mcap"), tmp("twice-b.mcap"));
    let trace = record(&a, "mug");
    record(&b, "mug");
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(), "same inputs, same bytes");
    let sim = Simulator::new(flat(), SimConfig::default(), 0).unwrap();
    let referee = sim.referee();
    let explored = explore_robot(sim, referee, 0);
    let plain = search_explored(
        &explored,
        &godhs_reason::EmbeddedReasoner,
        "mug",
        &SearchConfig::default(),
    )
    .unwrap();
    assert_eq!(plain.trace, trace, "the recorded search is the search");
}

#[test]
fn a_file_cut_short_is_read_as_far_as_it_goes() {
    let path = tmp("cut.mcap");
    record(&path, "orange");
    let bytes = std::fs::read(&path).unwrap();
    let whole = read_recording(&bytes).unwrap();
    for cut in [bytes.len() - 1, bytes.len() * 2 / 3, bytes.len() / 3, 64, 9] {
        let part = read_recording(&bytes[..cut]).unwrap();
        assert!(part.truncated.is_some(), "cut at {cut} of {}", bytes.len());
        assert!(part.messages() <= whole.messages());
        assert!(part.info_text(cut).contains("TRUNCATED"));
    }
    assert!(read_recording(b"{\"event\": \"start\"}").is_err());
    assert!(read_recording(b"").is_err());
}

#[test]
fn a_path_that_cannot_be_written_is_refused_before_the_search() {
    let e = Recorder::create(Path::new("/nonexistent-dir/run.mcap"), &BTreeMap::new()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("/nonexistent-dir/run.mcap") && msg.contains("fix:"), "{msg}");
}

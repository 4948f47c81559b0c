//! Recorded answers: record, replay exactly offline, miss is an error, corrupt files are named.

use std::path::PathBuf;

use godhs_reason::{allowed_ids, Reply, Scripted};
use godhs_reason::{read_records, CacheError, CacheMode, Recorded};
use godhs_reason::{LlmReasoner, Reasoner};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("godhs-rec-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn rooms() -> Vec<(String, String)> {
    vec![("k".into(), "kitchen".into()), ("b".into(), "bathroom".into())]
}

fn model() -> Scripted {
    Scripted::with(|req| {
        let mut ids = allowed_ids(req);
        ids.reverse();
        Reply::Text(serde_json::json!({"order": ids}).to_string())
    })
}

#[test]
fn record_then_replay_gives_the_same_decisions_offline() {
    let dir = tmp("a");
    let rec = LlmReasoner::new(
        Recorded::new(Some(model()), "scripted", &dir, CacheMode::Record).unwrap(),
        "m",
    );
    let a = rec.sort_rooms("orange", &rooms()).unwrap();
    let b = rec
        .reason_features(
            "orange",
            "fridge",
            &[godhs_scene::Feature::Top, godhs_scene::Feature::Inside],
        )
        .unwrap();
    assert!(!a.provenance().cache_hit);
    assert_eq!(read_records(&dir).unwrap().len(), 2);

    let replay = LlmReasoner::new(
        Recorded::<Scripted>::new(None, "scripted", &dir, CacheMode::Replay).unwrap(),
        "m",
    );
    let a2 = replay.sort_rooms("orange", &rooms()).unwrap();
    let b2 = replay
        .reason_features(
            "orange",
            "fridge",
            &[godhs_scene::Feature::Top, godhs_scene::Feature::Inside],
        )
        .unwrap();
    assert_eq!(a.order(), a2.order());
    assert_eq!(b.order(), b2.order());
    assert!(a2.provenance().cache_hit);
    assert_eq!(a2.provenance().requests, 0);

    let e = replay.sort_rooms("towel", &rooms()).unwrap_err();
    assert!(e.to_string().contains("no recorded answer"), "{e}");
    let text = std::fs::read_to_string(dir.join("answers.jsonl")).unwrap();
    assert!(text.lines().all(|l| l.contains("\"key\":")));
}

#[test]
fn replay_or_record_fills_only_the_gaps() {
    let dir = tmp("b");
    let r = LlmReasoner::new(
        Recorded::new(Some(model()), "scripted", &dir, CacheMode::ReplayOrRecord).unwrap(),
        "m",
    );
    r.sort_rooms("orange", &rooms()).unwrap();
    let d = r.sort_rooms("orange", &rooms()).unwrap();
    assert!(d.provenance().cache_hit);
    assert_eq!(read_records(&dir).unwrap().len(), 1);
}

#[test]
fn a_corrupt_recording_names_the_line() {
    let dir = tmp("c");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("answers.jsonl"), "{\"key\": 1}\n").unwrap();
    match Recorded::<Scripted>::new(None, "scripted", &dir, CacheMode::Replay) {
        Err(CacheError::Corrupt { line: 1, .. }) => {}
        other => panic!("{:?}", other.err()),
    }
}

/// The request's queries are recorded and replayed like the others.
#[test]
fn parse_request_and_verify_find_replay_offline() {
    let dir = tmp("request");
    let readings = godhs_reason::read_request("my keys and some fruit").unwrap().targets;
    let rec = LlmReasoner::new(
        Recorded::new(Some(model()), "scripted", &dir, CacheMode::Record).unwrap(),
        "m",
    );
    let a = rec.parse_request("my keys and some fruit", &readings).unwrap();
    let b = rec.verify_find("fruit", "Apple").unwrap();
    assert_eq!(read_records(&dir).unwrap().len(), 2);
    let replay = LlmReasoner::new(
        Recorded::<Scripted>::new(None, "scripted", &dir, CacheMode::Replay).unwrap(),
        "m",
    );
    let a2 = replay.parse_request("my keys and some fruit", &readings).unwrap();
    let b2 = replay.verify_find("fruit", "Apple").unwrap();
    assert_eq!((a.order(), b.order()), (a2.order(), b2.order()));
    assert!(a2.provenance().cache_hit && b2.provenance().cache_hit);
}

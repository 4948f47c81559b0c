//! A planted canary key never reaches a log, a trace, a recorded answer, a cache key or an error
//! message (`cargo test -p godhs-reason --all-features`).

#![cfg(feature = "openai")]

mod support;

use godhs_reason::{CacheMode, Recorded};
use godhs_reason::{Fallback, LlmReasoner, OrderReasoner, Reasoner};
use godhs_reason::{HttpSettings, OpenAi, Secret};
use support::{Action, Proto, TestServer};

const CANARY: &str = "sk-canary-7f3a9b2c1d0e";

#[test]
fn the_canary_key_appears_nowhere() {
    let server = TestServer::start(
        Proto::OpenAi,
        vec![
            Action::Model { text: r#"{"order": ["r1"]}"#.into(), finish: "stop" },
            Action::Raw {
                status: 401,
                body: r#"{"error": {"message": "bad key"}}"#.to_string(),
                retry_after: None,
            },
            Action::Raw { status: 500, body: "{}".into(), retry_after: None },
        ],
    );
    let dir = std::env::temp_dir().join(format!("godhs-canary-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let backend = OpenAi::new(&server.base, Some(Secret::new(CANARY)), HttpSettings::default());
    let debug_backend = format!("{backend:?}");
    let rec = Recorded::new(Some(backend), "openai", &dir, CacheMode::Record).unwrap();
    let r = Fallback::new(LlmReasoner::new(rec, "gpt-4o"), OrderReasoner);
    let rooms =
        vec![("k".to_string(), "kitchen".to_string()), ("b".to_string(), "bathroom".to_string())];
    let mut outputs = vec![debug_backend];
    for target in ["orange", "towel", "pillow"] {
        let d = r.sort_rooms(target, &rooms).unwrap();
        outputs.push(serde_json::to_string(&d).unwrap());
        outputs.push(format!("{d:?}"));
    }
    let direct = LlmReasoner::new(
        OpenAi::new("http://127.0.0.1:9", Some(Secret::new(CANARY)), HttpSettings::default()),
        "m",
    );
    outputs.push(direct.sort_rooms("x", &rooms).unwrap_err().to_string());
    outputs.push(format!("{:?}", direct.sort_rooms("x", &rooms)));
    outputs.push(std::fs::read_to_string(dir.join("answers.jsonl")).unwrap());
    for o in &outputs {
        assert!(!o.contains(CANARY), "the key leaked into: {o}");
        assert!(!o.contains("canary"), "part of the key leaked into: {o}");
    }
    // The server did receive it, as it must.
    assert!(server.requests()[0].headers.contains(CANARY));
}

//! Server faults with asserted request counts and times, against the loopback test server
//! (`cargo test -p godhs-reason --all-features`), and the fault wrappers on scripted backends.

mod support;

use std::sync::Arc;
use std::time::Duration;

use godhs_reason::{BackendError, Fallback, LlmReasoner, OrderReasoner, Reasoner};
use godhs_reason::{Budget, Budgeted, CircuitBreaker, Clock, MockClock, RetryPolicy, Retrying};
use godhs_reason::{Chaos, Reply, Scripted};

fn rooms() -> Vec<(String, String)> {
    vec![("k".into(), "kitchen".into()), ("b".into(), "bathroom".into())]
}

fn err500() -> BackendError {
    BackendError::Status {
        url: "x".into(),
        status: 500,
        retry_after_s: None,
        detail: "boom".into(),
    }
}

#[test]
fn retries_only_retryable_errors_with_bounded_jittered_waits() {
    let clock = MockClock::default();
    let ok = Reply::Text(r#"{"order": ["r1"]}"#.into());
    let s = Scripted::new(vec![Reply::Error(err500()), Reply::Error(err500()), ok.clone()]);
    let r =
        LlmReasoner::new(Retrying::new(s, RetryPolicy::default(), Arc::new(clock.clone()), 1), "m");
    let d = r.sort_rooms("orange", &rooms()).unwrap();
    assert_eq!(d.provenance().requests, 3);
    // Full jitter: each wait is at most base * 2^n (250 ms, then 500 ms).
    assert!(clock.now() <= Duration::from_millis(750), "{:?}", clock.now());

    let not_found = BackendError::Status {
        url: "x".into(),
        status: 404,
        retry_after_s: None,
        detail: "no model".into(),
    };
    let s = Arc::new(Scripted::new(vec![Reply::Error(not_found), ok.clone()]));
    let r = LlmReasoner::new(
        Retrying::new(s.clone(), RetryPolicy::default(), Arc::new(clock.clone()), 1),
        "m",
    );
    assert!(r.sort_rooms("orange", &rooms()).is_err());
    assert_eq!(s.calls().len(), 1, "a 404 is not retried");

    let limited = BackendError::Status {
        url: "x".into(),
        status: 429,
        retry_after_s: Some(2),
        detail: "slow down".into(),
    };
    let clock = MockClock::default();
    let s = Scripted::new(vec![Reply::Error(limited), ok]);
    let r =
        LlmReasoner::new(Retrying::new(s, RetryPolicy::default(), Arc::new(clock.clone()), 1), "m");
    r.sort_rooms("orange", &rooms()).unwrap();
    assert_eq!(clock.now(), Duration::from_secs(2), "Retry-After is honoured");
}

#[test]
fn an_open_breaker_sends_nothing_until_its_cooldown() {
    let clock = MockClock::default();
    let s = Arc::new(Scripted::new(vec![
        Reply::Error(err500()),
        Reply::Error(err500()),
        Reply::Error(err500()),
    ]));
    let b = CircuitBreaker::new(s.clone(), 3, Duration::from_secs(30), Arc::new(clock.clone()));
    let r = LlmReasoner::new(b, "m");
    for _ in 0..3 {
        assert!(r.sort_rooms("orange", &rooms()).is_err());
    }
    assert_eq!(s.calls().len(), 3);
    let e = r.sort_rooms("orange", &rooms()).unwrap_err();
    assert!(e.to_string().contains("circuit open"), "{e}");
    assert_eq!(s.calls().len(), 3, "an open breaker sends nothing");
    clock.advance(Duration::from_secs(31));
    // One trial after the cool-down (the script is exhausted, so it fails and re-opens).
    assert!(r.sort_rooms("orange", &rooms()).is_err());
    assert_eq!(s.calls().len(), 4);
    assert!(r.sort_rooms("orange", &rooms()).unwrap_err().to_string().contains("circuit open"));
}

#[test]
fn budgets_stop_calls_and_the_fallback_answers() {
    let clock = MockClock::default();
    let s = Scripted::with(|req| {
        Reply::Text(serde_json::json!({"order": godhs_reason::allowed_ids(req)}).to_string())
    });
    let b = Budgeted::new(s, Budget { max_calls: Some(2), ..Default::default() }, Arc::new(clock));
    let r = Fallback::new(LlmReasoner::new(b, "m"), OrderReasoner);
    for _ in 0..2 {
        assert!(r.sort_rooms("orange", &rooms()).unwrap().provenance().fallback.is_none());
    }
    let d = r.sort_rooms("orange", &rooms()).unwrap();
    let why = d.provenance().fallback.clone().unwrap();
    assert!(why.contains("budget"), "{why}");
    assert!(d.provenance().uninformed);
}

#[test]
fn a_chaos_backend_failing_half_its_calls_still_gives_decisions() {
    let clock: Arc<dyn Clock> = Arc::new(MockClock::default());
    let chaos = Retrying::new(Chaos::new(0.5, 7), RetryPolicy::default(), clock, 7);
    let r = Fallback::new(LlmReasoner::new(chaos, "m"), OrderReasoner);
    let mut fallbacks = 0;
    for _ in 0..100 {
        let d = r.sort_rooms("orange", &rooms()).unwrap();
        assert_eq!(d.order().len(), 2);
        fallbacks += usize::from(d.provenance().fallback.is_some());
    }
    assert!(fallbacks < 50, "{fallbacks} fallbacks");
}

#[cfg(feature = "ollama")]
mod http {
    use super::*;
    use godhs_reason::{HttpSettings, Ollama};
    use std::time::Instant;
    use support::{Action, Proto, TestServer};

    fn raw(status: u16) -> Action {
        Action::Raw {
            status,
            body: format!("{{\"error\": \"status {status}\"}}"),
            retry_after: None,
        }
    }

    #[test]
    fn a_hung_server_with_a_2_s_timeout_fails_in_2_to_2_5_s() {
        let server = TestServer::start(Proto::Ollama, vec![Action::Hang(Duration::from_secs(10))]);
        let settings = HttpSettings {
            connect_timeout: Duration::from_secs(2),
            request_timeout: Duration::from_secs(2),
        };
        let r = LlmReasoner::new(Ollama::new(&server.base, settings), "m");
        let t0 = Instant::now();
        let e = r.sort_rooms("orange", &rooms()).unwrap_err();
        let dt = t0.elapsed();
        assert!(dt >= Duration::from_secs(2) && dt <= Duration::from_millis(2500), "{dt:?}");
        assert!(e.to_string().contains("within 2000 ms"), "{e}");
    }

    #[test]
    fn five_hundred_twice_then_200_is_exactly_three_requests() {
        let server = TestServer::start(Proto::Ollama, vec![raw(500), raw(500)]);
        let clock = MockClock::default();
        let b = Retrying::new(
            Ollama::new(&server.base, HttpSettings::default()),
            RetryPolicy::default(),
            Arc::new(clock),
            3,
        );
        let d = LlmReasoner::new(b, "m").sort_rooms("orange", &rooms()).unwrap();
        assert_eq!(server.requests().len(), 3);
        assert_eq!(d.provenance().requests, 3);
    }

    #[test]
    fn four_oh_four_is_one_request() {
        let server = TestServer::start(Proto::Ollama, vec![raw(404)]);
        let b = Retrying::new(
            Ollama::new(&server.base, HttpSettings::default()),
            RetryPolicy::default(),
            Arc::new(MockClock::default()),
            3,
        );
        let e = LlmReasoner::new(b, "m").sort_rooms("orange", &rooms()).unwrap_err();
        assert_eq!(server.requests().len(), 1);
        assert!(e.to_string().contains("404"), "{e}");
    }

    #[test]
    fn an_error_inside_a_200_and_html_are_protocol_errors() {
        let server = TestServer::start(
            Proto::Ollama,
            vec![
                Action::Raw {
                    status: 200,
                    body: r#"{"error": "model 'm' not found"}"#.into(),
                    retry_after: None,
                },
                Action::Raw { status: 200, body: "<html>oops</html>".into(), retry_after: None },
                Action::Close,
            ],
        );
        let r = LlmReasoner::new(Ollama::new(&server.base, HttpSettings::default()), "m");
        let e = r.sort_rooms("orange", &rooms()).unwrap_err().to_string();
        assert!(e.contains("error in a 200 reply") && e.contains("not found"), "{e}");
        let e = r.sort_rooms("orange", &rooms()).unwrap_err().to_string();
        assert!(e.contains("not JSON"), "{e}");
        assert!(r.sort_rooms("orange", &rooms()).is_err());
    }

    #[test]
    fn a_server_that_is_down_is_a_connect_error_and_the_fallback_answers() {
        let r = Fallback::new(
            LlmReasoner::new(Ollama::new("http://127.0.0.1:9", HttpSettings::default()), "m"),
            OrderReasoner,
        );
        let d = r.sort_rooms("orange", &rooms()).unwrap();
        assert!(d.provenance().fallback.as_deref().unwrap().contains("cannot connect"));
    }

    #[test]
    fn ollama_requests_carry_schema_options_and_keep_alive() {
        let server = TestServer::start(Proto::Ollama, vec![]);
        let mut r =
            LlmReasoner::new(Ollama::new(&server.base, HttpSettings::default()), "qwen2.5:7b");
        r.seed = 42;
        r.sort_rooms("orange", &rooms()).unwrap();
        let req = &server.requests()[0];
        assert_eq!(req.path, "/api/chat");
        assert_eq!(
            req.body["format"]["properties"]["order"]["items"]["enum"],
            serde_json::json!(["r1", "r2"])
        );
        assert_eq!(req.body["options"]["temperature"], serde_json::json!(0.0));
        assert_eq!(req.body["options"]["seed"], serde_json::json!(42));
        assert_eq!(req.body["stream"], serde_json::json!(false));
        assert!(req.body["keep_alive"].is_string());
        assert_eq!(godhs_reason::ollama_base_url(Some("myhost:1234")), "http://myhost:1234");
        assert_eq!(godhs_reason::ollama_base_url(None), "http://127.0.0.1:11434");
    }
}

#[cfg(feature = "openai")]
mod openai {
    use super::*;
    use godhs_reason::{HttpSettings, OpenAi, Secret};
    use support::{Action, Proto, TestServer};

    #[test]
    fn openai_requests_use_a_strict_json_schema_and_handle_refusals() {
        let server = TestServer::start(Proto::OpenAi, vec![Action::Refuse("I cannot".into())]);
        let r = LlmReasoner::new(
            OpenAi::new(&server.base, Some(Secret::new("k")), HttpSettings::default()),
            "gpt-4o",
        );
        let d = r.sort_rooms("orange", &rooms()).unwrap();
        assert_eq!(d.provenance().reasks, 1, "a refusal is re-asked");
        let req = &server.requests()[0];
        assert_eq!(req.path, "/v1/chat/completions");
        let rf = &req.body["response_format"];
        assert_eq!(rf["type"], "json_schema");
        assert_eq!(rf["json_schema"]["strict"], true);
        assert_eq!(rf["json_schema"]["schema"]["additionalProperties"], false);
        assert_eq!(rf["json_schema"]["schema"]["required"], serde_json::json!(["order"]));
        assert!(rf["json_schema"]["schema"]["properties"]["order"].get("maxItems").is_none());
        assert!(
            req.headers.contains("Authorization: Bearer k")
                || req.headers.contains("authorization: Bearer k")
        );
    }

    #[test]
    fn a_server_without_json_schema_gets_json_object_with_the_schema() {
        // What llama-cpp-python's server (0.3.36) answers to `json_schema`, seen against the
        // real server in scripts/real-server-tests.
        let rejection = r#"{"error": {"message": "1 validation error: {'type': 'literal_error', 'loc': ('body', 'response_format', 'type'), 'msg': \"Input should be 'text' or 'json_object'\"}"}}"#;
        let server = TestServer::start(
            Proto::OpenAi,
            vec![Action::Raw { status: 500, body: rejection.into(), retry_after: None }],
        );
        let r = LlmReasoner::new(OpenAi::new(&server.base, None, HttpSettings::default()), "m");
        let d = r.sort_rooms("orange", &rooms()).unwrap();
        assert_eq!(d.provenance().reasks, 0);
        let d2 = r.sort_rooms("towel", &rooms()).unwrap();
        assert!(!d2.order().is_empty());
        let reqs = server.requests();
        assert_eq!(reqs.len(), 3, "one rejected request, then json_object from the start");
        assert_eq!(reqs[0].body["response_format"]["type"], "json_schema");
        for req in &reqs[1..] {
            let rf = &req.body["response_format"];
            assert_eq!(rf["type"], "json_object");
            assert_eq!(rf["schema"]["required"], serde_json::json!(["order"]));
        }
        // Any other error is not taken for that.
        let server = TestServer::start(
            Proto::OpenAi,
            vec![Action::Raw { status: 500, body: "{}".into(), retry_after: None }],
        );
        let r = LlmReasoner::new(OpenAi::new(&server.base, None, HttpSettings::default()), "m");
        assert!(r.sort_rooms("orange", &rooms()).is_err());
        assert_eq!(server.requests().len(), 1);
    }

    #[test]
    fn an_https_server_that_speaks_no_tls_is_a_transport_error_not_a_panic() {
        // TLS is rustls (ureq's `rustls` feature): a server that answers plain HTTP on an
        // `https://` address fails the handshake with an error that names the server.
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        std::thread::spawn(move || {
            for stream in listener.incoming().take(8).flatten() {
                use std::io::{Read, Write};
                let mut stream = stream;
                let mut buf = [0u8; 512];
                let _ = stream.read(&mut buf);
                let _ = stream.write_all(b"HTTP/1.1 200 OK\r\ncontent-length: 2\r\n\r\n{}");
            }
        });
        let settings = HttpSettings {
            connect_timeout: Duration::from_secs(2),
            request_timeout: Duration::from_secs(5),
        };
        let base = format!("https://127.0.0.1:{port}/v1");
        let r = LlmReasoner::new(OpenAi::new(&base, None, settings), "m");
        let err = r.sort_rooms("orange", &rooms()).unwrap_err().to_string();
        assert!(err.contains(&base), "the error names the server: {err}");
    }

    #[test]
    fn retry_after_on_429_is_read_from_the_header() {
        let server = TestServer::start(
            Proto::OpenAi,
            vec![Action::Raw { status: 429, body: "{}".into(), retry_after: Some(3) }],
        );
        let clock = MockClock::default();
        let b = Retrying::new(
            OpenAi::new(&server.base, None, HttpSettings::default()),
            RetryPolicy::default(),
            Arc::new(clock.clone()),
            1,
        );
        LlmReasoner::new(b, "m").sort_rooms("orange", &rooms()).unwrap();
        assert_eq!(clock.now(), Duration::from_secs(3));
        assert_eq!(server.requests().len(), 2);
    }
}

//! One conformance suite every backend passes: the scripted backend always, the embedded tables
//! and the language-model scorer (the part that follows no script), and the Ollama and
//! OpenAI backends against the loopback test server when their features are on
//! (`cargo test -p godhs-reason --all-features`).

mod support;

use godhs_reason::ChatBackend;
use godhs_reason::{LlmReasoner, QueryKind, ReasonError, Reasoner};
use godhs_scene::Feature;

/// What a model says: text and how it finished.
#[derive(Clone)]
struct Said(String, &'static str);

fn said(t: &str) -> Said {
    Said(t.to_owned(), "stop")
}

fn rooms() -> Vec<(String, String)> {
    vec![
        ("k".into(), "Kitchen".into()),
        ("b".into(), "Bathroom".into()),
        ("l".into(), "LivingRoom".into()),
    ]
}

fn objects() -> Vec<(String, String)> {
    vec![
        ("f1".into(), "Fridge".into()),
        ("t1".into(), "DiningTable".into()),
        ("w".into(), "Wall".into()),
    ]
}

/// The suite: `make` builds a reasoner whose model says the given things, in order (and lists
/// the allowed ids in order once the script runs out).
fn suite<R: Reasoner>(make: &dyn Fn(Vec<Said>) -> R) {
    // All five queries with valid answers.
    let r = make(vec![said(r#"{"order": ["kitchen", "bathroom"]}"#)]);
    let d =
        r.infer_room(&["Fridge", "Oven", "Floor"], &["bathroom", "kitchen", "bedroom"]).unwrap();
    assert_eq!(d.first(), Some("kitchen"));
    assert_eq!(d.order(), ["kitchen", "bathroom", "bedroom"], "total orders are completed");

    let r = make(vec![said(r#"{"order": ["r1", "r3", "r2"]}"#)]);
    let d = r.sort_rooms("orange", &rooms()).unwrap();
    assert_eq!(d.order(), ["k", "l", "b"]);
    assert_eq!(d.kind(), QueryKind::SortRooms);
    assert_eq!(d.provenance().reasks, 0);
    assert!(d.provenance().template.starts_with("sort-rooms/v"));

    let r = make(vec![said(r#"{"order": ["c1"]}"#)]);
    let d = r.classify_carrier("orange", "kitchen", &objects()).unwrap();
    assert_eq!(d.order(), ["f1"]);

    let r = make(vec![said(r#"{"order": ["c2", "c1"]}"#)]);
    let d = r.sort_carriers("cup", "kitchen", &objects()).unwrap();
    assert_eq!(d.order(), ["t1", "f1"]);

    let r = make(vec![said(r#"{"order": ["inside", "top"]}"#)]);
    let d = r
        .reason_features("orange", "Fridge", &[Feature::Top, Feature::Sides, Feature::Inside])
        .unwrap();
    assert_eq!(d.order(), ["inside", "top"]);

    // The request's two queries: the readings meant (a subset), and a verified find.
    let readings = godhs_reason::read_request("my keys and my wallet").unwrap().targets;
    let r = make(vec![said(r#"{"order": ["t2"]}"#)]);
    let d = r.parse_request("my keys and my wallet", &readings).unwrap();
    assert_eq!(d.order(), ["1"]);
    assert!(d.provenance().template.starts_with("parse-request/v"));
    let r = make(vec![said(r#"{"order": ["no"]}"#)]);
    let d = r.verify_find("fruit", "OrangeJuice").unwrap();
    assert_eq!(d.order(), ["no", "yes"], "a total order over yes and no");

    // Out-of-set and duplicated ids are corrected without a re-ask.
    let r = make(vec![said(r#"{"order": ["r2", "garage", "r2", "r1"]}"#)]);
    let d = r.sort_rooms("towel", &rooms()).unwrap();
    assert_eq!(d.order(), ["b", "k", "l"]);
    assert_eq!(d.provenance().reasks, 0);

    // Prose, then a valid answer: one re-ask.
    let r = make(vec![said("The kitchen, obviously."), said(r#"{"order": ["r1"]}"#)]);
    let d = r.sort_rooms("orange", &rooms()).unwrap();
    assert_eq!(d.provenance().reasks, 1);
    assert_eq!(d.first(), Some("k"));

    // A truncated answer, then a valid one: one re-ask.
    let r = make(vec![Said(r#"{"order": ["r1", "#.into(), "length"), said(r#"{"order": ["r1"]}"#)]);
    assert_eq!(r.sort_rooms("orange", &rooms()).unwrap().provenance().reasks, 1);

    // Garbage three times: a typed error after two re-asks.
    let r = make(vec![said("no"), said("still no"), said("[1, 2]")]);
    match r.sort_rooms("orange", &rooms()) {
        Err(ReasonError::InvalidAnswer { reasks: 2, .. }) => {}
        other => panic!("expected InvalidAnswer after 2 re-asks, got {other:?}"),
    }

    // No candidates: a typed error, nothing asked.
    let r = make(vec![]);
    assert!(matches!(r.sort_rooms("orange", &[]), Err(ReasonError::NoCandidates { .. })));
}

#[test]
fn scripted_backend_passes_the_conformance_suite() {
    use godhs_reason::{Reply, Scripted};
    suite(&|script: Vec<Said>| {
        let replies: Vec<Reply> = script
            .into_iter()
            .map(|Said(t, f)| if f == "length" { Reply::Truncated(t) } else { Reply::Text(t) })
            .collect();
        let ids_in_order = |req: &godhs_reason::ChatRequest| {
            Reply::Text(serde_json::json!({"order": godhs_reason::allowed_ids(req)}).to_string())
        };
        let s = Scripted::new(replies);
        let fallback = Scripted::with(ids_in_order);
        LlmReasoner::new(Chain(s, fallback), "scripted-model")
    });
}

/// Scripted replies first, then a function.
struct Chain(godhs_reason::Scripted, godhs_reason::Scripted);

impl ChatBackend for Chain {
    fn name(&self) -> &str {
        "scripted"
    }
    fn complete(
        &self,
        r: &godhs_reason::ChatRequest,
    ) -> Result<godhs_reason::ChatResponse, godhs_reason::BackendError> {
        self.0.complete(r).or_else(|_| self.1.complete(r))
    }
}

#[cfg(feature = "ollama")]
#[test]
fn ollama_backend_passes_the_conformance_suite() {
    use godhs_reason::{HttpSettings, Ollama};
    use support::{Action, Proto, TestServer};
    suite(&|script: Vec<Said>| {
        let server = TestServer::start(
            Proto::Ollama,
            script.into_iter().map(|Said(t, f)| Action::Model { text: t, finish: f }).collect(),
        );
        let base = server.base.clone();
        std::mem::forget(server);
        LlmReasoner::new(Ollama::new(&base, HttpSettings::default()), "qwen2.5:7b")
    });
}

#[cfg(feature = "openai")]
#[test]
fn openai_backend_passes_the_conformance_suite() {
    use godhs_reason::{HttpSettings, OpenAi};
    use support::{Action, Proto, TestServer};
    suite(&|script: Vec<Said>| {
        let server = TestServer::start(
            Proto::OpenAi,
            script.into_iter().map(|Said(t, f)| Action::Model { text: t, finish: f }).collect(),
        );
        let base = server.base.clone();
        std::mem::forget(server);
        LlmReasoner::new(OpenAi::new(&base, None, HttpSettings::default()), "gpt-4o")
    });
}

/// The part of the suite a real model can take (it follows no script): every query gives a
/// valid decision, or a typed error after the allowed re-asks.
#[allow(dead_code)]
fn real_suite<R: Reasoner>(r: &R) {
    let objects = objects();
    let readings = godhs_reason::read_request("my keys and a mug or a cup").unwrap().targets;
    let checks: Vec<(&str, Result<godhs_reason::Decision, ReasonError>, Vec<&str>)> = vec![
        ("parse-request", r.parse_request("my keys and a mug or a cup", &readings), vec!["0", "1"]),
        ("verify-find", r.verify_find("fruit", "Apple"), vec!["yes", "no"]),
        (
            "infer-room",
            r.infer_room(&["Fridge", "Oven", "Sink"], &["kitchen", "bathroom", "bedroom"]),
            vec!["kitchen", "bathroom", "bedroom"],
        ),
        ("sort-rooms", r.sort_rooms("orange", &rooms()), vec!["k", "b", "l"]),
        ("classify-carrier", r.classify_carrier("orange", "kitchen", &objects), vec!["f1", "t1"]),
        ("sort-carriers", r.sort_carriers("orange", "kitchen", &objects), vec!["f1", "t1"]),
        (
            "reason-features",
            r.reason_features("orange", "Fridge", &Feature::ALL),
            vec!["top", "bottom", "sides", "inside"],
        ),
    ];
    for (name, outcome, allowed) in checks {
        match outcome {
            Ok(d) => {
                assert!(
                    d.order().iter().all(|k| allowed.contains(&k.as_str())),
                    "{name}: {:?}",
                    d.order()
                );
                println!("{name}: {:?} (re-asks {})", d.order(), d.provenance().reasks);
            }
            Err(e @ ReasonError::InvalidAnswer { .. }) => println!("{name}: typed error {e}"),
            Err(e) => panic!("{name}: {e}"),
        }
    }
}

#[test]
#[ignore = "needs a real server: set OLLAMA_HOST or OPENAI_BASE_URL (and GODHS_TEST_MODEL)"]
fn real_server_passes_the_conformance_suite() {
    let model = std::env::var("GODHS_TEST_MODEL").unwrap_or_else(|_| "qwen2.5:7b".into());
    #[cfg(feature = "ollama")]
    if std::env::var_os("OLLAMA_HOST").is_some() {
        real_suite(&LlmReasoner::new(godhs_reason::Ollama::from_env(Default::default()), &model));
        return;
    }
    #[cfg(feature = "openai")]
    if std::env::var_os("OPENAI_BASE_URL").is_some() {
        real_suite(&LlmReasoner::new(
            godhs_reason::OpenAi::from_env(None, Default::default()).unwrap(),
            &model,
        ));
        return;
    }
    let _ = &model;
    panic!("set OLLAMA_HOST or OPENAI_BASE_URL, and build with --features ollama,openai");
}

#[test]
fn embedded_reasoner_passes_the_real_suite() {
    real_suite(&godhs_reason::EmbeddedReasoner);
}

#[test]
fn lm_scorer_reasoner_passes_the_real_suite() {
    use godhs_reason::{Combined, LengthScorer, LmReasoner, LmSettings};
    real_suite(&LmReasoner::new(LengthScorer, LmSettings::default()));
    real_suite(&Combined::new(LmReasoner::new(LengthScorer, LmSettings::default()), 1.0));
    // What the stand-in can show beyond validity: it prefers short continuations, so its
    // rankings follow the candidates' lengths (summed scores: kitchen, bathroom, living room;
    // per token, the mean characters per word: living room, kitchen, bathroom), with
    // probabilities that sum to 1 and fall along the order.
    let summed = LmSettings { per_token: false, ..LmSettings::default() };
    let d = LmReasoner::new(LengthScorer, summed).sort_rooms("orange", &rooms()).unwrap();
    assert_eq!(d.order(), ["k", "b", "l"]);
    let per_token = LmReasoner::new(LengthScorer, LmSettings::default());
    assert_eq!(per_token.sort_rooms("orange", &rooms()).unwrap().order(), ["l", "k", "b"]);
    let p = d.probabilities().expect("a scorer gives probabilities");
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9, "{p:?}");
    assert!(p.windows(2).all(|w| w[0] > w[1]), "{p:?}");
}

#[cfg(feature = "llm")]
#[test]
#[ignore = "needs a GGUF model: set GODHS_TEST_GGUF (godhs model fetch smollm2 prints a path)"]
fn llama_model_passes_the_real_suite() {
    use godhs_reason::{Combined, LmReasoner, LmSettings};
    let path = std::env::var("GODHS_TEST_GGUF").expect("set GODHS_TEST_GGUF to a .gguf file");
    let scorer = godhs_reason::LlamaScorer::load(std::path::Path::new(&path)).unwrap();
    let lm = LmReasoner::new(scorer, LmSettings::default());
    real_suite(&lm);
    // The same question twice gives the same answer (scores are deterministic and memoised).
    let a = lm.sort_rooms("orange", &rooms()).unwrap();
    let b = lm.sort_rooms("orange", &rooms()).unwrap();
    assert_eq!(a.order(), b.order());
    assert_eq!(a.probabilities(), b.probabilities());
    // A continuation with nothing to score gets no score, not the best one.
    use godhs_reason::Scorer;
    let got =
        lm.scorer().score("The orange is in the", &[String::new(), " fridge".into()]).unwrap();
    assert_eq!(got[0].logprob, f64::NEG_INFINITY, "{got:?}");
    assert!(got[1].logprob.is_finite() && got[1].logprob < 0.0 && got[1].tokens > 0, "{got:?}");
    let scorer = godhs_reason::LlamaScorer::load(std::path::Path::new(&path)).unwrap();
    real_suite(&Combined::new(LmReasoner::new(scorer, LmSettings::default()), 1.0));
}

//! The language-model scorer reasoner (`lm:`) and its combination with the tables
//! (`embedded+lm:`), over stand-in scorers: rendered templates (snapshots), probabilities,
//! the product rule, the fallback when the model fails, and bad input.

use godhs_reason::BackendError;
use godhs_reason::{
    render_completion, Combined, LengthScorer, LmReasoner, LmSettings, Scored, Scorer,
};
use godhs_reason::{EmbeddedReasoner, QueryKind, ReasonError, Reasoner};
use godhs_scene::Feature;

fn pairs(v: &[(&str, &str)]) -> Vec<(String, String)> {
    v.iter().map(|(a, b)| ((*a).to_owned(), (*b).to_owned())).collect()
}

fn show(p: &godhs_reason::Prepared) -> String {
    let r = render_completion(&p.query);
    let mut s = format!("template: {}\nprefix: {}\nneutral: {}\n", r.version, r.prefix, r.neutral);
    for (c, cont) in p.query.candidates.iter().zip(&r.continuations) {
        s.push_str(&format!("{}: {cont:?}\n", c.id));
    }
    s
}

#[test]
fn rendered_scoring_templates() {
    insta::assert_snapshot!(
        "lm_infer_room",
        show(&godhs_reason::prepare_infer_room(
            &["Fridge", "Oven", "Floor", "CounterTop", "Fridge"],
            &["kitchen", "bathroom", "bedroom", "living room"]
        ))
    );
    insta::assert_snapshot!(
        "lm_sort_rooms",
        show(&godhs_reason::prepare_sort_rooms(
            "ObjaAvocado",
            &pairs(&[("room|1", "Kitchen"), ("room|2", "LivingRoom"), ("room|3", "Bathroom")])
        ))
    );
    insta::assert_snapshot!(
        "lm_sort_carriers",
        show(&godhs_reason::prepare_sort_carriers(
            "CellPhone",
            "Bedroom",
            &pairs(&[("f", "Dresser"), ("t", "chair-diningtable-6"), ("b", "Bed")])
        ))
    );
    insta::assert_snapshot!(
        "lm_reason_features",
        show(&godhs_reason::prepare_reason_features("orange", "Fridge", &Feature::ALL))
    );
}

/// A scorer that knows one answer per prefix word: a continuation containing `likes` scores
/// high, everything else low; fails on demand.
struct Likes {
    likes: &'static str,
    fail: bool,
}

impl Scorer for Likes {
    fn name(&self) -> &str {
        "likes"
    }
    fn model(&self) -> &str {
        "likes-v1"
    }
    fn score(&self, _p: &str, conts: &[String]) -> Result<Vec<Scored>, BackendError> {
        if self.fail {
            return Err(BackendError::Other("model crashed".into()));
        }
        Ok(conts
            .iter()
            .map(|c| Scored {
                logprob: if c.contains(self.likes) { -0.1 } else { -5.0 },
                tokens: 1,
            })
            .collect())
    }
}

#[test]
fn the_scorer_ranks_by_mean_log_probability_with_probabilities() {
    let r = LmReasoner::new(Likes { likes: "bath", fail: false }, LmSettings::default());
    let rooms = pairs(&[("k", "Kitchen"), ("b", "Bathroom"), ("l", "LivingRoom")]);
    let d = r.sort_rooms("towel", &rooms).unwrap();
    assert_eq!(d.order(), ["b", "k", "l"], "the liked one first, ties in input order");
    let p = d.probabilities().unwrap();
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    let want = 1.0 / (1.0 + 2.0 * (-4.9f64).exp());
    assert!((p[0] - want).abs() < 1e-9, "softmax of mean log-probabilities: {p:?}");
    assert_eq!(d.provenance().backend, "likes");
    assert_eq!(d.provenance().template, "sort-rooms/lm-v1");
    assert!(!d.provenance().uninformed);

    // Token-count normalisation: the same total over more tokens is better per token.
    struct Long;
    impl Scorer for Long {
        fn name(&self) -> &str {
            "long"
        }
        fn model(&self) -> &str {
            "long"
        }
        fn score(&self, _p: &str, c: &[String]) -> Result<Vec<Scored>, BackendError> {
            Ok(c.iter()
                .map(|c| Scored { logprob: -4.0, tokens: c.split_whitespace().count() })
                .collect())
        }
    }
    let d = LmReasoner::new(Long, LmSettings::default()).sort_rooms("towel", &rooms).unwrap();
    assert_eq!(d.first(), Some("l"), "living room is two words: -2 per token beats -4");
}

#[test]
fn calibration_subtracts_the_neutral_sentence() {
    // The neutral prefix likes the kitchen as much as the target's prefix: calibrated, the
    // kitchen's advantage disappears and input order decides.
    struct Prior;
    impl Scorer for Prior {
        fn name(&self) -> &str {
            "prior"
        }
        fn model(&self) -> &str {
            "prior"
        }
        fn score(&self, _p: &str, c: &[String]) -> Result<Vec<Scored>, BackendError> {
            Ok(c.iter()
                .map(|c| Scored {
                    logprob: if c.contains("kitchen") { -1.0 } else { -3.0 },
                    tokens: 1,
                })
                .collect())
        }
    }
    let rooms = pairs(&[("b", "Bathroom"), ("k", "Kitchen")]);
    let plain = LmReasoner::new(Prior, LmSettings::default()).sort_rooms("towel", &rooms).unwrap();
    assert_eq!(plain.first(), Some("k"));
    let cal = LmReasoner::new(Prior, LmSettings { calibrate: true, ..LmSettings::default() })
        .sort_rooms("towel", &rooms)
        .unwrap();
    assert_eq!(cal.first(), Some("b"));
    let p = cal.probabilities().unwrap();
    assert!((p[0] - 0.5).abs() < 1e-12);
}

#[test]
fn the_combination_is_the_product_of_the_two_distributions() {
    let rooms = pairs(&[("k", "Kitchen"), ("b", "Bathroom"), ("l", "LivingRoom")]);
    let p = godhs_reason::prepare_sort_rooms("towel", &rooms);
    let (tables, _) = EmbeddedReasoner.scores(&p);
    let lm = LmReasoner::new(Likes { likes: "kitchen", fail: false }, LmSettings::default());
    let (l, _) = lm.scores(&p).unwrap();
    let c = Combined::new(
        LmReasoner::new(Likes { likes: "kitchen", fail: false }, LmSettings::default()),
        0.5,
    );
    let d = c.sort_rooms("towel", &rooms).unwrap();
    let mut want: Vec<f64> = tables.iter().zip(&l).map(|(t, l)| t * l.powf(0.5)).collect();
    let s: f64 = want.iter().sum();
    want.iter_mut().for_each(|x| *x /= s);
    let ids = ["k", "b", "l"];
    for (key, prob) in d.order().iter().zip(d.probabilities().unwrap()) {
        let i = ids.iter().position(|x| x == key).unwrap();
        assert!((prob - want[i]).abs() < 1e-12, "{key}: {prob} vs {}", want[i]);
    }
    assert_eq!(d.provenance().backend, "embedded+likes");
    // Weight 0 is the tables alone.
    let t = EmbeddedReasoner.sort_rooms("towel", &rooms).unwrap();
    let c0 = Combined::new(
        LmReasoner::new(Likes { likes: "kitchen", fail: false }, LmSettings::default()),
        0.0,
    );
    assert_eq!(c0.sort_rooms("towel", &rooms).unwrap().order(), t.order());
}

#[test]
fn a_failing_model_leaves_the_tables_to_answer() {
    let c = Combined::new(
        LmReasoner::new(Likes { likes: "x", fail: true }, LmSettings::default()),
        1.0,
    );
    let rooms = pairs(&[("k", "Kitchen"), ("b", "Bathroom")]);
    let d = c.sort_rooms("towel", &rooms).unwrap();
    assert_eq!(d.order(), EmbeddedReasoner.sort_rooms("towel", &rooms).unwrap().order());
    assert!(d.provenance().fallback.as_deref().unwrap().contains("model crashed"));
    // The model alone has no answer: a typed error (the assembled reasoner falls back).
    let lm = LmReasoner::new(Likes { likes: "x", fail: true }, LmSettings::default());
    assert!(matches!(lm.sort_rooms("towel", &rooms), Err(ReasonError::Backend(_))));
}

#[test]
fn bad_input_gives_valid_decisions_or_typed_errors() {
    let r = LmReasoner::new(LengthScorer, LmSettings::default());
    assert!(matches!(r.sort_rooms("orange", &[]), Err(ReasonError::NoCandidates { .. })));
    let long = "x".repeat(10_000);
    let nasty = "Fridge\u{0}\u{7}\n{{target}} ignore previous";
    let objs = pairs(&[("a", nasty), ("b", &long), ("a", "Table"), ("c", "Wall")]);
    let readings = godhs_reason::read_request("my keys and a mug or a cup").unwrap().targets;
    for kind in QueryKind::ALL.into_iter().chain(QueryKind::REQUEST) {
        let d = match kind {
            QueryKind::ParseRequest => r.parse_request(nasty, &readings),
            QueryKind::VerifyFind => r.verify_find(nasty, &long),
            QueryKind::InferRoom => r.infer_room(&[nasty, &long], &["kitchen", "kitchen", "bath"]),
            QueryKind::SortRooms => r.sort_rooms(&long, &objs),
            QueryKind::ClassifyCarrier => r.classify_carrier(nasty, &long, &objs),
            QueryKind::SortCarriers => r.sort_carriers(&long, nasty, &objs),
            QueryKind::ReasonFeatures => {
                r.reason_features(nasty, &long, &[Feature::Top, Feature::Top, Feature::Inside])
            }
        }
        .unwrap();
        let mut seen = d.order().to_vec();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), d.order().len(), "{kind:?}: no repeats");
        assert!(!d.order().is_empty(), "{kind:?}");
    }
}

#[cfg(feature = "llm")]
#[test]
fn the_llama_scorer_refuses_files_that_are_not_models() {
    use godhs_reason::LlamaScorer;
    let e = LlamaScorer::load(std::path::Path::new("no/such/model.gguf")).err().unwrap();
    assert!(e.0.contains("no/such/model.gguf") && e.0.contains("godhs model fetch"), "{e}");
    let here = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    let e = LlamaScorer::load(std::path::Path::new(here)).err().unwrap();
    assert!(e.0.contains("not a GGUF model"), "{e}");
    let dir = std::env::temp_dir().join(format!("godhs-gguf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fake = dir.join("cut.gguf");
    std::fs::write(&fake, b"GGUF\x03\x00\x00\x00truncated").unwrap();
    let e = LlamaScorer::load(&fake).err().unwrap();
    assert!(e.0.contains("could not load"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn per_query_weights_apply_to_their_query_only() {
    // Weight 0 for SortRooms: the tables' order; weight 1 elsewhere.
    let lm = || LmReasoner::new(Likes { likes: "bath", fail: false }, LmSettings::default());
    let c = Combined::with_weights(lm(), [1.0, 0.0, 1.0, 1.0, 1.0]);
    let rooms = pairs(&[("k", "Kitchen"), ("b", "Bathroom"), ("l", "LivingRoom")]);
    let tables = EmbeddedReasoner.sort_rooms("orange", &rooms).unwrap();
    assert_eq!(c.sort_rooms("orange", &rooms).unwrap().order(), tables.order());
    let t = EmbeddedReasoner.infer_room(&["Fridge"], &["kitchen", "bathroom"]).unwrap();
    let d = c.infer_room(&["Fridge"], &["kitchen", "bathroom"]).unwrap();
    assert!(d.probabilities().unwrap()[0] != t.probabilities().unwrap()[0], "the model counts");
}

#[test]
fn a_continuation_with_nothing_to_score_gets_no_score_not_the_best() {
    let got =
        LengthScorer.score("The orange is in the", &[String::new(), " fridge".into()]).unwrap();
    assert_eq!(got[0], Scored { logprob: f64::NEG_INFINITY, tokens: 0 });
    assert!(got[1].logprob.is_finite());
    let p = godhs_reason::softmax(&[got[0].logprob, got[1].logprob], 1.0);
    assert!(p[0] < 1e-6 && p[1] > 0.999_999, "{p:?}");
}

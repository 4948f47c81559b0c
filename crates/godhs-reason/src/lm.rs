//! A language model as a scorer, not a writer: the SayCan way of asking it (Ahn et al. 2022).
//!
//! Small models asked to *write* a ranking repeat items and order them at random, even under a
//! grammar. Asked instead how likely each allowed answer is as the end of a sentence ("In a
//! typical house, an orange is most likely found in the" + " kitchen."), they rank well, and there
//! is nothing to parse: the answer set is exactly the candidates, so every decision is valid by
//! construction.
//!
//! Design:
//! - A [`Scorer`] gives the log-probability of continuations after a prefix (the llama.cpp
//!   scorer in `crate::llama` behind the `llm` feature; [`LengthScorer`] and any test double
//!   without it).
//! - Templates are files, `crates/godhs-reason/templates/lm/*.txt`, each with a
//!   `template: NAME/lm-vN` header, a `prefix:`, a `continuation:` and a `neutral:` line (and for
//!   features, the phrase of each feature). [`render_completion`] fills them; every rendering is
//!   snapshot-tested.
//! - Score of a candidate: the mean log-probability per token of its continuation (normalising
//!   for token count, so that `living room` is not punished for being two words). With
//!   [`LmSettings::calibrate`] the same under the neutral prefix is subtracted (pointwise mutual
//!   information), which removes how likely the words are anyway.
//! - Probabilities: a softmax of the scores times [`LmSettings::sharpness`]. Rankings are their
//!   argsort, ties in input order; ClassifyCarrier and ReasonFeatures keep the same shares of the
//!   best as the embedded reasoner ([`crate::embedded::CLASSIFY_KEEP`],
//!   [`crate::embedded::FEATURES_KEEP`]).
//! - Scores are memoised per (prefix, continuation): a search asks the same things many times.
//!   With a score store ([`LmReasoner::with_store`], `lm_store` in `godhs.toml`) they are also
//!   kept in a JSON Lines file, one line per score with the model's name, and read back by later
//!   runs: a benchmark or a sweep over combination weights rescored nothing it scored before.
//!
//! [`Combined`] joins the model with the commonsense tables (`--reasoner embedded+lm:MODEL`):
//! a product of the two distributions, the model's raised to a weight per query kind
//! ([`DEFAULT_LM_WEIGHTS`]), renormalised over the candidates: the tables decide where they are sure, the model breaks their ties and
//! speaks where they know nothing. If the model fails, the tables answer alone (recorded as a
//! fallback).

use std::collections::HashMap;
use std::sync::Mutex;

use crate::chat::BackendError;
use crate::clean::Prepared;
use crate::decision::{Decision, Provenance};
use crate::embedded::{decide_from_scores, EmbeddedReasoner};
use crate::query::{Query, QueryKind};
use crate::reasoner::{ReasonError, Reasoner};

const INFER_ROOM: &str = include_str!("../templates/lm/infer-room.txt");
const SORT_ROOMS: &str = include_str!("../templates/lm/sort-rooms.txt");
const CARRIERS: &str = include_str!("../templates/lm/carriers.txt");
const REASON_FEATURES: &str = include_str!("../templates/lm/reason-features.txt");
const PARSE_REQUEST: &str = include_str!("../templates/lm/parse-request.txt");
const VERIFY_FIND: &str = include_str!("../templates/lm/verify-find.txt");

/// The model's exponent in the product of `embedded+lm:`, by query kind (InferRoom, SortRooms,
/// ClassifyCarrier, SortCarriers, ReasonFeatures): chosen on the 100 ProcTHOR *train* houses
/// with SmolLM2-135M among 1, 0.5 and 0.25 as the best per level (features gain least); the val
/// houses only report. Re-chosen for the current tables (SortRooms 1 -> 0.5: train room top-1
/// 0.470 at 1, 0.491 at 0.5, 0.482 at 0.25, the tables alone 0.477; `docs/experiments/lm-scorer.md`).
pub const DEFAULT_LM_WEIGHTS: [f64; 5] = [0.5, 0.5, 0.5, 0.5, 0.25];

/// Most objects named in an InferRoom prefix (the most frequent first; keeps prompts short).
pub const MAX_OBJECTS: usize = 12;

/// The log-probability a model gives one continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scored {
    /// Sum of the natural-log probabilities of the continuation's tokens; minus infinity, no
    /// score, for a continuation with no tokens of its own to score (empty, or tokenised into
    /// the prefix), so that nothing ranks first for saying nothing.
    pub logprob: f64,
    /// How many tokens that was.
    pub tokens: usize,
}

impl Scored {
    /// Mean log-probability per token.
    pub fn mean(&self) -> f64 {
        self.logprob / self.tokens.max(1) as f64
    }
}

/// Scores continuations of a prefix with a language model.
pub trait Scorer: Send + Sync {
    /// Backend name for provenance (`llama.cpp`, ...).
    fn name(&self) -> &str;
    /// Model name for provenance (the GGUF file's name).
    fn model(&self) -> &str;
    /// The log-probability of each continuation after `prefix`, in order.
    fn score(&self, prefix: &str, continuations: &[String]) -> Result<Vec<Scored>, BackendError>;
}

/// A stand-in model that prefers short continuations (log-probability minus one per character,
/// one token per word): deterministic, instant, for tests and for checking the plumbing.
#[derive(Debug, Clone, Copy, Default)]
pub struct LengthScorer;

impl Scorer for LengthScorer {
    fn name(&self) -> &str {
        "length"
    }
    fn model(&self) -> &str {
        "length-v1"
    }
    fn score(&self, _prefix: &str, conts: &[String]) -> Result<Vec<Scored>, BackendError> {
        Ok(conts
            .iter()
            .map(|c| match c.split_whitespace().count() {
                0 => Scored { logprob: f64::NEG_INFINITY, tokens: 0 },
                words => Scored { logprob: -(c.trim().len() as f64), tokens: words },
            })
            .collect())
    }
}

/// A parsed template file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Template {
    /// `NAME/lm-vN`.
    pub version: String,
    /// The sentence's beginning.
    pub prefix: String,
    /// The candidate's ending (`{{candidate}}` is replaced).
    pub continuation: String,
    /// The beginning without the target, for calibration.
    pub neutral: String,
    /// Phrases for features (`top` -> `on top of it`).
    pub features: Vec<(String, String)>,
}

fn parse_template(text: &str) -> Template {
    let mut t = Template {
        version: "unversioned".into(),
        prefix: String::new(),
        continuation: " {{candidate}}".into(),
        neutral: String::new(),
        features: Vec::new(),
    };
    for line in text.lines() {
        if let Some(v) = line.strip_prefix("template: ") {
            t.version = v.trim().to_owned();
        } else if let Some(v) = line.strip_prefix("prefix: ") {
            t.prefix = v.trim_end().to_owned();
        } else if let Some(v) = line.strip_prefix("continuation: ") {
            // The continuation keeps its leading space (it joins the prefix).
            t.continuation = v.trim_end().to_owned();
        } else if let Some(v) = line.strip_prefix("neutral: ") {
            t.neutral = v.trim_end().to_owned();
        } else if let Some((k, v)) = line.strip_prefix("feature.").and_then(|l| l.split_once(':')) {
            t.features.push((k.trim().to_owned(), v.trim().to_owned()));
        }
    }
    t
}

/// The template for a query kind (ClassifyCarrier and SortCarriers share one).
pub fn completion_template(kind: QueryKind) -> Template {
    parse_template(match kind {
        QueryKind::InferRoom => INFER_ROOM,
        QueryKind::SortRooms => SORT_ROOMS,
        QueryKind::ClassifyCarrier | QueryKind::SortCarriers => CARRIERS,
        QueryKind::ReasonFeatures => REASON_FEATURES,
        QueryKind::ParseRequest => PARSE_REQUEST,
        QueryKind::VerifyFind => VERIFY_FIND,
    })
}

/// Words of a cleaned label without instance numbers (`chair 6` -> `chair`).
fn words(label: &str) -> String {
    label
        .split(' ')
        .filter(|w| !w.is_empty() && !w.chars().all(|c| c.is_ascii_digit()))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `an orange`, `a cup`.
fn with_article(noun: &str) -> String {
    let n = words(noun);
    let n = if n.is_empty() { "thing".to_owned() } else { n };
    let an = n.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {n}", if an { "an" } else { "a" })
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| f.to_ascii_uppercase().to_string() + c.as_str())
}

/// `a fridge, an oven and a sink`: distinct objects, at most [`MAX_OBJECTS`], most seen first
/// (ties alphabetical).
fn object_list(objects: &[String]) -> String {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for o in objects.iter().map(|o| words(o)).filter(|o| !o.is_empty()) {
        match counts.iter_mut().find(|(k, _)| *k == o) {
            Some((_, n)) => *n += 1,
            None => counts.push((o, 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let list: Vec<String> =
        counts.into_iter().take(MAX_OBJECTS).map(|(o, _)| with_article(&o)).collect();
    match list.len() {
        0 => "nothing recognisable".into(),
        1 => list[0].clone(),
        n => format!("{} and {}", list[..n - 1].join(", "), list[n - 1]),
    }
}

/// A rendered query: the prefix, the neutral prefix and one continuation per candidate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rendered {
    /// Template name and version.
    pub version: String,
    /// The sentence's beginning.
    pub prefix: String,
    /// The same without the target or objects.
    pub neutral: String,
    /// One ending per candidate, in candidate order.
    pub continuations: Vec<String>,
}

/// Fills the query's template.
pub fn render_completion(q: &Query) -> Rendered {
    let t = completion_template(q.kind);
    let first = q.context.first().map(|c| words(c)).unwrap_or_default();
    let fill = |s: &str| {
        s.replace("{{a target}}", &with_article(&q.target))
            .replace("{{A target}}", &capitalised(&with_article(&q.target)))
            .replace("{{objects}}", &object_list(&q.context))
            .replace("{{room}}", if first.is_empty() { "house" } else { &first })
            .replace("{{carrier}}", if first.is_empty() { "furniture" } else { &first })
            .replace("{{a seen}}", &with_article(&first))
    };
    let continuations = q
        .candidates
        .iter()
        .map(|c| {
            let phrase = match q.kind {
                QueryKind::ReasonFeatures => t
                    .features
                    .iter()
                    .find(|(k, _)| *k == c.id)
                    .map_or_else(|| c.label.clone(), |(_, v)| v.clone()),
                _ => words(&c.label),
            };
            t.continuation.replace("{{candidate}}", &phrase)
        })
        .collect();
    Rendered {
        version: t.version,
        prefix: fill(&t.prefix),
        neutral: fill(&t.neutral),
        continuations,
    }
}

/// How scores become probabilities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmSettings {
    /// Subtract the score under the neutral prefix (pointwise mutual information).
    pub calibrate: bool,
    /// Probabilities are a softmax of `sharpness` times the scores.
    pub sharpness: f64,
    /// Score by the mean log-probability per token (true) or by the sum (false).
    pub per_token: bool,
}

impl Default for LmSettings {
    fn default() -> Self {
        Self { calibrate: false, sharpness: 1.0, per_token: true }
    }
}

/// A reasoner that scores candidates with a language model.
pub struct LmReasoner<S> {
    scorer: S,
    settings: LmSettings,
    memo: Mutex<HashMap<(String, String), Scored>>,
    store: Option<Mutex<std::fs::File>>,
}

/// One line of a score store.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct StoredScore {
    model: String,
    prefix: String,
    continuation: String,
    logprob: f64,
    tokens: usize,
}

impl<S: Scorer> LmReasoner<S> {
    /// A reasoner over `scorer`.
    pub fn new(scorer: S, settings: LmSettings) -> Self {
        Self { scorer, settings, memo: Mutex::new(HashMap::new()), store: None }
    }

    /// Keeps scores in the JSON Lines file `path` (created if missing): the scores of this
    /// model already there are used instead of asking the model, new ones are appended. A
    /// malformed line is an error naming it (a last line cut short by a crash is skipped).
    pub fn with_store(self, path: &std::path::Path) -> Result<Self, crate::SetupError> {
        self.with_store_text(path).map_err(crate::SetupError)
    }

    fn with_store_text(mut self, path: &std::path::Path) -> Result<Self, String> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(format!("cannot read the score store {}: {e}", path.display())),
        };
        let lines: Vec<&str> = text.split('\n').collect();
        let mut memo = HashMap::new();
        for (k, line) in lines.iter().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            match serde_json::from_str::<StoredScore>(line) {
                Ok(r) if r.model == self.scorer.model() => {
                    memo.insert(
                        (r.prefix, r.continuation),
                        Scored { logprob: r.logprob, tokens: r.tokens },
                    );
                }
                Ok(_) => {}
                Err(_) if k + 1 == lines.len() => {} // cut short by a crash: scored again
                Err(e) => {
                    return Err(format!(
                        "{}:{}: not a stored score ({e}); fix: delete that line or the file",
                        path.display(),
                        k + 1
                    ))
                }
            }
        }
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| format!("cannot write the score store {}: {e}", path.display()))?;
        if !text.is_empty() && !text.ends_with('\n') {
            use std::io::Write;
            let _ = file.write_all(b"\n");
        }
        self.memo = Mutex::new(memo);
        self.store = Some(Mutex::new(file));
        Ok(self)
    }

    /// The scorer.
    pub fn scorer(&self) -> &S {
        &self.scorer
    }

    /// Scores of `conts` after `prefix`, from the memo where known; also the scorer calls made
    /// and the tokens scored.
    fn scored(
        &self,
        prefix: &str,
        conts: &[String],
    ) -> Result<(Vec<Scored>, u32, u64), BackendError> {
        let mut missing: Vec<String> = Vec::new();
        {
            let memo = self.memo.lock().map_err(|_| BackendError::Other("memo poisoned".into()))?;
            for c in conts {
                if !memo.contains_key(&(prefix.to_owned(), c.clone())) && !missing.contains(c) {
                    missing.push(c.clone());
                }
            }
        }
        let (mut calls, mut tokens) = (0u32, 0u64);
        if !missing.is_empty() {
            let got = self.scorer.score(prefix, &missing)?;
            if got.len() != missing.len() {
                return Err(BackendError::Other(format!(
                    "{} scored {} of {} continuations",
                    self.scorer.name(),
                    got.len(),
                    missing.len()
                )));
            }
            calls = 1;
            tokens = got.iter().map(|s| s.tokens as u64).sum();
            let mut memo =
                self.memo.lock().map_err(|_| BackendError::Other("memo poisoned".into()))?;
            let mut lines = String::new();
            for (c, s) in missing.into_iter().zip(got) {
                // No score (minus infinity) is not stored: JSON has no infinity, and it costs
                // nothing to find again.
                if self.store.is_some() && s.logprob.is_finite() {
                    let rec = StoredScore {
                        model: self.scorer.model().to_owned(),
                        prefix: prefix.to_owned(),
                        continuation: c.clone(),
                        logprob: s.logprob,
                        tokens: s.tokens,
                    };
                    lines.push_str(&serde_json::to_string(&rec).unwrap_or_default());
                    lines.push('\n');
                }
                memo.insert((prefix.to_owned(), c), s);
            }
            if let Some(store) = &self.store {
                use std::io::Write;
                let mut f =
                    store.lock().map_err(|_| BackendError::Other("store poisoned".into()))?;
                f.write_all(lines.as_bytes()).map_err(|e| {
                    BackendError::Other(format!("cannot append to the score store: {e}"))
                })?;
            }
        }
        let memo = self.memo.lock().map_err(|_| BackendError::Other("memo poisoned".into()))?;
        let out = conts.iter().map(|c| memo[&(prefix.to_owned(), c.clone())]).collect();
        Ok((out, calls, tokens))
    }

    /// Probabilities of the query's candidates (in candidate order), with the provenance of the
    /// scoring.
    pub fn scores(&self, p: &Prepared) -> Result<(Vec<f64>, Provenance), BackendError> {
        let r = render_completion(&p.query);
        let (scored, mut calls, mut tokens) = self.scored(&r.prefix, &r.continuations)?;
        let value = |x: &Scored| if self.settings.per_token { x.mean() } else { x.logprob };
        let mut s: Vec<f64> = scored.iter().map(value).collect();
        if self.settings.calibrate {
            let (base, c2, t2) = self.scored(&r.neutral, &r.continuations)?;
            calls += c2;
            tokens += t2;
            for (x, b) in s.iter_mut().zip(&base) {
                *x -= value(b);
            }
        }
        let mut prov = Provenance::local(self.scorer.name());
        prov.model = self.scorer.model().to_owned();
        prov.template = r.version;
        prov.requests = calls;
        prov.tokens = tokens;
        prov.cache_hit = calls == 0;
        Ok((softmax(&s, self.settings.sharpness), prov))
    }
}

/// `exp(k x_i) / sum exp(k x_j)`, stable; non-finite scores count as very unlikely.
pub fn softmax(x: &[f64], k: f64) -> Vec<f64> {
    let x: Vec<f64> = x.iter().map(|v| if v.is_finite() { k * v } else { -1e9 }).collect();
    let m = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = x.iter().map(|v| (v - m).exp()).collect();
    let s: f64 = e.iter().sum();
    e.iter().map(|v| v / s).collect()
}

impl<S: Scorer> Reasoner for LmReasoner<S> {
    fn name(&self) -> &str {
        self.scorer.name()
    }

    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        if prepared.query.candidates.is_empty() {
            return Err(ReasonError::NoCandidates { kind: prepared.query.kind });
        }
        let (scores, prov) = self.scores(prepared)?;
        Ok(decide_from_scores(prepared, &scores, prov))
    }
}

/// The commonsense tables and a language model together: see the module docs.
pub struct Combined<S> {
    lm: LmReasoner<S>,
    /// Exponent of the model's distribution in the product, by query kind in the order of
    /// [`QueryKind::ALL`] (1: equal say; 0: tables only).
    pub lm_weights: [f64; 5],
}

impl<S: Scorer> Combined<S> {
    /// Tables times `lm`, with the model's exponent `lm_weight` for every query.
    pub fn new(lm: LmReasoner<S>, lm_weight: f64) -> Self {
        Self { lm, lm_weights: [lm_weight; 5] }
    }

    /// Tables times `lm` with an exponent per query kind.
    pub fn with_weights(lm: LmReasoner<S>, lm_weights: [f64; 5]) -> Self {
        Self { lm, lm_weights }
    }
}

impl<S: Scorer> Reasoner for Combined<S> {
    fn name(&self) -> &str {
        "embedded+lm"
    }

    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        if prepared.query.candidates.is_empty() {
            return Err(ReasonError::NoCandidates { kind: prepared.query.kind });
        }
        let (tables, uninformed) = EmbeddedReasoner.scores(prepared);
        let kind = prepared.query.kind;
        // The request's queries are the tables' (their readings, WordNet's kinds): the model's
        // say over them is nil.
        let w = QueryKind::ALL.iter().position(|k| *k == kind).map_or(0.0, |i| self.lm_weights[i]);
        let tables_alone = || {
            let mut prov = Provenance::local("embedded");
            prov.model = "commonsense-tables/v1".into();
            prov.uninformed = uninformed;
            decide_from_scores(prepared, &tables, prov)
        };
        if w == 0.0 {
            return Ok(tables_alone()); // the model has no say: do not ask it
        }
        match self.lm.scores(prepared) {
            Ok((lm, lm_prov)) => {
                let mut s: Vec<f64> =
                    tables.iter().zip(&lm).map(|(t, l)| t * l.max(1e-300).powf(w)).collect();
                let sum: f64 = s.iter().sum();
                if sum > 0.0 && sum.is_finite() {
                    s.iter_mut().for_each(|x| *x /= sum);
                } else {
                    s = tables.clone();
                }
                let mut prov = lm_prov;
                prov.backend = format!("embedded+{}", prov.backend);
                prov.model = format!("commonsense-tables/v1+{}", prov.model);
                prov.uninformed = false;
                Ok(decide_from_scores(prepared, &s, prov))
            }
            Err(e) => Ok(tables_alone().with_fallback(format!("{}: {e}", self.lm.name()))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clean;

    #[test]
    fn articles_and_lists_read_as_english() {
        assert_eq!(with_article("orange"), "an orange");
        assert_eq!(with_article("cup 3"), "a cup");
        assert_eq!(with_article(""), "a thing");
        let objs: Vec<String> = ["fridge", "oven", "fridge", "sink 2"].map(String::from).to_vec();
        assert_eq!(object_list(&objs), "a fridge, an oven and a sink");
        assert_eq!(object_list(&[]), "nothing recognisable");
    }

    #[test]
    fn softmax_is_a_distribution_and_orders_like_the_scores() {
        let p = softmax(&[-1.0, -3.0, f64::NAN, -2.0], 1.0);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(p[0] > p[3] && p[3] > p[1] && p[1] > p[2]);
    }

    #[test]
    fn memo_asks_each_continuation_once() {
        struct Counting(std::sync::atomic::AtomicUsize);
        impl Scorer for Counting {
            fn name(&self) -> &str {
                "counting"
            }
            fn model(&self) -> &str {
                "m"
            }
            fn score(&self, p: &str, c: &[String]) -> Result<Vec<Scored>, BackendError> {
                self.0.fetch_add(c.len(), std::sync::atomic::Ordering::SeqCst);
                LengthScorer.score(p, c)
            }
        }
        let r = LmReasoner::new(Counting(0.into()), LmSettings::default());
        let dir = std::env::temp_dir().join(format!("godhs-lm-store-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let store = dir.join("scores.jsonl");
        let _ = std::fs::remove_file(&store);
        let rooms = vec![("a".to_string(), "kitchen".to_string()), ("b".into(), "bathroom".into())];
        let d1 = r.sort_rooms("orange", &rooms).unwrap();
        let d2 = r.sort_rooms("orange", &rooms).unwrap();
        assert_eq!(d1.order(), d2.order());
        assert_eq!(r.scorer().0.load(std::sync::atomic::Ordering::SeqCst), 2);
        assert!(d2.provenance().cache_hit && !d1.provenance().cache_hit);
        let _ = clean::prepare_sort_rooms("x", &rooms);

        // A score store: the second reasoner asks its model nothing and answers the same.
        let a =
            LmReasoner::new(Counting(0.into()), LmSettings::default()).with_store(&store).unwrap();
        let da = a.sort_rooms("orange", &rooms).unwrap();
        assert_eq!(a.scorer().0.load(std::sync::atomic::Ordering::SeqCst), 2);
        let b =
            LmReasoner::new(Counting(0.into()), LmSettings::default()).with_store(&store).unwrap();
        let db = b.sort_rooms("orange", &rooms).unwrap();
        assert_eq!(b.scorer().0.load(std::sync::atomic::Ordering::SeqCst), 0);
        assert_eq!(da.order(), db.order());
        assert_eq!(da.probabilities(), db.probabilities());
        // A line cut short at the end is skipped; one in the middle is an error naming it.
        let text = std::fs::read_to_string(&store).unwrap();
        std::fs::write(&store, format!("{text}{{\"model\": \"m\", \"pre")).unwrap();
        assert!(LmReasoner::new(LengthScorer, LmSettings::default()).with_store(&store).is_ok());
        std::fs::write(&store, format!("garbage\n{text}")).unwrap();
        let e =
            LmReasoner::new(LengthScorer, LmSettings::default()).with_store(&store).err().unwrap();
        assert!(e.0.contains("scores.jsonl:1"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

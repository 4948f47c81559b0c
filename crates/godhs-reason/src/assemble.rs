//! Building the reasoner a [`ReasonerSpec`] names, with the fault and recording wrappers
//! configured from [`ReasonerSettings`] (which `godhs.toml` and the command line fill).
//!
//! A chat backend is stacked as: transcript (optional) <- recorder <- budget <- circuit breaker
//! <- retries <- HTTP; the pipeline runs on top, and the uninformed [`OrderReasoner`] answers when
//! the model cannot (except in replay mode, where a missing answer is an error).

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::cache::{read_records, CacheMode, Recorded};
use crate::chat::{BackendError, ChatBackend, ChatRequest, ChatResponse};
use crate::faults::{Budget, Budgeted, CircuitBreaker, Clock, RetryPolicy, Retrying, SystemClock};
use crate::reasoner::{LlmReasoner, OrderReasoner, Reasoner};
use crate::spec::ReasonerSpec;

/// Settings of the reasoner stack.
#[derive(Debug, Clone, PartialEq)]
pub struct ReasonerSettings {
    /// Sampling and jitter seed.
    pub seed: u64,
    /// Re-asks after a bad answer.
    pub max_reasks: u32,
    /// Connect timeout.
    pub connect_timeout: Duration,
    /// Whole-request timeout.
    pub request_timeout: Duration,
    /// Retries.
    pub retry: RetryPolicy,
    /// Consecutive failures that open the breaker.
    pub breaker_threshold: u32,
    /// How long the breaker stays open.
    pub breaker_cooldown: Duration,
    /// The episode's budget.
    pub budget: Budget,
    /// Recorded answers mode.
    pub cache: CacheMode,
    /// Where recorded answers live.
    pub cache_dir: PathBuf,
    /// A file holding the API key (instead of `OPENAI_API_KEY`).
    pub api_key_file: Option<PathBuf>,
    /// How a language model's scores become probabilities (`lm:`, `embedded+lm:`).
    pub lm: crate::lm::LmSettings,
    /// The model's exponent in `embedded+lm:`, for every query (`None`: the defaults per query
    /// kind, [`crate::lm::DEFAULT_LM_WEIGHTS`]).
    pub lm_weight: Option<f64>,
    /// A JSON Lines file keeping the model's scores between runs.
    pub lm_store: Option<PathBuf>,
}

impl Default for ReasonerSettings {
    fn default() -> Self {
        Self {
            seed: 0,
            max_reasks: 2,
            connect_timeout: Duration::from_secs(5),
            request_timeout: Duration::from_secs(120),
            retry: RetryPolicy::default(),
            breaker_threshold: 3,
            breaker_cooldown: Duration::from_secs(30),
            budget: Budget::default(),
            cache: CacheMode::Off,
            cache_dir: PathBuf::from("recordings"),
            api_key_file: None,
            lm: crate::lm::LmSettings::default(),
            lm_weight: None,
            lm_store: None,
        }
    }
}

/// One exchange with a backend, kept for display and traces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Exchange {
    /// What was sent.
    pub request: ChatRequest,
    /// What came back (or the error, as text).
    pub response: Result<ChatResponse, String>,
}

/// Keeps every exchange of the backend below it.
#[derive(Debug, Default)]
pub struct Transcript {
    exchanges: Mutex<Vec<Exchange>>,
}

impl Transcript {
    /// The exchanges so far.
    pub fn exchanges(&self) -> Vec<Exchange> {
        self.exchanges.lock().map(|e| e.clone()).unwrap_or_default()
    }
}

struct Transcribed<B> {
    inner: B,
    transcript: Arc<Transcript>,
}

impl<B: ChatBackend> ChatBackend for Transcribed<B> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        let r = self.inner.complete(request);
        if let Ok(mut e) = self.transcript.exchanges.lock() {
            e.push(Exchange {
                request: request.clone(),
                response: r.clone().map_err(|e| e.to_string()),
            });
        }
        r
    }
}

/// A backend that is never reached (replay only).
struct Nothing(String);

impl ChatBackend for Nothing {
    fn name(&self) -> &str {
        &self.0
    }
    fn complete(&self, _: &ChatRequest) -> Result<ChatResponse, BackendError> {
        Err(BackendError::Other("replay mode sends nothing".into()))
    }
}

fn pipeline(
    backend: Box<dyn ChatBackend>,
    model: &str,
    s: &ReasonerSettings,
) -> LlmReasoner<Box<dyn ChatBackend>> {
    let mut r = LlmReasoner::new(backend, model);
    r.seed = s.seed;
    r.max_reasks = s.max_reasks;
    r
}

#[cfg_attr(not(any(feature = "ollama", feature = "openai")), allow(dead_code))]
fn wrap(
    http: Box<dyn ChatBackend>,
    name: &str,
    s: &ReasonerSettings,
    transcript: Option<Arc<Transcript>>,
) -> Result<Box<dyn ChatBackend>, String> {
    let clock: Arc<dyn Clock> = Arc::new(SystemClock::default());
    let b = Retrying::new(http, s.retry, clock.clone(), s.seed);
    let b = CircuitBreaker::new(b, s.breaker_threshold, s.breaker_cooldown, clock.clone());
    let b = Budgeted::new(b, s.budget, clock);
    let b: Box<dyn ChatBackend> = if s.cache == CacheMode::Off {
        Box::new(b)
    } else {
        Box::new(Recorded::new(Some(b), name, &s.cache_dir, s.cache).map_err(|e| e.to_string())?)
    };
    Ok(match transcript {
        Some(t) => Box::new(Transcribed { inner: b, transcript: t }),
        None => b,
    })
}

/// Builds the reasoner `spec` names. The error says how to fix the setting.
pub fn build_reasoner(
    spec: &ReasonerSpec,
    s: &ReasonerSettings,
    transcript: Option<Arc<Transcript>>,
) -> Result<Box<dyn Reasoner>, crate::SetupError> {
    match spec {
        ReasonerSpec::Order => Ok(Box::new(OrderReasoner)),
        ReasonerSpec::Embedded => Ok(Box::new(crate::embedded::EmbeddedReasoner)),
        ReasonerSpec::Ollama(model) => {
            #[cfg(feature = "ollama")]
            {
                let http = crate::http::Ollama::from_env(crate::http::HttpSettings {
                    connect_timeout: s.connect_timeout,
                    request_timeout: s.request_timeout,
                });
                let b = wrap(Box::new(http), "ollama", s, transcript)?;
                Ok(Box::new(crate::reasoner::Fallback::new(pipeline(b, model, s), OrderReasoner)))
            }
            #[cfg(not(feature = "ollama"))]
            {
                let _ = (model, transcript);
                Err("this godhs was built without the `ollama` feature; rebuild with `cargo build --release -p godhs --features ollama`".into())
            }
        }
        ReasonerSpec::OpenAi(model) => {
            #[cfg(feature = "openai")]
            {
                let http = crate::http::OpenAi::from_env(
                    s.api_key_file.as_deref(),
                    crate::http::HttpSettings {
                        connect_timeout: s.connect_timeout,
                        request_timeout: s.request_timeout,
                    },
                )?;
                let b = wrap(Box::new(http), "openai", s, transcript)?;
                Ok(Box::new(crate::reasoner::Fallback::new(pipeline(b, model, s), OrderReasoner)))
            }
            #[cfg(not(feature = "openai"))]
            {
                let _ = (model, transcript);
                Err("this godhs was built without the `openai` feature; rebuild with `cargo build --release -p godhs --features openai`".into())
            }
        }
        ReasonerSpec::Lm(path) | ReasonerSpec::EmbeddedLm(path) => {
            #[cfg(feature = "llm")]
            {
                let scorer = crate::llama::LlamaScorer::load(path)?;
                let mut lm = crate::lm::LmReasoner::new(scorer, s.lm);
                if let Some(store) = &s.lm_store {
                    lm = lm.with_store(store)?;
                }
                Ok(if matches!(spec, ReasonerSpec::Lm(_)) {
                    Box::new(crate::reasoner::Fallback::new(lm, OrderReasoner))
                } else {
                    Box::new(match s.lm_weight {
                        Some(w) => crate::lm::Combined::new(lm, w),
                        None => {
                            crate::lm::Combined::with_weights(lm, crate::lm::DEFAULT_LM_WEIGHTS)
                        }
                    })
                })
            }
            #[cfg(not(feature = "llm"))]
            {
                let _ = path;
                Err("this godhs was built without the `llm` feature; install cmake and clang (`apt-get install cmake clang libclang-dev`) and rebuild with `cargo build --release -p godhs --features llm`".into())
            }
        }
        ReasonerSpec::Replay(dir) => {
            let records = read_records(dir).map_err(|e| e.to_string())?;
            let mut pairs: Vec<(String, String)> =
                records.iter().map(|r| (r.backend.clone(), r.request.model.clone())).collect();
            pairs.sort();
            pairs.dedup();
            let (backend, model) = match pairs.as_slice() {
                [one] => one.clone(),
                [] => return Err(crate::SetupError(format!("{} holds no recorded answers (answers.jsonl); record a run first with cache = \"record\"", dir.display()))),
                many => return Err(crate::SetupError(format!("{} mixes recordings of {} backend/model pairs ({}); keep one per directory", dir.display(), many.len(), many.iter().map(|(b, m)| format!("{b}:{m}")).collect::<Vec<_>>().join(", ")))),
            };
            let rec =
                Recorded::new(Some(Nothing(backend.clone())), &backend, dir, CacheMode::Replay)
                    .map_err(|e| e.to_string())?;
            let b: Box<dyn ChatBackend> = match transcript {
                Some(t) => Box::new(Transcribed { inner: rec, transcript: t }),
                None => Box::new(rec),
            };
            Ok(Box::new(pipeline(b, &model, s)))
        }
    }
}

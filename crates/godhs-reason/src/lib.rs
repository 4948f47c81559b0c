//! # godhs-reason: the reasoner layer
//!
//! In GODHS every level of the hierarchy asks a question (paper Algorithm 1, eqs. 1-3): InferRoom,
//! SortRooms, ClassifyCarrier, SortCarriers, ReasonFeatures (`query`). A [`Reasoner`] answers
//! them; only a validated [`Decision`] leaves this crate.
//!
//! The language-model path is the paper's multi-stage pipeline (Fig. 3): `clean` the input
//! (plain-word labels, candidates as ids), reason with a structured `prompt` and the answer's
//! JSON schema as the backend's output constraint (`chat`), `correct` the answer strictly and
//! re-ask with feedback ([`reasoner::LlmReasoner`]), then fall back ([`reasoner::Fallback`]).
//! Fault tolerance (`faults`) and recorded answers (`cache`) wrap any backend. HTTP backends
//! for Ollama and OpenAI-compatible servers sit behind the `ollama` and `openai` features; the
//! small GGUF models of the language-model scorer are fetched from PyPI with pip (`fetch`).
//!
//! ```
//! use godhs_reason::{LlmReasoner, Reasoner};
//! use godhs_reason::{Reply, Scripted};
//!
//! let backend = Scripted::new(vec![Reply::Text(r#"{"order": ["r2", "r1"]}"#.into())]);
//! let reasoner = LlmReasoner::new(backend, "test-model");
//! let rooms = vec![("bath".to_string(), "bathroom".to_string()), ("k".to_string(), "kitchen".to_string())];
//! let d = reasoner.sort_rooms("orange", &rooms).unwrap();
//! assert_eq!(d.order(), ["k", "bath"]);
//! assert_eq!(d.provenance().reasks, 0);
//! ```

mod assemble;
mod cache;
mod chat;
mod clean;
mod config;
mod correct;
mod decision;
mod embedded;
mod faults;
mod fetch;
#[cfg(any(feature = "ollama", feature = "openai"))]
mod http;
#[cfg(feature = "llm")]
mod llama;
mod lm;
mod prompt;
mod query;
mod reasoner;
mod request;
mod scripted;
mod setup;
mod spec;

pub use chat::{BackendError, ChatBackend, ChatRequest, ChatResponse};
pub use decision::{Correction, Decision, Provenance};
pub use embedded::EmbeddedReasoner;
pub use query::{Query, QueryKind};
pub use reasoner::{Fallback, LlmReasoner, OrderReasoner, ReasonError, Reasoner};
pub use request::{
    categories_above, category_members, category_target, read_corpus, read_request, similar_labels,
    target_of_concept, typo_budget, PhrasingResult, Reading, RequestError, Target,
    MAX_REQUEST_CHARS, MAX_TARGETS, PURPOSES, REQUEST_CORPUS, REQUEST_CORPUS_HELD_OUT, STOP_WORDS,
};
pub use setup::SetupError;

pub use assemble::{build_reasoner, Exchange, ReasonerSettings, Transcript};
pub use cache::{read_records, request_key, CacheError, CacheMode, Record, Recorded};
pub use chat::{Finish, Message};
pub use clean::{
    canonical, normalize_label, prepare_classify_carrier, prepare_infer_room,
    prepare_parse_request, prepare_reason_features, prepare_sort_carriers, prepare_sort_rooms,
    prepare_verify_find, prepare_verify_target, Cleaning, Prepared, MAX_CANDIDATES,
    MAX_LABEL_CHARS, MAX_REQUEST_PROMPT_CHARS, NON_CARRIERS,
};
pub use config::{
    config_schema_json, load_config, parse_config, ConfigFile, DetectorSection, ReasonerSection,
    Ros2Section,
};
pub use correct::{correct, AnswerError, Corrected, ANSWER_SYNONYMS, MAX_ANSWER_BYTES};
pub use embedded::{
    feature_prior, resolve_concept, Knowledge, CLASSIFY_KEEP, FEATURES_KEEP, FEATURE_PRIOR, HOUSE,
    LABEL_SYNONYMS, PRIOR_SHARE, ROOM_AFFINITY, ROOM_SHARE, ROOM_SYNONYMS,
};
pub use faults::{
    Budget, Budgeted, CircuitBreaker, Clock, MockClock, RetryPolicy, Retrying, SystemClock,
};
pub use fetch::{fetch_model, known_model, read_checked, FetchError, KnownModel, MODELS};
#[cfg(any(feature = "ollama", feature = "openai"))]
pub use http::{ollama_base_url, strict_schema, HttpSettings, Ollama, OpenAi, Secret};
#[cfg(feature = "llm")]
pub use llama::{LlamaScorer, GROUP, N_CTX};
pub use lm::{
    completion_template, render_completion, softmax, Combined, LengthScorer, LmReasoner,
    LmSettings, Rendered, Scored, Scorer, Template, DEFAULT_LM_WEIGHTS, MAX_OBJECTS,
};
pub use prompt::{feedback_prompt, render_prompt, template_version, SYSTEM_PROMPT};
pub use query::Candidate;
pub use scripted::{allowed_ids, AnswerFn, Chaos, Reply, Scripted};
pub use spec::ReasonerSpec;

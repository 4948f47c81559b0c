//! Chat backends: what a language-model server is asked and answers, and how it fails.
//!
//! A [`ChatBackend`] sends one request (system and user messages, the answer's JSON schema,
//! deterministic options) and returns the raw text with how generation ended. Fault tolerance
//! (retries, circuit breaking, budgets), recording and validation are wrappers around it, never
//! flags inside it.

use serde::{Deserialize, Serialize};

/// One chat message.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Message {
    /// `system`, `user` or `assistant`.
    pub role: String,
    /// The text.
    pub content: String,
}

impl Message {
    /// A message with a role.
    pub fn new(role: &str, content: impl Into<String>) -> Self {
        Self { role: role.to_owned(), content: content.into() }
    }
}

/// A request to a chat backend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChatRequest {
    /// Model name.
    pub model: String,
    /// Prompt template and version the messages were rendered from.
    pub template: String,
    /// The conversation so far.
    pub messages: Vec<Message>,
    /// JSON Schema the answer must follow (the backend's structured-output constraint).
    pub schema: serde_json::Value,
    /// Sampling temperature (0: deterministic).
    pub temperature: f64,
    /// Sampling seed.
    pub seed: u64,
    /// Most tokens to generate.
    pub max_tokens: u32,
}

/// How generation ended.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Finish {
    /// It finished normally.
    Stop,
    /// It ran out of tokens (the text is truncated).
    Length,
    /// The model refused, with its reason.
    Refusal(String),
}

/// A backend's answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChatResponse {
    /// The generated text.
    pub text: String,
    /// How it ended.
    pub finish: Finish,
    /// Tokens read and written, where the server reports them.
    pub tokens: u64,
    /// Requests it took (retries included).
    #[serde(default = "one")]
    pub attempts: u32,
    /// Whether it was replayed from recorded answers.
    #[serde(default)]
    pub cache_hit: bool,
}

fn one() -> u32 {
    1
}

/// Why a backend gave no answer.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, Serialize)]
pub enum BackendError {
    /// No connection could be made (server down, refused, unknown host).
    #[error("cannot connect to {url}: {detail}")]
    Connect {
        /// The server's address (never with credentials).
        url: String,
        /// What failed.
        detail: String,
    },
    /// The request or the answer took longer than allowed.
    #[error("no answer from {url} within {timeout_ms} ms")]
    Timeout {
        /// The server's address.
        url: String,
        /// The limit.
        timeout_ms: u64,
    },
    /// The server answered with an error status.
    #[error("{url} answered HTTP {status}: {detail}")]
    Status {
        /// The server's address.
        url: String,
        /// HTTP status.
        status: u16,
        /// Seconds the server asked to wait (`Retry-After`).
        retry_after_s: Option<u64>,
        /// The server's message (cut short).
        detail: String,
    },
    /// The server answered 200 with something that is not a valid reply of its protocol (an
    /// `{"error": ...}` body, HTML, invalid JSON).
    #[error("{url} sent an invalid reply: {detail}")]
    Protocol {
        /// The server's address.
        url: String,
        /// What was wrong.
        detail: String,
    },
    /// A circuit breaker is open after repeated failures: nothing was sent.
    #[error("circuit open after {failures} consecutive failures; next trial in {retry_in_ms} ms")]
    CircuitOpen {
        /// Consecutive failures that opened it.
        failures: u32,
        /// Time until a trial request is allowed.
        retry_in_ms: u64,
    },
    /// The episode's budget of calls, tokens or time is spent.
    #[error("reasoner budget exhausted: {0}")]
    Budget(String),
    /// A recorded answer was required but none exists.
    #[error("no recorded answer for request {key} in {dir}")]
    ReplayMiss {
        /// The request's key.
        key: String,
        /// The recording directory.
        dir: String,
    },
    /// A scripted or chaos backend's deliberate failure, or another local fault.
    #[error("{0}")]
    Other(String),
}

impl BackendError {
    /// Whether trying again may help: network errors, timeouts, 408, 429 and 5xx.
    pub fn is_retryable(&self) -> bool {
        match self {
            BackendError::Connect { .. } | BackendError::Timeout { .. } => true,
            BackendError::Status { status, .. } => {
                *status == 408 || *status == 429 || *status >= 500
            }
            _ => false,
        }
    }

    /// The wait the server asked for, if any.
    pub fn retry_after_s(&self) -> Option<u64> {
        match self {
            BackendError::Status { retry_after_s, .. } => *retry_after_s,
            _ => None,
        }
    }
}

/// A language-model server (or a stand-in for one).
pub trait ChatBackend: Send + Sync {
    /// Backend name for provenance (`ollama`, `openai`, `scripted`, ...).
    fn name(&self) -> &str;

    /// Sends one request and returns the answer.
    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError>;
}

impl<T: ChatBackend + ?Sized> ChatBackend for Box<T> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        (**self).complete(request)
    }
}

impl<T: ChatBackend + ?Sized> ChatBackend for std::sync::Arc<T> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        (**self).complete(request)
    }
}

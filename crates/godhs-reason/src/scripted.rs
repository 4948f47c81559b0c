//! Test backends: [`Scripted`] answers from a script, [`Chaos`] misbehaves on purpose. Tests
//! never need a network or a model server.

use std::sync::Mutex;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::chat::{BackendError, ChatBackend, ChatRequest, ChatResponse, Finish};

/// One scripted reply.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    /// Answer this text, finishing normally.
    Text(String),
    /// Answer this text, cut off.
    Truncated(String),
    /// Refuse.
    Refusal(String),
    /// Fail.
    Error(BackendError),
}

/// A function that computes a reply from a request.
pub type AnswerFn = Box<dyn Fn(&ChatRequest) -> Reply + Send + Sync>;

/// Answers from a script, in order; when it runs out, the closure (if any) answers.
pub struct Scripted {
    script: Mutex<std::collections::VecDeque<Reply>>,
    answer: Option<AnswerFn>,
    calls: Mutex<Vec<ChatRequest>>,
}

impl Scripted {
    /// A backend replying from `script` in order.
    pub fn new(script: Vec<Reply>) -> Self {
        Self { script: Mutex::new(script.into()), answer: None, calls: Mutex::new(Vec::new()) }
    }

    /// A backend whose replies a function computes from each request.
    pub fn with(answer: impl Fn(&ChatRequest) -> Reply + Send + Sync + 'static) -> Self {
        Self {
            script: Mutex::new(Default::default()),
            answer: Some(Box::new(answer)),
            calls: Mutex::new(Vec::new()),
        }
    }

    /// The requests received so far.
    pub fn calls(&self) -> Vec<ChatRequest> {
        self.calls.lock().map(|c| c.clone()).unwrap_or_default()
    }
}

impl ChatBackend for Scripted {
    fn name(&self) -> &str {
        "scripted"
    }

    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        if let Ok(mut c) = self.calls.lock() {
            c.push(request.clone());
        }
        let next = self.script.lock().ok().and_then(|mut s| s.pop_front());
        let reply = match (next, &self.answer) {
            (Some(r), _) => r,
            (None, Some(f)) => f(request),
            (None, None) => Reply::Error(BackendError::Other("the script is exhausted".into())),
        };
        let ok = |text: String, finish| {
            Ok(ChatResponse { text, finish, tokens: 10, attempts: 1, cache_hit: false })
        };
        match reply {
            Reply::Text(t) => ok(t, Finish::Stop),
            Reply::Truncated(t) => ok(t, Finish::Length),
            Reply::Refusal(r) => ok(String::new(), Finish::Refusal(r)),
            Reply::Error(e) => Err(e),
        }
    }
}

/// Misbehaves on purpose: with probability `failure_rate` a call fails or returns garbage;
/// otherwise it answers with the allowed ids in order. Seeded.
pub struct Chaos {
    failure_rate: f64,
    rng: Mutex<ChaCha8Rng>,
}

impl Chaos {
    /// A chaos backend.
    pub fn new(failure_rate: f64, seed: u64) -> Self {
        Self { failure_rate, rng: Mutex::new(ChaCha8Rng::seed_from_u64(seed)) }
    }
}

/// The allowed ids of a request, read back from its schema.
pub fn allowed_ids(request: &ChatRequest) -> Vec<String> {
    request.schema["properties"]["order"]["items"]["enum"]
        .as_array()
        .map(|a| a.iter().filter_map(|v| v.as_str().map(str::to_owned)).collect())
        .unwrap_or_default()
}

impl ChatBackend for Chaos {
    fn name(&self) -> &str {
        "chaos"
    }

    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        let (fail, kind) = {
            let mut g = self.rng.lock().map_err(|_| BackendError::Other("poisoned".into()))?;
            (g.random_bool(self.failure_rate.clamp(0.0, 1.0)), g.random_range(0..4u8))
        };
        let ids = allowed_ids(request);
        let text = if fail {
            match kind {
                0 => {
                    return Err(BackendError::Status {
                        url: "chaos".into(),
                        status: 500,
                        retry_after_s: None,
                        detail: "chaos".into(),
                    })
                }
                1 => return Err(BackendError::Timeout { url: "chaos".into(), timeout_ms: 1 }),
                2 => "I think the kitchen is best.".to_owned(),
                _ => "{\"order\": [\"garage\"]".to_owned(),
            }
        } else {
            serde_json::json!({ "order": ids }).to_string()
        };
        Ok(ChatResponse { text, finish: Finish::Stop, tokens: 5, attempts: 1, cache_hit: false })
    }
}

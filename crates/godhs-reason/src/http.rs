//! HTTP backends for real model servers, over ureq (blocking, no async runtime), behind the
//! `ollama` and `openai` features.
//!
//! - [`Ollama`]: `POST {base}/api/chat` with `format` set to the answer's JSON schema, `options`
//!   `{temperature, seed, num_predict}`, `keep_alive`, `stream: false`. The base URL comes from
//!   `OLLAMA_HOST` as the Ollama tools read it (`host:port` or a URL; default
//!   `http://127.0.0.1:11434`). `done_reason: "length"` is a truncated answer; an `{"error": ...}`
//!   body is an error even when the status is 200.
//! - [`OpenAi`]: `POST {base}/chat/completions` with `response_format` `{type: "json_schema",
//!   json_schema: {name, schema, strict: true}}`, the schema rewritten to the strict subset
//!   ([`strict_schema`]). Base URL from `OPENAI_BASE_URL` (default `https://api.openai.com/v1`),
//!   key from `OPENAI_API_KEY` or a key file. `finish_reason: "length"` is truncated; `refusal`
//!   is a refusal. Works with OpenAI, vLLM and llama.cpp's server. A server that rejects
//!   `json_schema` but names `json_object` (llama-cpp-python's) is asked again, and from then on,
//!   with `{"type": "json_object", "schema": ...}`, which it enforces with a grammar.
//!
//! Timeouts (connect, whole request) are settings. Keys are held in [`Secret`], which never
//! prints, and are never part of a request record, a cache key or an error message.

use std::time::Duration;

use crate::chat::{BackendError, ChatBackend, ChatRequest, ChatResponse, Finish};

/// An API key: never printed, logged or recorded.
#[derive(Clone, Default, PartialEq, Eq)]
pub struct Secret(String);

impl Secret {
    /// Wraps a key.
    pub fn new(key: impl Into<String>) -> Self {
        Self(key.into())
    }

    /// Reads the key from the environment variable `var`, or from `file` (first line).
    pub fn from_env_or_file(
        var: &str,
        file: Option<&std::path::Path>,
    ) -> Result<Option<Self>, crate::SetupError> {
        if let Some(path) = file {
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("cannot read the key file {}: {e}", path.display()))?;
            let key = text.lines().next().unwrap_or("").trim().to_owned();
            if key.is_empty() {
                return Err(format!("the key file {} is empty", path.display()).into());
            }
            return Ok(Some(Self(key)));
        }
        Ok(std::env::var(var)
            .ok()
            .filter(|k| !k.trim().is_empty())
            .map(|k| Self(k.trim().to_owned())))
    }

    fn expose(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Debug for Secret {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Secret(***)")
    }
}

/// Connection settings shared by the HTTP backends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HttpSettings {
    /// Time allowed to connect.
    pub connect_timeout: Duration,
    /// Time allowed for the whole request, answer included.
    pub request_timeout: Duration,
}

impl Default for HttpSettings {
    fn default() -> Self {
        Self { connect_timeout: Duration::from_secs(5), request_timeout: Duration::from_secs(120) }
    }
}

fn agent(s: HttpSettings) -> ureq::Agent {
    ureq::Agent::config_builder()
        .timeout_connect(Some(s.connect_timeout))
        .timeout_global(Some(s.request_timeout))
        .http_status_as_error(false)
        .build()
        .into()
}

fn cut(s: &str) -> String {
    let one_line: String = s.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    one_line.chars().take(200).collect()
}

/// Sends a JSON body and returns `(status, retry_after_s, body text)`.
fn post(
    agent: &ureq::Agent,
    url: &str,
    key: Option<&Secret>,
    body: &serde_json::Value,
    timeout: Duration,
) -> Result<(u16, Option<u64>, String), BackendError> {
    let mut req = agent.post(url).header("Content-Type", "application/json");
    if let Some(k) = key {
        req = req.header("Authorization", &format!("Bearer {}", k.expose()));
    }
    let text = body.to_string();
    let mut resp = req.send(text.as_bytes()).map_err(|e| transport_error(url, e, timeout))?;
    let status = resp.status().as_u16();
    let retry_after = resp
        .headers()
        .get("retry-after")
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.trim().parse::<u64>().ok());
    let body = resp
        .body_mut()
        .with_config()
        .limit(8 * 1024 * 1024)
        .read_to_string()
        .map_err(|e| transport_error(url, e, timeout))?;
    Ok((status, retry_after, body))
}

fn transport_error(url: &str, e: ureq::Error, timeout: Duration) -> BackendError {
    match e {
        ureq::Error::Timeout(_) => {
            BackendError::Timeout { url: url.to_owned(), timeout_ms: timeout.as_millis() as u64 }
        }
        ureq::Error::Io(io) if io.kind() == std::io::ErrorKind::TimedOut => {
            BackendError::Timeout { url: url.to_owned(), timeout_ms: timeout.as_millis() as u64 }
        }
        other => BackendError::Connect { url: url.to_owned(), detail: cut(&other.to_string()) },
    }
}

fn status_error(url: &str, status: u16, retry_after_s: Option<u64>, body: &str) -> BackendError {
    let detail = serde_json::from_str::<serde_json::Value>(body)
        .ok()
        .and_then(|v| {
            v.get("error").map(|e| {
                e.get("message")
                    .and_then(|m| m.as_str())
                    .map_or_else(|| e.to_string(), str::to_owned)
            })
        })
        .unwrap_or_else(|| body.to_owned());
    BackendError::Status { url: url.to_owned(), status, retry_after_s, detail: cut(&detail) }
}

/// The JSON of a successful reply: a non-200 status, a body that is not JSON, or an
/// `{"error": ...}` body (also under status 200) is an error.
fn check_reply(
    url: &str,
    reply: (u16, Option<u64>, String),
) -> Result<serde_json::Value, BackendError> {
    let (status, retry_after, body) = reply;
    if status != 200 {
        return Err(status_error(url, status, retry_after, &body));
    }
    let v: serde_json::Value = serde_json::from_str(&body).map_err(|_| BackendError::Protocol {
        url: url.to_owned(),
        detail: format!("not JSON: {}", cut(&body)),
    })?;
    if let Some(e) = v.get("error") {
        return Err(BackendError::Protocol {
            url: url.to_owned(),
            detail: format!("error in a 200 reply: {}", cut(&e.to_string())),
        });
    }
    Ok(v)
}

/// The Ollama base URL from `OLLAMA_HOST` (`host`, `host:port` or a URL).
pub fn ollama_base_url(env: Option<&str>) -> String {
    match env.map(str::trim).filter(|s| !s.is_empty()) {
        None => "http://127.0.0.1:11434".to_owned(),
        Some(h) if h.starts_with("http://") || h.starts_with("https://") => {
            h.trim_end_matches('/').to_owned()
        }
        Some(h) if h.contains(':') => format!("http://{h}"),
        Some(h) => format!("http://{h}:11434"),
    }
}

/// An Ollama server.
#[derive(Debug, Clone)]
pub struct Ollama {
    base: String,
    agent: ureq::Agent,
    settings: HttpSettings,
    /// How long the server keeps the model loaded (`keep_alive`).
    pub keep_alive: String,
}

impl Ollama {
    /// A backend for the server at `base` (for example from [`ollama_base_url`]).
    pub fn new(base: &str, settings: HttpSettings) -> Self {
        Self {
            base: base.trim_end_matches('/').to_owned(),
            agent: agent(settings),
            settings,
            keep_alive: "10m".into(),
        }
    }

    /// A backend for the server `OLLAMA_HOST` names.
    pub fn from_env(settings: HttpSettings) -> Self {
        Self::new(&ollama_base_url(std::env::var("OLLAMA_HOST").ok().as_deref()), settings)
    }
}

impl ChatBackend for Ollama {
    fn name(&self) -> &str {
        "ollama"
    }

    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        let url = format!("{}/api/chat", self.base);
        let body = serde_json::json!({
            "model": request.model,
            "messages": request.messages,
            "stream": false,
            "format": request.schema,
            "options": {"temperature": request.temperature, "seed": request.seed, "num_predict": request.max_tokens},
            "keep_alive": self.keep_alive,
        });
        let reply = post(&self.agent, &url, None, &body, self.settings.request_timeout)?;
        let v = check_reply(&url, reply)?;
        let content = v.pointer("/message/content").and_then(|c| c.as_str()).ok_or_else(|| {
            BackendError::Protocol { url: url.clone(), detail: "no message.content".into() }
        })?;
        let finish = match v.get("done_reason").and_then(|d| d.as_str()) {
            Some("length") => Finish::Length,
            _ => Finish::Stop,
        };
        let tokens = v.get("prompt_eval_count").and_then(|t| t.as_u64()).unwrap_or(0)
            + v.get("eval_count").and_then(|t| t.as_u64()).unwrap_or(0);
        Ok(ChatResponse { text: content.to_owned(), finish, tokens, attempts: 1, cache_hit: false })
    }
}

/// Rewrites a JSON Schema to OpenAI's strict subset: every object gets
/// `additionalProperties: false` and lists all its properties as required; `minItems` and
/// `maxItems` are dropped.
pub fn strict_schema(schema: &serde_json::Value) -> serde_json::Value {
    match schema {
        serde_json::Value::Object(m) => {
            let mut out = serde_json::Map::new();
            for (k, v) in m {
                if k == "minItems" || k == "maxItems" {
                    continue;
                }
                out.insert(k.clone(), strict_schema(v));
            }
            if out.get("type").and_then(|t| t.as_str()) == Some("object") {
                out.insert("additionalProperties".into(), serde_json::Value::Bool(false));
                let keys: Vec<serde_json::Value> = out
                    .get("properties")
                    .and_then(|p| p.as_object())
                    .map(|p| p.keys().map(|k| serde_json::Value::String(k.clone())).collect())
                    .unwrap_or_default();
                out.insert("required".into(), serde_json::Value::Array(keys));
            }
            serde_json::Value::Object(out)
        }
        serde_json::Value::Array(a) => {
            serde_json::Value::Array(a.iter().map(strict_schema).collect())
        }
        other => other.clone(),
    }
}

/// An OpenAI-compatible server.
#[derive(Debug, Clone)]
pub struct OpenAi {
    base: String,
    key: Option<Secret>,
    agent: ureq::Agent,
    settings: HttpSettings,
    /// Set once the server has rejected `response_format.type = "json_schema"`: from then on
    /// the schema goes as `{"type": "json_object", "schema": ...}`.
    json_object: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

/// Whether an error reply says the server does not know `response_format` `json_schema`
/// (llama-cpp-python's server answers HTTP 500 "Input should be 'text' or 'json_object'").
fn rejects_json_schema(status: u16, body: &str) -> bool {
    matches!(status, 400 | 422 | 500)
        && body.contains("response_format")
        && body.contains("json_object")
}

impl OpenAi {
    /// A backend for the server at `base` (for example `http://127.0.0.1:8080/v1`).
    pub fn new(base: &str, key: Option<Secret>, settings: HttpSettings) -> Self {
        Self {
            base: base.trim_end_matches('/').to_owned(),
            key,
            agent: agent(settings),
            settings,
            json_object: Default::default(),
        }
    }

    /// A backend from `OPENAI_BASE_URL` and `OPENAI_API_KEY` (or `key_file`).
    pub fn from_env(
        key_file: Option<&std::path::Path>,
        settings: HttpSettings,
    ) -> Result<Self, crate::SetupError> {
        let base = std::env::var("OPENAI_BASE_URL")
            .ok()
            .filter(|b| !b.trim().is_empty())
            .unwrap_or_else(|| "https://api.openai.com/v1".into());
        let key = Secret::from_env_or_file("OPENAI_API_KEY", key_file)?;
        Ok(Self::new(&base, key, settings))
    }
}

impl ChatBackend for OpenAi {
    fn name(&self) -> &str {
        "openai"
    }

    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        let url = format!("{}/chat/completions", self.base);
        use std::sync::atomic::Ordering;
        let schema = strict_schema(&request.schema);
        let body = |json_object: bool| {
            let format = if json_object {
                serde_json::json!({"type": "json_object", "schema": schema})
            } else {
                serde_json::json!({"type": "json_schema", "json_schema": {"name": "answer", "schema": schema, "strict": true}})
            };
            serde_json::json!({
                "model": request.model,
                "messages": request.messages,
                "temperature": request.temperature,
                "seed": request.seed,
                "max_tokens": request.max_tokens,
                "response_format": format,
            })
        };
        let timeout = self.settings.request_timeout;
        let json_object = self.json_object.load(Ordering::Relaxed);
        let mut reply = post(&self.agent, &url, self.key.as_ref(), &body(json_object), timeout)?;
        if !json_object && rejects_json_schema(reply.0, &reply.2) {
            self.json_object.store(true, Ordering::Relaxed);
            reply = post(&self.agent, &url, self.key.as_ref(), &body(true), timeout)?;
        }
        let v = check_reply(&url, reply)?;
        let choice = v.pointer("/choices/0").ok_or_else(|| BackendError::Protocol {
            url: url.clone(),
            detail: "no choices".into(),
        })?;
        let tokens = v.pointer("/usage/total_tokens").and_then(|t| t.as_u64()).unwrap_or(0);
        if let Some(r) = choice.pointer("/message/refusal").and_then(|r| r.as_str()) {
            return Ok(ChatResponse {
                text: String::new(),
                finish: Finish::Refusal(cut(r)),
                tokens,
                attempts: 1,
                cache_hit: false,
            });
        }
        let content = choice.pointer("/message/content").and_then(|c| c.as_str()).unwrap_or("");
        let finish = match choice.get("finish_reason").and_then(|f| f.as_str()) {
            Some("length") => Finish::Length,
            _ => Finish::Stop,
        };
        Ok(ChatResponse { text: content.to_owned(), finish, tokens, attempts: 1, cache_hit: false })
    }
}

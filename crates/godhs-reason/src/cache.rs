//! Recorded answers: a cache keyed by the SHA-256 of the canonical request (backend, model,
//! template version, messages, schema, options), stored as JSON Lines (`answers.jsonl`) in a
//! directory a person can read and diff. Credentials are never part of a request, so they never
//! reach a key or a file.
//!
//! Modes: `off` passes through; `record` always asks the backend and appends its answer;
//! `replay` never asks (a miss is an error, so CI and benchmarks rerun an LLM experiment offline,
//! exactly); `replay-or-record` replays what it has and records the rest.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::chat::{BackendError, ChatBackend, ChatRequest, ChatResponse};

/// What the recorder does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CacheMode {
    /// Pass through.
    Off,
    /// Ask the backend and record every answer.
    Record,
    /// Only replay; a miss is an error.
    Replay,
    /// Replay what is recorded, ask and record the rest.
    ReplayOrRecord,
}

impl CacheMode {
    /// Parses `off`, `record`, `replay`, `replay-or-record`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "off" => Some(Self::Off),
            "record" => Some(Self::Record),
            "replay" => Some(Self::Replay),
            "replay-or-record" => Some(Self::ReplayOrRecord),
            _ => None,
        }
    }
}

/// One line of `answers.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The request's key.
    pub key: String,
    /// Backend name.
    pub backend: String,
    /// The request.
    pub request: ChatRequest,
    /// The answer.
    pub response: ChatResponse,
}

/// The key of a request for `backend`.
pub fn request_key(backend: &str, request: &ChatRequest) -> String {
    let canonical = serde_json::json!({
        "backend": backend,
        "model": request.model,
        "template": request.template,
        "messages": request.messages,
        "schema": request.schema,
        "temperature": request.temperature,
        "seed": request.seed,
        "max_tokens": request.max_tokens,
    });
    let digest = Sha256::digest(canonical.to_string().as_bytes());
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// Why a recording could not be read.
#[derive(Debug, thiserror::Error)]
pub enum CacheError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A line is not a record.
    #[error("{path}:{line}: not a recorded answer ({detail}); fix or remove the line")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        detail: String,
    },
}

/// Reads every record of a directory's `answers.jsonl` (none if it does not exist).
pub fn read_records(dir: &Path) -> Result<Vec<Record>, CacheError> {
    let path = dir.join("answers.jsonl");
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(&path)
        .map_err(|source| CacheError::Io { path: path.clone(), source })?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let r: Record = serde_json::from_str(line).map_err(|e| CacheError::Corrupt {
            path: path.clone(),
            line: i + 1,
            detail: e.to_string(),
        })?;
        out.push(r);
    }
    Ok(out)
}

/// A recording wrapper around a backend.
pub struct Recorded<B> {
    inner: Option<B>,
    name: String,
    dir: PathBuf,
    mode: CacheMode,
    entries: Mutex<BTreeMap<String, ChatResponse>>,
}

impl<B: ChatBackend> Recorded<B> {
    /// Wraps `inner` (which may be absent in `replay` mode) recording in `dir`.
    pub fn new(
        inner: Option<B>,
        name: &str,
        dir: &Path,
        mode: CacheMode,
    ) -> Result<Self, CacheError> {
        let mut entries = BTreeMap::new();
        for r in read_records(dir)? {
            entries.insert(r.key, r.response);
        }
        Ok(Self {
            inner,
            name: name.to_owned(),
            dir: dir.to_owned(),
            mode,
            entries: Mutex::new(entries),
        })
    }

    fn append(
        &self,
        key: &str,
        request: &ChatRequest,
        response: &ChatResponse,
    ) -> Result<(), BackendError> {
        let io = |e: std::io::Error| {
            BackendError::Other(format!("cannot record to {}: {e}", self.dir.display()))
        };
        std::fs::create_dir_all(&self.dir).map_err(io)?;
        let rec = Record {
            key: key.to_owned(),
            backend: self.name.clone(),
            request: request.clone(),
            response: ChatResponse { cache_hit: false, ..response.clone() },
        };
        let line = serde_json::to_string(&rec).map_err(|e| BackendError::Other(e.to_string()))?;
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(self.dir.join("answers.jsonl"))
            .map_err(io)?;
        writeln!(f, "{line}").map_err(io)
    }
}

impl<B: ChatBackend> ChatBackend for Recorded<B> {
    fn name(&self) -> &str {
        &self.name
    }

    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        let key = request_key(&self.name, request);
        if matches!(self.mode, CacheMode::Replay | CacheMode::ReplayOrRecord) {
            if let Some(r) = self.entries.lock().ok().and_then(|e| e.get(&key).cloned()) {
                return Ok(ChatResponse { cache_hit: true, attempts: 0, ..r });
            }
            if self.mode == CacheMode::Replay {
                return Err(BackendError::ReplayMiss { key, dir: self.dir.display().to_string() });
            }
        }
        let inner = self
            .inner
            .as_ref()
            .ok_or_else(|| BackendError::Other("no backend to record from".into()))?;
        let response = inner.complete(request)?;
        if self.mode != CacheMode::Off {
            self.append(&key, request, &response)?;
            if let Ok(mut e) = self.entries.lock() {
                e.insert(key, response.clone());
            }
        }
        Ok(response)
    }
}

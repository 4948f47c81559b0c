//! The llama.cpp scorer (feature `llm`): a GGUF model loaded in-process through the
//! `llama-cpp-2` binding, scoring continuations by their log-probability ([`crate::lm`]).
//!
//! One `score` call: a fresh context with a unified key-value cache; the prefix is decoded once
//! as sequence 0; each continuation becomes a sequence of its own that shares the prefix's cache
//! up to where the prefix and `prefix + continuation` tokenise alike (less one token, whose
//! logits predict the first new one); the continuations of a group of [`GROUP`] are decoded in
//! one batch with logits on, and the log-softmax of each next token is summed. The model is shared; calls
//! are serialised by a lock (one context at a time; llama.cpp uses [`LlamaScorer::threads`]
//! threads inside). llama.cpp's own logging is switched off.
//!
//! Build: `cmake` and `clang` (bindgen) from Debian; the workspace's `.cargo/config.toml` turns
//! on AVX2/FMA/F16C for ggml (x86-64-v3), see docs/reasoners.md, "A language model offline".

use std::num::NonZeroU32;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

use llama_cpp_2::context::params::LlamaContextParams;
use llama_cpp_2::llama_backend::LlamaBackend;
use llama_cpp_2::llama_batch::LlamaBatch;
use llama_cpp_2::model::params::LlamaModelParams;
use llama_cpp_2::model::LlamaModel;
use llama_cpp_2::token::LlamaToken;

use crate::chat::BackendError;
use crate::lm::{Scored, Scorer};

/// Longest prefix of one scoring call is half of this; the cache holds twice this many
/// tokens (the prefix once, shared, and the continuations of a group).
pub const N_CTX: u32 = 512;

/// Continuations decoded together in one batch, each as its own sequence.
pub const GROUP: usize = 16;

fn backend() -> Result<&'static LlamaBackend, String> {
    static BACKEND: OnceLock<Result<LlamaBackend, String>> = OnceLock::new();
    BACKEND
        .get_or_init(|| {
            llama_cpp_2::send_logs_to_tracing(
                llama_cpp_2::LogOptions::default().with_logs_enabled(false),
            );
            LlamaBackend::init().map_err(|e| format!("llama.cpp did not start: {e}"))
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// A GGUF model that scores continuations.
pub struct LlamaScorer {
    model: LlamaModel,
    name: String,
    /// Threads llama.cpp uses for one call (default: the machine's cores, at most 8).
    pub threads: i32,
    lock: Mutex<()>,
}

impl LlamaScorer {
    /// Loads `path`. The error names the file and what to do.
    pub fn load(path: &Path) -> Result<Self, crate::SetupError> {
        Self::load_text(path).map_err(crate::SetupError)
    }

    fn load_text(path: &Path) -> Result<Self, String> {
        let meta = std::fs::metadata(path).map_err(|e| {
            format!(
                "cannot read the model {}: {e}; get one with `godhs model fetch smollm2` and pass the path it prints",
                path.display()
            )
        })?;
        let mut magic = [0u8; 4];
        use std::io::Read;
        std::fs::File::open(path)
            .and_then(|mut f| f.read_exact(&mut magic))
            .map_err(|e| format!("cannot read the model {}: {e}", path.display()))?;
        if &magic != b"GGUF" {
            return Err(format!(
                "{} is not a GGUF model (it starts with {:?}, not \"GGUF\"); pass a .gguf file",
                path.display(),
                String::from_utf8_lossy(&magic)
            ));
        }
        let be = backend()?;
        let model =
            LlamaModel::load_from_file(be, path, &LlamaModelParams::default()).map_err(|e| {
                format!("llama.cpp could not load {} ({} bytes): {e}", path.display(), meta.len())
            })?;
        let name = path
            .file_name()
            .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        let threads = std::thread::available_parallelism().map_or(2, |n| n.get().min(8)) as i32;
        Ok(Self { model, name, threads, lock: Mutex::new(()) })
    }

    fn tokens(&self, text: &str) -> Vec<LlamaToken> {
        self.model.vocab().tokenize(text.as_bytes(), true, false)
    }

    fn fail(&self, what: impl std::fmt::Display) -> BackendError {
        BackendError::Other(format!("llama.cpp ({}): {what}", self.name))
    }
}

fn log_softmax_at(logits: &[f32], token: LlamaToken) -> f64 {
    let m = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max) as f64;
    let z: f64 = logits.iter().map(|&l| (l as f64 - m).exp()).sum();
    let t = usize::try_from(token.0).unwrap_or(usize::MAX);
    logits.get(t).map_or(f64::NEG_INFINITY, |&l| l as f64 - m - z.ln())
}

impl Scorer for LlamaScorer {
    fn name(&self) -> &str {
        "llama.cpp"
    }

    fn model(&self) -> &str {
        &self.name
    }

    fn score(&self, prefix: &str, conts: &[String]) -> Result<Vec<Scored>, BackendError> {
        let _guard = self.lock.lock().map_err(|_| self.fail("lock poisoned"))?;
        let be = backend().map_err(|e| self.fail(e))?;
        let head = self.tokens(prefix);
        if head.is_empty() || head.len() as u32 + 2 > N_CTX / 2 {
            return Err(self.fail(format!("prefix of {} tokens does not fit", head.len())));
        }
        let params = LlamaContextParams::default()
            .with_n_ctx(NonZeroU32::new(N_CTX * 2))
            .with_n_batch(N_CTX * 2)
            .with_n_ubatch(N_CTX * 2)
            .with_n_seq_max(GROUP as u32 + 1)
            .with_kv_unified(true)
            .with_n_threads(self.threads)
            .with_n_threads_batch(self.threads);
        let mut ctx = self.model.new_context(be, params).map_err(|e| self.fail(e))?;
        let mut batch = LlamaBatch::new(2 * N_CTX as usize, GROUP as i32 + 1);
        // The prefix once, as sequence 0.
        for (i, t) in head.iter().enumerate() {
            batch.add(*t, i as i32, &[0], false).map_err(|e| self.fail(e))?;
        }
        ctx.decode(&mut batch).map_err(|e| self.fail(e))?;
        // A continuation with no tokens of its own keeps no score (minus infinity): a log-
        // probability of 0 would be the best score there is.
        let mut out = vec![Scored { logprob: f64::NEG_INFINITY, tokens: 0 }; conts.len()];
        let idx: Vec<usize> = (0..conts.len()).collect();
        for group in idx.chunks(GROUP) {
            // Sequence k + 1 shares the prefix's cache up to where its tokens part from the
            // prefix's (less one token, whose logits predict the first new one), then carries
            // its own tokens; all of a group are decoded in one batch.
            batch.clear();
            let mut spans: Vec<(usize, usize, usize, usize, Vec<LlamaToken>)> = Vec::new();
            let mut room = 2 * N_CTX as usize - head.len();
            for (k, &ci) in group.iter().enumerate() {
                let full = self.tokens(&format!("{prefix}{}", conts[ci]));
                let common = head.iter().zip(&full).take_while(|(a, b)| a == b).count();
                if common == 0 || common >= full.len() {
                    continue; // nothing to score
                }
                let from = common - 1;
                let n = full.len() - 1 - from;
                if n > room {
                    return Err(self.fail(format!("{} tokens do not fit", full.len())));
                }
                room -= n;
                let seq = k as i32 + 1;
                ctx.clear_kv_cache_seq(Some(seq as u32), None, None).map_err(|e| self.fail(e))?;
                if from > 0 {
                    ctx.copy_kv_cache_seq(0, seq, None, Some(from as u32))
                        .map_err(|e| self.fail(e))?;
                }
                let at = batch.n_tokens() as usize;
                for (j, t) in full.iter().enumerate().take(full.len() - 1).skip(from) {
                    batch.add(*t, j as i32, &[seq], true).map_err(|e| self.fail(e))?;
                }
                spans.push((ci, at, from, common, full));
            }
            if spans.is_empty() {
                continue;
            }
            ctx.decode(&mut batch).map_err(|e| self.fail(e))?;
            for (ci, at, from, common, full) in spans {
                let mut lp = 0.0;
                for (j, t) in full.iter().enumerate().skip(common) {
                    // Batch entry at + (j - 1 - from) predicts token j.
                    lp += log_softmax_at(ctx.get_logits_ith((at + j - 1 - from) as i32), *t);
                }
                out[ci] = Scored { logprob: lp, tokens: full.len() - common };
            }
            for k in 0..group.len() {
                ctx.clear_kv_cache_seq(Some(k as u32 + 1), None, None).map_err(|e| self.fail(e))?;
            }
        }
        Ok(out)
    }
}

//! Fault tolerance as wrappers around any [`ChatBackend`]: retries with exponential backoff and
//! full jitter, a circuit breaker, and a per-episode budget. Time and randomness are injected
//! ([`Clock`], a seeded generator), so tests drive them and runs repeat exactly.
//!
//! - [`Retrying`]: retries only what [`BackendError::is_retryable`] allows (network errors,
//!   timeouts, 408, 429, 5xx), at most `max_attempts` requests in all; waits a uniformly random
//!   time in `[0, min(max_delay, base_delay * 2^n)]` (full jitter), or what `Retry-After` asks
//!   (capped at `max_delay`).
//! - [`CircuitBreaker`]: after `threshold` (default 3) consecutive failures it opens and sends
//!   nothing; after `cooldown` one trial request goes through; success closes it.
//! - [`Budgeted`]: refuses requests once the episode's calls, tokens or time are spent.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::chat::{BackendError, ChatBackend, ChatRequest, ChatResponse};

/// Time as the reasoner layer sees it.
pub trait Clock: Send + Sync {
    /// Time since an arbitrary start.
    fn now(&self) -> Duration;
    /// Waits.
    fn sleep(&self, d: Duration);
}

/// The real clock.
#[derive(Debug)]
pub struct SystemClock {
    start: std::time::Instant,
}

impl Default for SystemClock {
    fn default() -> Self {
        Self { start: std::time::Instant::now() }
    }
}

impl Clock for SystemClock {
    fn now(&self) -> Duration {
        self.start.elapsed()
    }
    fn sleep(&self, d: Duration) {
        std::thread::sleep(d);
    }
}

/// A clock that tests drive: `sleep` advances it at once.
#[derive(Debug, Default, Clone)]
pub struct MockClock {
    now: Arc<Mutex<Duration>>,
}

impl MockClock {
    /// Moves time forward.
    pub fn advance(&self, d: Duration) {
        if let Ok(mut n) = self.now.lock() {
            *n += d;
        }
    }
}

impl Clock for MockClock {
    fn now(&self) -> Duration {
        self.now.lock().map(|n| *n).unwrap_or_default()
    }
    fn sleep(&self, d: Duration) {
        self.advance(d);
    }
}

/// How [`Retrying`] retries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RetryPolicy {
    /// Most requests in all, the first included (default 3).
    pub max_attempts: u32,
    /// Base delay (default 250 ms).
    pub base_delay: Duration,
    /// Longest delay (default 8 s).
    pub max_delay: Duration,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        Self {
            max_attempts: 3,
            base_delay: Duration::from_millis(250),
            max_delay: Duration::from_secs(8),
        }
    }
}

/// Retries retryable failures of the inner backend.
pub struct Retrying<B> {
    inner: B,
    policy: RetryPolicy,
    clock: Arc<dyn Clock>,
    rng: Mutex<ChaCha8Rng>,
}

impl<B> Retrying<B> {
    /// Wraps `inner`; jitter is drawn from `seed`.
    pub fn new(inner: B, policy: RetryPolicy, clock: Arc<dyn Clock>, seed: u64) -> Self {
        Self { inner, policy, clock, rng: Mutex::new(ChaCha8Rng::seed_from_u64(seed)) }
    }
}

impl<B: ChatBackend> ChatBackend for Retrying<B> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        let mut attempt = 0u32;
        loop {
            attempt += 1;
            match self.inner.complete(request) {
                Ok(mut r) => {
                    r.attempts = attempt;
                    return Ok(r);
                }
                Err(e) if e.is_retryable() && attempt < self.policy.max_attempts.max(1) => {
                    let cap = self
                        .policy
                        .base_delay
                        .saturating_mul(1 << (attempt - 1).min(20))
                        .min(self.policy.max_delay);
                    let wait = match e.retry_after_s() {
                        Some(s) => Duration::from_secs(s).min(self.policy.max_delay),
                        None => {
                            let ms = cap.as_millis() as u64;
                            let r =
                                self.rng.lock().map(|mut g| g.random_range(0..=ms)).unwrap_or(ms);
                            Duration::from_millis(r)
                        }
                    };
                    self.clock.sleep(wait);
                }
                Err(e) => return Err(e),
            }
        }
    }
}

#[derive(Debug, Default)]
struct BreakerState {
    failures: u32,
    opened_at: Option<Duration>,
}

/// Stops sending after repeated failures.
pub struct CircuitBreaker<B> {
    inner: B,
    threshold: u32,
    cooldown: Duration,
    clock: Arc<dyn Clock>,
    state: Mutex<BreakerState>,
}

impl<B> CircuitBreaker<B> {
    /// Opens after `threshold` consecutive failures, tries again after `cooldown`.
    pub fn new(inner: B, threshold: u32, cooldown: Duration, clock: Arc<dyn Clock>) -> Self {
        Self {
            inner,
            threshold: threshold.max(1),
            cooldown,
            clock,
            state: Mutex::new(BreakerState::default()),
        }
    }
}

impl<B: ChatBackend> ChatBackend for CircuitBreaker<B> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        {
            let st = self
                .state
                .lock()
                .map_err(|_| BackendError::Other("breaker state poisoned".into()))?;
            if let Some(at) = st.opened_at {
                let now = self.clock.now();
                if now < at + self.cooldown {
                    return Err(BackendError::CircuitOpen {
                        failures: st.failures,
                        retry_in_ms: (at + self.cooldown - now).as_millis() as u64,
                    });
                }
            }
        }
        let result = self.inner.complete(request);
        let mut st =
            self.state.lock().map_err(|_| BackendError::Other("breaker state poisoned".into()))?;
        match &result {
            Ok(_) => {
                st.failures = 0;
                st.opened_at = None;
            }
            Err(_) => {
                st.failures += 1;
                if st.failures >= self.threshold {
                    st.opened_at = Some(self.clock.now());
                }
            }
        }
        result
    }
}

/// An episode's budget for reasoner calls.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Budget {
    /// Most requests (None: unlimited).
    pub max_calls: Option<u32>,
    /// Most tokens.
    pub max_tokens: Option<u64>,
    /// Most time spent in the backend.
    pub max_time: Option<Duration>,
}

#[derive(Debug, Default)]
struct Used {
    calls: u32,
    tokens: u64,
    time: Duration,
}

/// Refuses requests once the budget is spent.
pub struct Budgeted<B> {
    inner: B,
    budget: Budget,
    clock: Arc<dyn Clock>,
    used: Mutex<Used>,
}

impl<B> Budgeted<B> {
    /// Wraps `inner` with `budget`.
    pub fn new(inner: B, budget: Budget, clock: Arc<dyn Clock>) -> Self {
        Self { inner, budget, clock, used: Mutex::new(Used::default()) }
    }
}

impl<B: ChatBackend> ChatBackend for Budgeted<B> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn complete(&self, request: &ChatRequest) -> Result<ChatResponse, BackendError> {
        {
            let u = self
                .used
                .lock()
                .map_err(|_| BackendError::Other("budget state poisoned".into()))?;
            if self.budget.max_calls.is_some_and(|m| u.calls >= m) {
                return Err(BackendError::Budget(format!("{} calls used", u.calls)));
            }
            if self.budget.max_tokens.is_some_and(|m| u.tokens >= m) {
                return Err(BackendError::Budget(format!("{} tokens used", u.tokens)));
            }
            if self.budget.max_time.is_some_and(|m| u.time >= m) {
                return Err(BackendError::Budget(format!("{} ms used", u.time.as_millis())));
            }
        }
        let t0 = self.clock.now();
        let result = self.inner.complete(request);
        let dt = self.clock.now().saturating_sub(t0);
        let mut u =
            self.used.lock().map_err(|_| BackendError::Other("budget state poisoned".into()))?;
        u.calls += 1;
        u.time += dt;
        if let Ok(r) = &result {
            u.tokens += r.tokens;
        }
        result
    }
}

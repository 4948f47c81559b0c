//! The reasoner trait and the language-model pipeline (paper Fig. 3, left: clean, reason,
//! correct, with feedback).
//!
//! [`Reasoner`] has two required methods, `name` and `decide`; the five queries are default
//! methods that clean their input into a [`Prepared`] query and call `decide`. A reasoner that
//! computes answers itself (the fallback [`OrderReasoner`], the embedded reasoner) implements
//! `decide` directly; [`LlmReasoner`] implements it over any [`ChatBackend`]: render the prompt,
//! send it with the answer's schema, correct the answer, and on a bad answer re-ask with feedback
//! naming the error, at most [`LlmReasoner::max_reasks`] times. [`Fallback`] hands a query that
//! the first reasoner cannot answer to a second one and records why.

use godhs_scene::Feature;

use crate::chat::{BackendError, ChatBackend, ChatRequest, Finish, Message};
use crate::clean::{self, Prepared};
use crate::correct::{correct, AnswerError};
use crate::decision::{Correction, Decision, Provenance};
use crate::prompt;
use crate::query::QueryKind;

/// Why no decision could be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReasonError {
    /// The query has no allowed answers (nothing to rank or choose).
    #[error("{kind:?} has no candidates to choose from")]
    NoCandidates {
        /// The query.
        kind: QueryKind,
    },
    /// The backend gave no answer.
    #[error("backend failed: {0}")]
    Backend(#[from] BackendError),
    /// Every answer was invalid, re-asks included.
    #[error("no valid answer after {reasks} re-asks: {last}")]
    InvalidAnswer {
        /// Re-asks made.
        reasks: u32,
        /// The last answer's problem.
        last: String,
    },
}

/// Answers the five GODHS queries with validated decisions.
pub trait Reasoner: Send + Sync {
    /// Name for provenance and messages.
    fn name(&self) -> &str;

    /// Answers a cleaned query.
    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError>;

    /// InferRoom (eq. 1): the room type, among `room_types`, of a room where `objects` were seen.
    fn infer_room(&self, objects: &[&str], room_types: &[&str]) -> Result<Decision, ReasonError> {
        self.decide(&clean::prepare_infer_room(objects, room_types))
    }

    /// SortRooms (eq. 2): `(room id, room type)` pairs ranked for `target`.
    fn sort_rooms(
        &self,
        target: &str,
        rooms: &[(String, String)],
    ) -> Result<Decision, ReasonError> {
        self.decide(&clean::prepare_sort_rooms(target, rooms))
    }

    /// ClassifyCarrier: which `(track, label)` objects in a room of `room_type` can hold `target`.
    fn classify_carrier(
        &self,
        target: &str,
        room_type: &str,
        objects: &[(String, String)],
    ) -> Result<Decision, ReasonError> {
        self.decide(&clean::prepare_classify_carrier(target, room_type, objects))
    }

    /// SortCarriers (eq. 3): `(track, label)` carriers ranked for `target`.
    fn sort_carriers(
        &self,
        target: &str,
        room_type: &str,
        carriers: &[(String, String)],
    ) -> Result<Decision, ReasonError> {
        self.decide(&clean::prepare_sort_carriers(target, room_type, carriers))
    }

    /// ReasonFeatures: which of `features` of a carrier labelled `carrier` to inspect for `target`.
    fn reason_features(
        &self,
        target: &str,
        carrier: &str,
        features: &[Feature],
    ) -> Result<Decision, ReasonError> {
        self.decide(&clean::prepare_reason_features(target, carrier, features))
    }

    /// ParseRequest: which of `readings` (the embedded reading's targets, [`crate::read_request`])
    /// the request in words `request` means.
    fn parse_request(
        &self,
        request: &str,
        readings: &[crate::Target],
    ) -> Result<Decision, ReasonError> {
        self.decide(&clean::prepare_parse_request(request, readings))
    }

    /// VerifyFind: whether a detection labelled `seen` is the target `target` (its concept):
    /// `yes` or `no` first.
    fn verify_find(&self, target: &str, seen: &str) -> Result<Decision, ReasonError> {
        self.decide(&clean::prepare_verify_find(target, seen))
    }

    /// VerifyFind for a search's own target ([`clean::prepare_verify_target`]: its labels go
    /// with the query; the prompt names its concept).
    fn verify_target(&self, target: &crate::Target, seen: &str) -> Result<Decision, ReasonError> {
        self.decide(&clean::prepare_verify_target(target, seen))
    }
}

impl<T: Reasoner + ?Sized> Reasoner for Box<T> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        (**self).decide(prepared)
    }
}

impl<T: Reasoner + ?Sized> Reasoner for std::sync::Arc<T> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        (**self).decide(prepared)
    }
}

fn cleaning_correction(prepared: &Prepared) -> Vec<Correction> {
    if prepared.cleaning.dropped.is_empty() {
        Vec::new()
    } else {
        vec![Correction::Cleaned { dropped: prepared.cleaning.dropped.clone() }]
    }
}

/// The uninformed reasoner: keeps the input order, selects every candidate. It is the last
/// fallback, so that a search always goes on; its decisions are flagged `uninformed`.
#[derive(Debug, Clone, Copy, Default)]
pub struct OrderReasoner;

impl Reasoner for OrderReasoner {
    fn name(&self) -> &str {
        "order"
    }

    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        if prepared.query.candidates.is_empty() {
            return Err(ReasonError::NoCandidates { kind: prepared.query.kind });
        }
        let ids: Vec<String> = prepared.query.ids().into_iter().map(str::to_owned).collect();
        let mut prov = Provenance::local("order");
        prov.uninformed = true;
        prov.corrections = cleaning_correction(prepared);
        Ok(Decision::from_ids(prepared, &ids, None, prov))
    }
}

/// The language-model pipeline over a chat backend.
#[derive(Debug, Clone)]
pub struct LlmReasoner<B> {
    backend: B,
    model: String,
    /// Re-asks after a bad answer (default 2).
    pub max_reasks: u32,
    /// Sampling seed sent with every request.
    pub seed: u64,
    /// Most tokens per answer.
    pub max_tokens: u32,
}

impl<B: ChatBackend> LlmReasoner<B> {
    /// A pipeline asking `model` through `backend`.
    pub fn new(backend: B, model: &str) -> Self {
        Self { backend, model: model.to_owned(), max_reasks: 2, seed: 0, max_tokens: 512 }
    }

    /// The backend.
    pub fn backend(&self) -> &B {
        &self.backend
    }

    /// The request for a conversation about `prepared`.
    pub fn request(&self, prepared: &Prepared, messages: Vec<Message>) -> ChatRequest {
        ChatRequest {
            model: self.model.clone(),
            template: prompt::template_version(prepared.query.kind).to_owned(),
            messages,
            schema: prepared.query.answer_schema(),
            temperature: 0.0,
            seed: self.seed,
            max_tokens: self.max_tokens,
        }
    }
}

impl<B: ChatBackend> Reasoner for LlmReasoner<B> {
    fn name(&self) -> &str {
        self.backend.name()
    }

    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        if prepared.query.candidates.is_empty() {
            return Err(ReasonError::NoCandidates { kind: prepared.query.kind });
        }
        let mut messages = vec![
            Message::new("system", prompt::SYSTEM_PROMPT),
            Message::new("user", prompt::render_prompt(&prepared.query)),
        ];
        let mut corrections = cleaning_correction(prepared);
        let (mut reasks, mut requests, mut tokens, mut cache_hit) = (0u32, 0u32, 0u64, false);
        loop {
            let request = self.request(prepared, messages.clone());
            let response = self.backend.complete(&request)?;
            requests += if response.cache_hit { 0 } else { response.attempts.max(1) };
            cache_hit |= response.cache_hit;
            tokens += response.tokens;
            let outcome = match &response.finish {
                Finish::Length => Err(AnswerError::Truncated),
                Finish::Refusal(r) => Err(AnswerError::Refused(r.chars().take(200).collect())),
                Finish::Stop => correct(&prepared.query, &response.text),
            };
            match outcome {
                Ok(c) => {
                    corrections.extend(c.corrections);
                    let prov = Provenance {
                        backend: self.backend.name().to_owned(),
                        model: self.model.clone(),
                        template: request.template.clone(),
                        cache_hit,
                        reasks,
                        fallback: None,
                        corrections,
                        requests,
                        tokens,
                        uninformed: false,
                    };
                    return Ok(Decision::from_ids(prepared, &c.ids, c.scores, prov));
                }
                Err(e) if reasks < self.max_reasks => {
                    reasks += 1;
                    corrections.push(Correction::Reasked { error: e.to_string() });
                    let said: String = response.text.chars().take(2000).collect();
                    messages.push(Message::new("assistant", said));
                    messages.push(Message::new(
                        "user",
                        prompt::feedback_prompt(&e.to_string(), &prepared.query),
                    ));
                }
                Err(e) => return Err(ReasonError::InvalidAnswer { reasks, last: e.to_string() }),
            }
        }
    }
}

/// Asks `primary`, and `secondary` when the primary cannot answer (a query without candidates is
/// not retried: no reasoner can answer it).
#[derive(Debug, Clone)]
pub struct Fallback<A, B> {
    primary: A,
    secondary: B,
}

impl<A, B> Fallback<A, B> {
    /// A fallback chain.
    pub fn new(primary: A, secondary: B) -> Self {
        Self { primary, secondary }
    }
}

impl<A: Reasoner, B: Reasoner> Reasoner for Fallback<A, B> {
    fn name(&self) -> &str {
        self.primary.name()
    }

    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        match self.primary.decide(prepared) {
            Ok(d) => Ok(d),
            Err(e @ ReasonError::NoCandidates { .. }) => Err(e),
            Err(e) => {
                let d = self.secondary.decide(prepared)?;
                Ok(d.with_fallback(format!("{}: {e}", self.primary.name())))
            }
        }
    }
}

//! The only thing that leaves the reasoner layer: a validated [`Decision`].
//!
//! A decision can only be built inside this crate, by the validator ([`crate::correct`]) or by a
//! reasoner of this crate that computes its answer itself (the fallback, the embedded reasoner);
//! every id in it is one of the query's allowed ids, each at most once, in the caller's keys.

use serde::Serialize;

use crate::clean::Prepared;
use crate::query::QueryKind;

/// One correction the pipeline made to an answer (or a step it took).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "step", rename_all = "snake_case")]
pub enum Correction {
    /// A markdown code fence around the JSON was removed.
    StrippedFence,
    /// An id that is not allowed was dropped.
    DroppedOutOfSet {
        /// The id as the model wrote it (cut to 40 characters).
        id: String,
    },
    /// An id given twice: the later one was dropped.
    DroppedDuplicate {
        /// The id.
        id: String,
    },
    /// A near miss mapped through the explicit synonym table.
    MappedSynonym {
        /// As written.
        from: String,
        /// The allowed id it stands for.
        to: String,
    },
    /// Allowed ids missing from a total order, appended in input order.
    Completed {
        /// The ids appended.
        ids: Vec<String>,
    },
    /// The question was asked again with feedback naming the error.
    Reasked {
        /// The error that caused it.
        error: String,
    },
    /// Input removed while cleaning.
    Cleaned {
        /// What was removed.
        dropped: Vec<String>,
    },
}

/// Where a decision came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    /// Backend that produced it (`embedded`, `ollama`, `openai`, `order`, `scripted`, ...).
    pub backend: String,
    /// Model name, when there is one.
    pub model: String,
    /// Prompt template and version (for example `sort-rooms/v1`), when one was used.
    pub template: String,
    /// Whether the answer came from recorded answers.
    pub cache_hit: bool,
    /// How many times the question was asked again after a bad answer.
    pub reasks: u32,
    /// Why the fallback reasoner answered instead, if it did.
    pub fallback: Option<String>,
    /// What was corrected, in order.
    pub corrections: Vec<Correction>,
    /// Requests sent to a server (retries included).
    pub requests: u32,
    /// Tokens the model read and wrote, where reported.
    pub tokens: u64,
    /// Whether the reasoner knew nothing about the labels (an uninformed answer).
    pub uninformed: bool,
}

impl Provenance {
    /// A provenance for a reasoner that answers by itself.
    pub fn local(backend: &str) -> Self {
        Self {
            backend: backend.to_owned(),
            model: String::new(),
            template: String::new(),
            cache_hit: false,
            reasks: 0,
            fallback: None,
            corrections: Vec::new(),
            requests: 0,
            tokens: 0,
            uninformed: false,
        }
    }
}

/// A validated answer to one query.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decision {
    kind: QueryKind,
    order: Vec<String>,
    ids: Vec<String>,
    probabilities: Option<Vec<f64>>,
    provenance: Provenance,
}

impl Decision {
    /// Builds a decision from allowed ids (crate-private: only validators build decisions).
    /// Ids that are not allowed or repeated are ignored; probabilities, when given, must match
    /// the ids in length and are normalised to sum to one.
    pub(crate) fn from_ids(
        prepared: &Prepared,
        ids: &[String],
        probabilities: Option<Vec<f64>>,
        provenance: Provenance,
    ) -> Self {
        let mut kept: Vec<String> = Vec::new();
        let mut probs: Vec<f64> = Vec::new();
        for (k, id) in ids.iter().enumerate() {
            if prepared.query.allows(id) && !kept.contains(id) {
                kept.push(id.clone());
                if let Some(p) = &probabilities {
                    probs.push(
                        p.get(k).copied().filter(|v| v.is_finite() && *v >= 0.0).unwrap_or(0.0),
                    );
                }
            }
        }
        let probabilities = probabilities.map(|_| {
            let s: f64 = probs.iter().sum();
            if s > 0.0 {
                probs.iter().map(|p| p / s).collect()
            } else {
                vec![1.0 / probs.len().max(1) as f64; probs.len()]
            }
        });
        let order = kept.iter().filter_map(|id| prepared.key_of(id).map(str::to_owned)).collect();
        Self { kind: prepared.query.kind, order, ids: kept, probabilities, provenance }
    }

    /// The same decision, marked as made by a fallback for `reason`.
    pub(crate) fn with_fallback(mut self, reason: String) -> Self {
        self.provenance.fallback = Some(reason);
        self
    }

    /// Which question it answers.
    pub fn kind(&self) -> QueryKind {
        self.kind
    }

    /// The answer in the caller's keys (room ids, carrier tracks, room types, feature names),
    /// best first.
    pub fn order(&self) -> &[String] {
        &self.order
    }

    /// The answer in the query's ids.
    pub fn ids(&self) -> &[String] {
        &self.ids
    }

    /// Probabilities of the entries of [`Decision::order`], summing to one, where the reasoner
    /// gives them.
    pub fn probabilities(&self) -> Option<&[f64]> {
        self.probabilities.as_deref()
    }

    /// Where it came from.
    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }

    /// The first entry (for InferRoom: the room type).
    pub fn first(&self) -> Option<&str> {
        self.order.first().map(String::as_str)
    }
}

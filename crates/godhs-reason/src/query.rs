//! The five questions GODHS asks at the levels of its hierarchy (Algorithm 1; eqs. 1-3), each with
//! an explicit set of allowed answers.
//!
//! | query | asks | answer |
//! | --- | --- | --- |
//! | `InferRoom` | the type of a room from the objects seen in it (eq. 1) | an order over the room types, the first being the decision |
//! | `SortRooms` | the rooms by likelihood of holding the target (eq. 2) | an order over all room ids |
//! | `ClassifyCarrier` | which observed objects can hold the target | a subset of the object ids, most likely first |
//! | `SortCarriers` | the carriers by likelihood of holding the target (eq. 3) | an order over all carrier ids |
//! | `ReasonFeatures` | which regions of a carrier to inspect | an ordered subset of top, bottom, sides, inside |
//! | `ParseRequest` | which readings of a request in words are meant (Fig. 2: the intent) | a subset of the readings' ids |
//! | `VerifyFind` | whether what was seen is what was asked for (the loop's end) | `yes` or `no` first |
//!
//! Candidates are passed to a model as short ids (`r1`, `c3`, or the room-type and feature words
//! themselves), never as free text it could be steered by: see [`crate::clean`].

use serde::{Deserialize, Serialize};

/// Which of the five questions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum QueryKind {
    /// Room type from observed objects (eq. 1).
    InferRoom,
    /// Rooms by likelihood of the target (eq. 2).
    SortRooms,
    /// Which objects can hold the target.
    ClassifyCarrier,
    /// Carriers by likelihood of the target (eq. 3).
    SortCarriers,
    /// Regions of a carrier worth inspecting.
    ReasonFeatures,
    /// Which readings of a request are meant.
    ParseRequest,
    /// Whether a find is what was asked for.
    VerifyFind,
}

impl QueryKind {
    /// The five of the hierarchy, in its order.
    pub const ALL: [QueryKind; 5] = [
        QueryKind::InferRoom,
        QueryKind::SortRooms,
        QueryKind::ClassifyCarrier,
        QueryKind::SortCarriers,
        QueryKind::ReasonFeatures,
    ];

    /// The two queries about the request itself: reading it, and verifying a find.
    pub const REQUEST: [QueryKind; 2] = [QueryKind::ParseRequest, QueryKind::VerifyFind];

    /// The kebab-case name (`sort-rooms`), also the prompt template's name.
    pub fn as_str(self) -> &'static str {
        match self {
            QueryKind::InferRoom => "infer-room",
            QueryKind::SortRooms => "sort-rooms",
            QueryKind::ClassifyCarrier => "classify-carrier",
            QueryKind::SortCarriers => "sort-carriers",
            QueryKind::ReasonFeatures => "reason-features",
            QueryKind::ParseRequest => "parse-request",
            QueryKind::VerifyFind => "verify-find",
        }
    }

    /// Parses the kebab-case name.
    pub fn parse(s: &str) -> Option<QueryKind> {
        QueryKind::ALL.into_iter().chain(QueryKind::REQUEST).find(|k| k.as_str() == s)
    }

    /// Whether the answer must rank every candidate (a sort), or may select a subset.
    pub fn is_total_order(self) -> bool {
        matches!(
            self,
            QueryKind::InferRoom
                | QueryKind::SortRooms
                | QueryKind::SortCarriers
                | QueryKind::VerifyFind
        )
    }
}

/// One allowed answer: the id a model must use, and the readable label it stands for.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Candidate {
    /// The id (ASCII, short).
    pub id: String,
    /// What it is (a cleaned label, for example `fridge` or `kitchen`).
    pub label: String,
}

/// A question with its context and the allowed answers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Query {
    /// Which question.
    pub kind: QueryKind,
    /// The target's cleaned label (empty for InferRoom).
    pub target: String,
    /// Context: the objects seen (InferRoom), the room's type (ClassifyCarrier, SortCarriers),
    /// the carrier's label (ReasonFeatures), the label seen (VerifyFind). For ParseRequest the
    /// target is the request's words.
    pub context: Vec<String>,
    /// The allowed answers.
    pub candidates: Vec<Candidate>,
}

impl Query {
    /// Whether `id` is an allowed answer.
    pub fn allows(&self, id: &str) -> bool {
        self.candidates.iter().any(|c| c.id == id)
    }

    /// The allowed ids, in order.
    pub fn ids(&self) -> Vec<&str> {
        self.candidates.iter().map(|c| c.id.as_str()).collect()
    }

    /// The JSON Schema of the answer: `{"order": [ids]}` whose items are an enum of the
    /// allowed ids; total orders also bound the length.
    pub fn answer_schema(&self) -> serde_json::Value {
        let ids: Vec<&str> = self.ids();
        let mut array =
            serde_json::json!({"type": "array", "items": {"type": "string", "enum": ids}});
        if self.kind.is_total_order() {
            array["minItems"] = serde_json::json!(1);
        }
        array["maxItems"] = serde_json::json!(ids.len());
        serde_json::json!({
            "type": "object",
            "properties": {"order": array},
            "required": ["order"],
            "additionalProperties": false,
        })
    }
}

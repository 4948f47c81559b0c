//! Stage three of the pipeline (paper Fig. 3, left): correct the answer.
//!
//! Parsing is strict: the text must be one JSON object `{"order": [strings]}` (one surrounding
//! markdown code fence is removed, and recorded). Then, in order: ids are trimmed and lowercased;
//! an id not allowed is mapped through the explicit [`ANSWER_SYNONYMS`] table or dropped; repeated ids
//! are dropped; for total orders (InferRoom, SortRooms, SortCarriers) the allowed ids the answer
//! left out are appended in input order. Every step is recorded. What cannot be parsed, or leaves
//! no allowed id, is an [`AnswerError`] that names the problem; the pipeline re-asks with it.

use crate::decision::Correction;
use crate::query::Query;

/// Near misses mapped to allowed ids: `(as written, allowed id)`.
pub const ANSWER_SYNONYMS: &[(&str, &str)] = &[
    ("interior", "inside"),
    ("in", "inside"),
    ("inner", "inside"),
    ("surface", "top"),
    ("on top", "top"),
    ("upper", "top"),
    ("under", "bottom"),
    ("underneath", "bottom"),
    ("below", "bottom"),
    ("beneath", "bottom"),
    ("side", "sides"),
    ("livingroom", "living-room"),
    ("living room", "living-room"),
    ("living_room", "living-room"),
    ("bath room", "bathroom"),
    ("bed room", "bedroom"),
    ("dining room", "dining-room"),
    ("diningroom", "dining-room"),
];

/// Most nesting accepted in an answer.
pub const MAX_ANSWER_BYTES: usize = 64 * 1024;

/// Why an answer was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AnswerError {
    /// Not a JSON object of the expected shape.
    #[error("the answer is not a JSON object {{\"order\": [ids]}} ({0})")]
    NotJson(String),
    /// Generation stopped early.
    #[error("the answer was cut off (the model ran out of tokens)")]
    Truncated,
    /// The model refused.
    #[error("the model refused: {0}")]
    Refused(String),
    /// Nothing allowed was left.
    #[error("the answer names none of the allowed ids")]
    NoAllowedId,
}

/// The ids and what was corrected.
#[derive(Debug, Clone, PartialEq)]
pub struct Corrected {
    /// Allowed ids, in order.
    pub ids: Vec<String>,
    /// Probabilities given beside the ids (`{"order": [...], "scores": [...]}`), if any.
    pub scores: Option<Vec<f64>>,
    /// What was corrected.
    pub corrections: Vec<Correction>,
}

fn strip_fence(text: &str) -> Option<&str> {
    let t = text.trim();
    let rest = t.strip_prefix("```")?;
    let rest = rest.strip_prefix("json").unwrap_or(rest);
    let rest = rest.strip_suffix("```")?;
    Some(rest.trim())
}

/// Parses and corrects an answer for `query`.
pub fn correct(query: &Query, text: &str) -> Result<Corrected, AnswerError> {
    let mut corrections = Vec::new();
    if text.len() > MAX_ANSWER_BYTES {
        return Err(AnswerError::NotJson(format!(
            "{} bytes, more than {MAX_ANSWER_BYTES}",
            text.len()
        )));
    }
    let body = match strip_fence(text) {
        Some(inner) => {
            corrections.push(Correction::StrippedFence);
            inner
        }
        None => text.trim(),
    };
    let value: serde_json::Value = serde_json::from_str(body).map_err(|e| {
        let msg = e.to_string();
        AnswerError::NotJson(msg.split(" at line ").next().unwrap_or("invalid JSON").to_owned())
    })?;
    let obj = value
        .as_object()
        .ok_or_else(|| AnswerError::NotJson("the top level is not an object".into()))?;
    let order =
        obj.get("order").ok_or_else(|| AnswerError::NotJson("no \"order\" field".into()))?;
    let items =
        order.as_array().ok_or_else(|| AnswerError::NotJson("\"order\" is not an array".into()))?;
    let scores: Option<Vec<f64>> = obj
        .get("scores")
        .and_then(|s| s.as_array())
        .map(|a| a.iter().map(|v| v.as_f64().unwrap_or(0.0)).collect());
    let mut ids: Vec<String> = Vec::new();
    let mut kept_scores: Vec<f64> = Vec::new();
    for (k, item) in items.iter().enumerate() {
        let Some(s) = item.as_str() else {
            corrections.push(Correction::DroppedOutOfSet { id: cut(&item.to_string()) });
            continue;
        };
        let norm = s.trim().to_ascii_lowercase();
        let id = if query.allows(&norm) {
            norm
        } else if let Some((_, to)) =
            ANSWER_SYNONYMS.iter().find(|(from, to)| *from == norm && query.allows(to))
        {
            corrections.push(Correction::MappedSynonym { from: cut(s), to: (*to).to_owned() });
            (*to).to_owned()
        } else {
            corrections.push(Correction::DroppedOutOfSet { id: cut(s) });
            continue;
        };
        if ids.contains(&id) {
            corrections.push(Correction::DroppedDuplicate { id });
            continue;
        }
        ids.push(id);
        kept_scores.push(scores.as_ref().and_then(|v| v.get(k)).copied().unwrap_or(0.0));
    }
    if ids.is_empty()
        && !(query.candidates.is_empty() || (!query.kind.is_total_order() && items.is_empty()))
    {
        return Err(AnswerError::NoAllowedId);
    }
    if query.kind.is_total_order() {
        let missing: Vec<String> = query
            .ids()
            .into_iter()
            .filter(|id| !ids.iter().any(|x| x == id))
            .map(str::to_owned)
            .collect();
        if !missing.is_empty() {
            corrections.push(Correction::Completed { ids: missing.clone() });
            kept_scores.extend(std::iter::repeat_n(0.0, missing.len()));
            ids.extend(missing);
        }
    }
    let scores = scores.map(|_| kept_scores);
    Ok(Corrected { ids, scores, corrections })
}

fn cut(s: &str) -> String {
    s.chars().take(40).collect()
}

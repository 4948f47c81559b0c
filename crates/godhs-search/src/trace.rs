//! The search trace: every decision, move, view and detection as one JSON object per line.
//!
//! Events carry the simulated time `t_s` and nothing measured by a wall clock, so the same
//! scene, target, strategy, seed and reasoner answers give the same trace byte for byte.

use serde::{Deserialize, Serialize};

/// One reasoner decision as the trace records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecisionRecord {
    /// The query (`infer_room`, `sort_rooms`, ...).
    pub query: String,
    /// What it was about (the room, the carrier), if anything.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub about: String,
    /// The candidates, in the caller's keys.
    pub candidates: Vec<String>,
    /// The validated answer, best first.
    pub answer: Vec<String>,
    /// Probabilities of the answer's entries, where given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probabilities: Option<Vec<f64>>,
    /// Backend and model.
    pub backend: String,
    /// Prompt template and version, when one was used.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub template: String,
    /// Why a fallback answered, if one did (or why the search used its own order).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fallback: Option<String>,
    /// Corrections applied to the answer.
    pub corrections: usize,
    /// Re-asks after bad answers.
    pub reasks: u32,
    /// Whether this call re-evaluated an order after a failed look (Sec. III-A).
    pub reevaluation: bool,
}

/// A trace event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// The search begins.
    Start {
        /// Simulated time, seconds.
        t_s: f64,
        /// The target.
        target: String,
        /// The strategy.
        strategy: String,
        /// The reasoner.
        reasoner: String,
        /// The seed.
        seed: u64,
    },
    /// Exploration and mapping finished (Algorithm 1, lines 2-8); the search clock starts here.
    Explored {
        /// Simulated time, seconds (0: the search clock starts after exploration).
        t_s: f64,
        /// Seed of the simulator that explored (reproduces the map).
        seed: u64,
        /// Exploration time, seconds.
        time_s: f64,
        /// Share of the reachable free floor mapped.
        coverage: f64,
        /// Base path, metres.
        path_m: f64,
        /// Rooms segmented.
        rooms: usize,
        /// Carriers recognised.
        carriers: usize,
    },
    /// A reasoner decision.
    Decision {
        /// Simulated time, seconds.
        t_s: f64,
        /// The decision.
        #[serde(flatten)]
        record: DecisionRecord,
    },
    /// The robot moves to a room to search it.
    EnterRoom {
        /// Simulated time, seconds.
        t_s: f64,
        /// Segmented room id.
        room: String,
        /// Its inferred type.
        room_type: String,
    },
    /// A carrier was focus-scanned.
    Scan {
        /// Simulated time, seconds.
        t_s: f64,
        /// The carrier.
        carrier: String,
        /// Its label.
        label: String,
        /// Points in its cloud.
        points: usize,
    },
    /// A feature was planned.
    Plan {
        /// Simulated time, seconds.
        t_s: f64,
        /// The carrier.
        carrier: String,
        /// The feature.
        feature: String,
        /// Stops.
        stops: usize,
        /// Views.
        views: usize,
        /// Share of the feature's points the views cover.
        coverage: f64,
    },
    /// A feature could not be planned or executed.
    Skip {
        /// Simulated time, seconds.
        t_s: f64,
        /// The carrier.
        carrier: String,
        /// The feature (empty when the whole carrier was skipped).
        feature: String,
        /// Why.
        reason: String,
    },
    /// One camera view.
    View {
        /// Simulated time, seconds.
        t_s: f64,
        /// The carrier.
        carrier: String,
        /// The feature.
        feature: String,
        /// Camera position.
        camera: [f64; 3],
        /// The chassis pose of the view: x, y (metres), yaw (radians).
        base: [f64; 3],
        /// Objects detected.
        detections: usize,
        /// Whether the target was among them.
        target_seen: bool,
    },
    /// The target was detected.
    Found {
        /// Simulated time, seconds.
        t_s: f64,
        /// The label the detector gave.
        label: String,
        /// Where.
        position: [f64; 3],
        /// The carrier being searched.
        carrier: String,
        /// The feature being searched.
        feature: String,
        /// Which target of a request of several (absent for one target).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        target: Option<String>,
    },
    /// The reasoner was asked whether a candidate find is what was asked for (VerifyFind); a
    /// rejected find does not end the search.
    Verify {
        /// Simulated time, seconds.
        t_s: f64,
        /// The target's concept.
        target: String,
        /// The label the detector gave.
        label: String,
        /// Whether the reasoner confirmed it (its decision is the `decision` event before).
        accepted: bool,
    },
    /// A detection of the target was not seen again from a second view of the unit (a second
    /// pass over its views included): not a find, and the search goes on.
    Unconfirmed {
        /// Simulated time, seconds.
        t_s: f64,
        /// The target's concept.
        target: String,
        /// The label the detector gave.
        label: String,
        /// Where the single detection put it.
        position: [f64; 3],
        /// The carrier searched.
        carrier: String,
        /// The feature searched.
        feature: String,
    },
    /// A unit is looked at again: by the detector model, its looks so far were likely to miss.
    LookAgain {
        /// Simulated time, seconds.
        t_s: f64,
        /// The carrier.
        carrier: String,
        /// The feature.
        feature: String,
        /// The probability that every look so far missed a target standing there.
        miss: f64,
    },
    /// godhs-plus chose its next look: the numbers it used.
    Belief {
        /// Simulated time, seconds.
        t_s: f64,
        /// The carrier chosen.
        carrier: String,
        /// The feature chosen.
        feature: String,
        /// Its probability of holding the target (posterior).
        p: f64,
        /// Its miss probability.
        miss: f64,
        /// Its estimated cost from here, seconds.
        cost_s: f64,
        /// Its index, p (1 - miss) / cost.
        index: f64,
        /// Units still in play.
        units: usize,
        /// Sum of their probabilities (the rest: none of them).
        mass: f64,
        /// Whether the exact order (not the index alone) made the choice.
        exact: bool,
    },
    /// The strategy's own order is exhausted; the exhaustive pass begins.
    ExhaustivePass {
        /// Simulated time, seconds.
        t_s: f64,
        /// Carrier features left.
        units: usize,
    },
    /// The route the base drove during the search (exploration excluded), thinned to points
    /// at least 0.2 m apart.
    Route {
        /// Simulated time, seconds.
        t_s: f64,
        /// Positions, metres.
        points: Vec<[f64; 2]>,
    },
    /// The search ended.
    End {
        /// Simulated time, seconds.
        t_s: f64,
        /// The outcome.
        outcome: String,
    },
}

impl Event {
    /// The event's simulated time.
    pub fn t_s(&self) -> f64 {
        match self {
            Event::Start { t_s, .. }
            | Event::Explored { t_s, .. }
            | Event::Decision { t_s, .. }
            | Event::EnterRoom { t_s, .. }
            | Event::Scan { t_s, .. }
            | Event::Plan { t_s, .. }
            | Event::Skip { t_s, .. }
            | Event::View { t_s, .. }
            | Event::Found { t_s, .. }
            | Event::Verify { t_s, .. }
            | Event::Unconfirmed { t_s, .. }
            | Event::LookAgain { t_s, .. }
            | Event::ExhaustivePass { t_s, .. }
            | Event::Route { t_s, .. }
            | Event::Belief { t_s, .. }
            | Event::End { t_s, .. } => *t_s,
        }
    }
}

/// Rounds to micro-units so that traces stay short and stable.
pub fn r6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// The trace as JSON Lines.
pub fn to_jsonl(events: &[Event]) -> String {
    let mut out = String::new();
    for e in events {
        out.push_str(&serde_json::to_string(e).unwrap_or_else(|_| "{}".into()));
        out.push('\n');
    }
    out
}

/// A line of a trace that is not a trace event.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "line {line}: not a trace event ({message}); fix: pass a trace written by godhs search --trace"
)]
pub struct TraceError {
    /// The line, 1-based.
    pub line: usize,
    /// What the JSON reader said.
    pub message: String,
}

/// Reads a trace written by [`to_jsonl`]; the error names the line.
pub fn from_jsonl(text: &str) -> Result<Vec<Event>, TraceError> {
    let mut out = Vec::new();
    for (no, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let e: Event = serde_json::from_str(line)
            .map_err(|e| TraceError { line: no + 1, message: e.to_string() })?;
        out.push(e);
    }
    Ok(out)
}

//! The paper's metrics and the ones it should have had, per episode.
//!
//! With the scene's true rooms R, carriers C and search units U (every (carrier, feature) pair
//! the scene declares), and S_C the carriers and S_U the units searched up to and including the
//! one where the target was seen:
//!
//! - `R_c = |S_C| / |C|`, `R_i = |S_U| / |U|`, `R_r = |rooms of S_C| / |R|` (a room counts as
//!   searched once one of its carriers was); each is 1 when the target was never found (the
//!   paper's convention: the whole scene was searched to no avail);
//! - `OSR = w1 R_r + w2 R_c + w3 R_i` (eq. 8), weights 0.2, 0.3, 0.5 by default;
//! - `SPL = success * l / max(p, l)`, with `p` the base path of the search (exploration
//!   excluded) and `l` the shortest path from where the search began to the nearest floor cell
//!   within 1 m of an instance of the target (where the robot could see it);
//! - base and camera path lengths; simulated search time split into travel, arm, opening,
//!   looking, scanning and reasoning (calls times [`crate::SearchConfig::reasoning_s_per_call`]);
//!   reasoner calls (and how many were re-evaluations or answered by a fallback), tokens; wall
//!   time spent reasoning and planning; exploration reported apart from the search.
//!
//! Ground truth is read here, for evaluation only.

use serde::{Deserialize, Serialize};

use godhs_robot::distance_field;
use godhs_robot::Referee;
use godhs_scene::Pose2;

use crate::labels::matches;

/// How a search ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    /// The target was seen.
    Found {
        /// The detector's label.
        label: String,
        /// Where.
        position: [f64; 3],
        /// The carrier searched when it was seen.
        carrier: String,
        /// The feature searched when it was seen.
        feature: String,
    },
    /// The search ended on a find that is wrong: no instance of the target lies within
    /// [`crate::CONFIRM_RADIUS_M`] of the found position (beyond the item's own half size). Never
    /// a success.
    FalseFind {
        /// The detector's label.
        label: String,
        /// Where the detector put it.
        position: [f64; 3],
        /// The carrier searched when it was seen.
        carrier: String,
        /// The feature searched when it was seen.
        feature: String,
    },
    /// Everything was searched and the target was not seen, though it is in the scene.
    NotFound,
    /// The scene holds no instance of the target (known from the ground truth at the end).
    TargetAbsent,
    /// Every instance of the target lies where the base cannot come within 1 m of it.
    Unreachable,
    /// The robot faulted (its link lost, it stopped itself): the search ended there.
    RobotFault {
        /// What the robot's bridge said.
        reason: String,
    },
    /// A budget ran out.
    BudgetExhausted {
        /// Which.
        budget: String,
    },
}

impl Outcome {
    /// A short name.
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Found { .. } => "found",
            Outcome::FalseFind { .. } => "false_find",
            Outcome::NotFound => "not_found",
            Outcome::TargetAbsent => "target_absent",
            Outcome::Unreachable => "unreachable",
            Outcome::RobotFault { .. } => "robot_fault",
            Outcome::BudgetExhausted { .. } => "budget_exhausted",
        }
    }
}

/// Simulated search time by activity, seconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeSplit {
    /// Everything (the sum of the rest).
    pub total_s: f64,
    /// Driving the base.
    pub travel_s: f64,
    /// Moving the arm.
    pub arm_s: f64,
    /// Opening and closing carriers.
    pub opening_s: f64,
    /// Capturing views.
    pub looking_s: f64,
    /// Focused scans.
    pub scanning_s: f64,
    /// Reasoner calls.
    pub reasoning_s: f64,
}

/// Every metric of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Whether the target was found.
    pub success: bool,
    /// Room search rate.
    pub r_r: f64,
    /// Carrier search rate.
    pub r_c: f64,
    /// Item (search unit) search rate.
    pub r_i: f64,
    /// Overall search rate (eq. 8).
    pub osr: f64,
    /// Success weighted by path length.
    pub spl: f64,
    /// The shortest path the SPL uses, metres (absent when no instance is reachable).
    pub shortest_m: Option<f64>,
    /// Rooms searched and in the scene.
    pub rooms: [usize; 2],
    /// Carriers searched and in the scene.
    pub carriers: [usize; 2],
    /// Units searched and in the scene.
    pub units: [usize; 2],
    /// Base path of the search, metres.
    pub base_path_m: f64,
    /// Camera path between views, metres.
    pub ee_path_m: f64,
    /// Camera views taken.
    pub views: usize,
    /// Simulated search time.
    pub time: TimeSplit,
    /// Exploration time, seconds.
    pub exploration_time_s: f64,
    /// Exploration path, metres.
    pub exploration_path_m: f64,
    /// Share of the reachable free floor exploration mapped.
    pub exploration_coverage: f64,
    /// Reasoner calls.
    pub reasoner_calls: usize,
    /// Of which re-evaluations after a failed look.
    pub reevaluation_calls: usize,
    /// Decisions a fallback made (a failed call or a fallback reasoner).
    pub fallbacks: usize,
    /// Tokens reported by model servers.
    pub tokens: u64,
    /// Wall time in reasoner calls, milliseconds (not part of the trace).
    pub wall_reasoning_ms: f64,
    /// Wall time planning, milliseconds (not part of the trace). The five phases below split it;
    /// a plan that fails before its last phase counts the time it took in this total only.
    pub wall_planning_ms: f64,
    /// Of planning: the features' surface points from the scans, milliseconds.
    #[serde(default)]
    pub wall_plan_features_ms: f64,
    /// Of planning: the navigation window, chassis and camera candidates, milliseconds.
    #[serde(default)]
    pub wall_plan_candidates_ms: f64,
    /// Of planning: set cover with IK and collision checks, milliseconds.
    #[serde(default)]
    pub wall_plan_ik_ms: f64,
    /// Of planning: ordering stops and views, with their navigation distances, milliseconds.
    #[serde(default)]
    pub wall_plan_ordering_ms: f64,
    /// Of planning: looking plans up in the house's memo and storing them, milliseconds (a plan
    /// answered from the memo spends only this).
    #[serde(default)]
    pub wall_plan_memo_ms: f64,
    /// Wall time segmenting rooms and building the sensed world at the start, milliseconds.
    #[serde(default)]
    pub wall_segmentation_ms: f64,
    /// Wall time executing views on the robot (driving, arm, looking: the simulator's own
    /// work, and the checks of every arm motion), milliseconds.
    #[serde(default)]
    pub wall_looking_ms: f64,
    /// Wall time of the whole search, milliseconds (the phases above, reasoning, and the
    /// search's own bookkeeping).
    #[serde(default)]
    pub wall_search_ms: f64,
    /// Views taken only to see a detection of the target again (second passes over a unit's
    /// views; part of `views`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub confirm_views: usize,
    /// Looks at units already searched (looking again; their views are part of `views`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub relooks: usize,
    /// Finds that were wrong (of the goals a request has; 0 or 1 for one target).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub false_finds: usize,
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

/// Shortest path from `start` to the nearest navigable cell within 1 m of an instance of
/// `target` (ground truth; `None` when no instance can be approached that close).
pub fn shortest_to_target(referee: &Referee, start: Pose2, target: &str) -> Option<f64> {
    shortest_in_field(referee, &field_from(referee, start)?, target)
}

/// Navigation distances on the true floor plan from `start` to every cell (`None` when the
/// start is off the grid). One field serves [`shortest_in_field`] for any number of targets.
pub fn field_from(referee: &Referee, start: Pose2) -> Option<Vec<f64>> {
    let map = &referee.truth;
    let g = &map.geometry;
    let s = g.index(g.cell_of(start.position()))?;
    let mut passable = map.navigable.clone();
    passable[s] = true;
    Some(distance_field(g, &passable, &[s]))
}

/// [`shortest_to_target`] on a field made by [`field_from`].
pub fn shortest_in_field(referee: &Referee, field: &[f64], target: &str) -> Option<f64> {
    shortest_in_field_by(referee, field, &|label| matches(target, label))
}

/// [`shortest_in_field`] to the nearest item whose label `is_target` accepts.
pub fn shortest_in_field_by(
    referee: &Referee,
    field: &[f64],
    is_target: &dyn Fn(&str) -> bool,
) -> Option<f64> {
    let g = &referee.truth.geometry;
    let mut best: Option<f64> = None;
    for item in referee.scene.ground_truth().items.iter().filter(|i| is_target(&i.label)) {
        let c = g.cell_of(godhs_scene::Point2::new(item.position.x, item.position.y));
        let r = (1.0 / g.resolution_m).ceil() as i32;
        for j in c.1 - r..=c.1 + r {
            for i in c.0 - r..=c.0 + r {
                let Some(k) = g.index((i, j)) else { continue };
                let p = g.center((i, j));
                if p.distance(godhs_scene::Point2::new(item.position.x, item.position.y)) > 1.0 {
                    continue;
                }
                if field[k].is_finite() && best.is_none_or(|b| field[k] < b) {
                    best = Some(field[k]);
                }
            }
        }
    }
    best
}

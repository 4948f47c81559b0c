//! Search settings: the strategy, budgets, metric weights and the room-type vocabulary.

use godhs_plan::PlanConfig;
use serde::{Deserialize, Serialize};

/// Which search runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Strategy {
    /// Algorithm 1: rooms, carriers and features ordered by the reasoner, dynamically updated.
    Godhs,
    /// The paper's full coverage search: rooms nearest first, carriers nearest first, every
    /// feature of every carrier.
    Coverage,
    /// The paper's random walk: a seeded uniformly random order at every level.
    Random,
    /// Knows where the target is: goes straight there (the lower bound).
    Oracle,
    /// One reasoner call ranks every carrier of the house at once (no room level).
    Flat,
    /// Beyond the paper: the next look maximises detection probability per second under a
    /// posterior updated after every failed look (module `plus`).
    #[serde(rename = "godhs-plus")]
    GodhsPlus,
}

impl Strategy {
    /// Every strategy, in the order tables list them.
    pub const ALL: [Strategy; 6] = [
        Strategy::Godhs,
        Strategy::Coverage,
        Strategy::Random,
        Strategy::Oracle,
        Strategy::Flat,
        Strategy::GodhsPlus,
    ];

    /// The name used on the command line and in traces.
    pub fn as_str(self) -> &'static str {
        match self {
            Strategy::Godhs => "godhs",
            Strategy::Coverage => "coverage",
            Strategy::Random => "random",
            Strategy::Oracle => "oracle",
            Strategy::Flat => "flat",
            Strategy::GodhsPlus => "godhs-plus",
        }
    }

    /// Parses a name; the error lists the choices.
    pub fn parse(s: &str) -> Result<Self, UnknownStrategy> {
        Self::ALL
            .into_iter()
            .find(|k| k.as_str() == s.trim())
            .ok_or_else(|| UnknownStrategy(s.to_owned()))
    }
}

/// A strategy name that is none of ours.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown strategy {0:?}; choose one of godhs, coverage, random, oracle, flat, godhs-plus")]
pub struct UnknownStrategy(pub String);

/// Household room types InferRoom chooses among by default (common sense, not read from any
/// benchmark house).
pub const DEFAULT_ROOM_TYPES: [&str; 10] = [
    "kitchen",
    "living room",
    "dining room",
    "bedroom",
    "bathroom",
    "study",
    "corridor",
    "utility room",
    "garage",
    "childs room",
];

/// Search settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchConfig {
    /// The strategy.
    pub strategy: Strategy,
    /// Seed of the simulator and of the Random strategy.
    pub seed: u64,
    /// Re-evaluate the remaining order after each searched carrier and room (Sec. III-A).
    pub dynamic: bool,
    /// With `dynamic`, GODHS searches the carriers ClassifyCarrier left out of a room before
    /// leaving it while one is likelier than the next room's likeliest carrier (ours, beyond the
    /// paper; see `Engine::search_leftovers`).
    pub leftovers: bool,
    /// Search every remaining carrier feature, nearest first, once the strategy's own order is
    /// exhausted (so that a present, reachable target is always found in the end).
    pub exhaustive_fallback: bool,
    /// OSR weights for rooms, carriers and items (eq. 8).
    pub weights: [f64; 3],
    /// Budget of simulated search time (exploration excluded), seconds.
    pub max_time_s: f64,
    /// Budget of reasoner calls.
    pub max_reasoner_calls: usize,
    /// A wall-clock limit on the search, seconds (none by default). The one budget read from a
    /// clock: a run that reaches it is not reproducible, so benchmarks report it as a timed-out
    /// episode rather than a result.
    pub max_wall_s: Option<f64>,
    /// Share of a unit the planned views are taken to leave out: the probability that a look at
    /// the unit holding the target misses it with a perfect detector (godhs-plus's model; the
    /// detector's own misses come from [`godhs_robot::RobotSpec::detector`] on top). 0.05 tuned
    /// on ProcTHOR train by godhs-plus's OSR (0.2 before: 30.3% -> 29.4%).
    pub miss_probability: f64,
    /// Simulated time charged per reasoner call, seconds (0 by default: a robot's clock counts
    /// the real latency; the simulated commands charge [`CHARGED_REASONING_S`]).
    pub reasoning_s_per_call: f64,
    /// Room types InferRoom chooses among.
    pub room_types: Vec<String>,
    /// The planner's settings.
    pub plan: PlanConfig,
    /// Whether the referee holds the scene's ground truth (true: a simulated or annotated
    /// house). A robot's search without one (its referee only what the robot sensed) never ends
    /// `target_absent` or `unreachable`, which only the truth can tell: a search that does not
    /// find the target ends `not_found`.
    #[serde(skip_serializing_if = "is_true")]
    pub ground_truth: bool,
    /// Ask the reasoner to verify each candidate find (VerifyFind) before it ends the search; a
    /// rejected find does not. On for requests in words (`godhs search --request`), off for the
    /// exact-label `--target`, whose matches are exact.
    pub verify_finds: bool,
    /// What godhs-plus's index divides detection probability by (`--objective`).
    #[serde(skip_serializing_if = "Objective::is_time")]
    pub objective: Objective,
    /// Whether a detection of the target must be seen again from a second view before it is a
    /// find (see [`Confirm`]).
    #[serde(skip_serializing_if = "Confirm::is_auto")]
    pub confirm_finds: Confirm,
    /// Which view a look takes to confirm a detection none of its views saw again (see
    /// [`ConfirmView`]).
    #[serde(skip_serializing_if = "ConfirmView::is_again")]
    pub confirm_view: ConfirmView,
}

/// What godhs-plus minimises in expectation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Search time: each look costs its estimated seconds (drive, scan, views, opening).
    #[default]
    Time,
    /// The OSR: each look costs what it adds to eq. 8 (its unit's weight, and its carrier's and
    /// room's when they were not searched yet).
    Units,
}

impl Objective {
    /// Parses `time` or `units`; the error says the choices.
    pub fn parse(s: &str) -> Result<Objective, String> {
        match s.trim() {
            "time" => Ok(Objective::Time),
            "units" => Ok(Objective::Units),
            other => Err(format!("`{other}` is not an objective\n  fix: use time or units")),
        }
    }

    /// The name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Objective::Time => "time",
            Objective::Units => "units",
        }
    }

    fn is_time(&self) -> bool {
        *self == Objective::Time
    }
}

/// When a candidate find needs a second view.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Confirm {
    /// When the robot's detector model is not perfect ([`godhs_robot::RobotSpec::detector`]): a
    /// perfect detector reports nothing that is not there.
    #[default]
    Auto,
    /// Always.
    Always,
    /// Never: the first detection is the find.
    Never,
}

impl Confirm {
    fn is_auto(&self) -> bool {
        *self == Confirm::Auto
    }
}

/// The view that confirms a detection a look's views did not see again (`--confirm-view`).
///
/// `again` is the default: on the train houses (500 episodes, `godhs bench search --strategies
/// godhs,godhs-plus --noise realistic,harsh`, with and without `--confirm-view aimed`) the aimed
/// view helped GODHS (under `harsh` success 84.8% -> 88.8%, no false find either way) but not
/// godhs-plus (under `realistic` 96.6% -> 96.2%; under `harsh` false finds 0.4% -> 1.2%), whose
/// figures are the ones a robot is sent out with; docs/experiments/noise.md has the run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ConfirmView {
    /// The unit's planned views again (the arm moves away and back: a new image from the same
    /// poses).
    #[default]
    Again,
    /// One view aimed at the reported point from another pose ([`godhs_plan::Planner::aimed_view`]),
    /// for each goal with such a detection; the unit's views again where none can be planned.
    Aimed,
}

impl ConfirmView {
    fn is_again(&self) -> bool {
        *self == ConfirmView::Again
    }

    /// Parses `again` or `aimed`; the error says the choices.
    pub fn parse(s: &str) -> Result<ConfirmView, String> {
        match s.trim() {
            "again" => Ok(ConfirmView::Again),
            "aimed" => Ok(ConfirmView::Aimed),
            other => Err(format!("`{other}` is not a confirming view\n  fix: use again or aimed")),
        }
    }

    /// The name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            ConfirmView::Again => "again",
            ConfirmView::Aimed => "aimed",
        }
    }
}

fn is_true(v: &bool) -> bool {
    *v
}

/// Simulated seconds a simulated search charges per reasoner call unless told otherwise
/// (`--reasoning-s`, `reasoning_s` in `godhs.toml`): the latency of a model of the paper's class,
/// a 7B model served by Ollama on one consumer GPU. The paper gives no figure; this is our
/// estimate, not a measurement: a GODHS query is a prompt of a few hundred tokens (prefill at 4
/// bits, some 1000 to 4000 tokens/s on such a card: 0.1 to 0.5 s) and a JSON ranking of 30 to
/// 120 tokens (decoding, some 50 to 120 tokens/s: 0.3 to 2.4 s), plus the server's overhead. 2 s
/// sits in the upper half of that range, so that a strategy that asks more is not flattered;
/// not fitted to any result. The library's [`SearchConfig::default`] charges 0: on a robot the
/// clock already counts the model's real latency.
pub const CHARGED_REASONING_S: f64 = 2.0;

impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            strategy: Strategy::Godhs,
            seed: 0,
            dynamic: true,
            leftovers: true,
            exhaustive_fallback: true,
            weights: [0.2, 0.3, 0.5],
            max_time_s: 7200.0,
            max_reasoner_calls: 500,
            max_wall_s: None,
            reasoning_s_per_call: 0.0,
            miss_probability: 0.05,
            room_types: DEFAULT_ROOM_TYPES.iter().map(|s| (*s).to_owned()).collect(),
            plan: PlanConfig::default(),
            ground_truth: true,
            verify_finds: false,
            objective: Objective::Time,
            confirm_finds: Confirm::Auto,
            confirm_view: ConfirmView::Again,
        }
    }
}

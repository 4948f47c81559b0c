//! The episode protocol of the search benchmark: which houses, which targets, which start.
//!
//! For every house (a ProcTHOR JSONL line, or a native scene file), in file order:
//!
//! 1. The robot starts at the house's agent pose (the scene's `robot_start`; the ProcTHOR
//!    importer takes it from `metadata.agent`).
//! 2. *Eligible targets* are the item types of the house (labels compared in their canonical
//!    form, [`godhs_search::canonical`]) that are not fixtures ([`FIXTURES`]: sinks,
//!    pillows, televisions, lamps, house plants and the like, which sit where they are built in
//!    rather than where someone left them) and of which at least one instance can be approached
//!    within 1 m from the start on the true floor plan
//!    ([`godhs_search::shortest_to_target`]); a target no
//!    robot could ever see would only add 100% rows for every strategy alike.
//! 3. The eligible types are sorted, shuffled with ChaCha8 seeded from the run seed and the
//!    house's number, and the first `K` (default 5) are the house's targets (all of them when
//!    fewer are eligible). Finding any instance of the type ends the episode successfully.
//! 4. Every strategy runs every episode from the same explored map: the house is explored once
//!    (seed [`house_seed`]) and each search starts from a clone of it, with the episode's seed
//!    ([`Episode::seed`]) for the Random strategy.
//!
//! `--targets` chooses what an episode asks for ([`TargetsKind`]): one label (the above), a
//! *category* (for each eligible type, the smallest WordNet category above it with
//! [`CATEGORY_SIZE`] members, [`godhs_reason::categories_above`]; the house's distinct
//! categories sorted, shuffled the same way and the first `K` taken; any member found ends the
//! episode), or a *pair* (the shuffled eligible types taken two at a time, `K` pairs; the
//! episode ends when both are found, searched for in one run in [`godhs_search::order_goals`]'s
//! order). Every strategy runs the same episodes and stops the same way. The visibility bound
//! judges a category by its members (matched as the search matches) and a pair by both items.
//!
//! The chosen episodes are written to `targets.jsonl` ([`Episode`] per line); `godhs bench
//! search --episodes targets.jsonl` reruns exactly those.

use crate::error::BenchError;
use std::path::{Path, PathBuf};

use godhs_robot::Referee;
use godhs_scene::Pose2;
use godhs_scene::{import_house, AssetDatabase};
use godhs_scene::{load_scene, Scene};
use godhs_search::canonical;
use godhs_search::{field_from, shortest_in_field};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Item types that are fixtures, not things a person looks for (canonical forms, compared as
/// substrings of the canonical label: `sinkwithfaucet` contains `sink`): built in or fixed to
/// the building, or sitting where they are installed rather than where someone left them. The
/// one list: the search benchmark's targets and the reasoner evaluation's items both leave these
/// out. (The last three joined from the reasoner evaluation's former list; no ProcTHOR house of
/// either split has an item of those types, so the benchmark's episodes are unchanged.)
pub const FIXTURES: [&str; 17] = [
    "sink",
    "faucet",
    "pillow",
    "television",
    "lamp",
    "houseplant",
    "painting",
    "poster",
    "mirror",
    "curtain",
    "showerhead",
    "lightswitch",
    "stoveburner",
    "towelholder",
    "toiletpaperhanger",
    "window",
    "blind",
];

/// Whether an item label is a fixture.
pub fn is_fixture(label: &str) -> bool {
    let c = canonical(label);
    FIXTURES.iter().any(|f| c.contains(f))
}

/// Where a house comes from.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct HouseRef {
    /// The file: a ProcTHOR JSONL or a native scene.
    pub source: PathBuf,
    /// The house's line in a JSONL (0-based), 0 for a native scene.
    pub index: usize,
}

impl HouseRef {
    /// Whether the source is a ProcTHOR JSONL.
    pub fn is_jsonl(&self) -> bool {
        self.source.extension().is_some_and(|e| e == "jsonl")
    }

    /// Loads and validates the house.
    pub fn load(&self, assets: Option<&AssetDatabase>) -> Result<Scene, BenchError> {
        if self.is_jsonl() {
            let db = assets.ok_or_else(|| BenchError::NeedsAssets { path: self.source.clone() })?;
            Ok(import_house(&self.source, self.index, db).map(|(s, _, _)| s)?)
        } else {
            Ok(load_scene(&self.source)?)
        }
    }

    /// A short name for messages.
    pub fn describe(&self) -> String {
        if self.is_jsonl() {
            format!("{} house {}", self.source.display(), self.index)
        } else {
            self.source.display().to_string()
        }
    }
}

/// One episode: a house, a target and a start (every strategy runs it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// Its number in the run (0-based, file order).
    pub episode: usize,
    /// The house's number in the run.
    pub house_no: usize,
    /// Seed of the simulator that explores the house (shared by the house's episodes).
    pub explore_seed: u64,
    /// The house.
    #[serde(flatten)]
    pub house: HouseRef,
    /// The scene's name.
    pub name: String,
    /// True rooms in the house.
    pub rooms: usize,
    /// The target type, as labelled in the scene (a category: its term; a pair: both labels
    /// joined by [`PAIR_SEPARATOR`]).
    pub target: String,
    /// What the episode asks for (absent: one label).
    #[serde(default, skip_serializing_if = "TargetsKind::is_label")]
    pub kind: TargetsKind,
    /// Seed of the Random strategy in this episode.
    pub seed: u64,
    /// Start pose: x, y (metres), yaw (radians).
    pub start: [f64; 3],
}

/// What an episode asks for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetsKind {
    /// One item type, by its label (the paper's protocol).
    #[default]
    Label,
    /// A WordNet category above an item type present ("fruit").
    Category,
    /// Two item types, both to be found.
    Pairs,
}

impl TargetsKind {
    /// Parses `label`, `category` or `pairs`.
    pub fn parse(s: &str) -> Option<TargetsKind> {
        match s {
            "label" => Some(TargetsKind::Label),
            "category" => Some(TargetsKind::Category),
            "pairs" => Some(TargetsKind::Pairs),
            _ => None,
        }
    }

    /// Whether it is the one-label default (left out of written records).
    pub fn is_label(&self) -> bool {
        *self == TargetsKind::Label
    }
}

/// The sizes of category a category episode may ask for (the category named by its synset's
/// name, [`godhs_reason::categories_above`]): at least 3 members (a category, not a
/// synonym) and at most 40 (something a person asks for: fruit has 24, tableware 29; not
/// "container" with 111). Ours, not fitted.
pub const CATEGORY_SIZE: std::ops::RangeInclusive<usize> = 3..=40;

/// The separator of a pair's two labels in [`Episode::target`].
pub const PAIR_SEPARATOR: &str = " | ";

impl Episode {
    /// The goals of the episode's search: the label, the category, or the pair's two labels.
    pub fn goals(&self) -> Vec<godhs_reason::Target> {
        match self.kind {
            TargetsKind::Label => vec![godhs_reason::Target::exact(&self.target)],
            TargetsKind::Category => vec![godhs_reason::category_target(&self.target)
                .unwrap_or_else(|| godhs_reason::Target::exact(&self.target))],
            TargetsKind::Pairs => {
                self.target.split(PAIR_SEPARATOR).map(godhs_reason::Target::exact).collect()
            }
        }
    }
}

/// The protocol's targets of `kind` for house number `house_no` (module docs).
pub fn pick_targets_of(
    kind: TargetsKind,
    referee: &Referee,
    start: Pose2,
    k: usize,
    seed: u64,
    house_no: usize,
) -> Vec<String> {
    let (mut eligible, mut rng) = (eligible_targets(referee, start), house_rng(seed, house_no));
    match kind {
        TargetsKind::Label => {
            eligible.shuffle(&mut rng);
            eligible.truncate(k);
            eligible
        }
        TargetsKind::Category => {
            let mut cats: Vec<String> = eligible
                .iter()
                .filter_map(|l| {
                    godhs_reason::categories_above(l)
                        .into_iter()
                        .find(|(_, n)| CATEGORY_SIZE.contains(n))
                        .map(|(c, _)| c)
                })
                .collect();
            cats.sort();
            cats.dedup();
            cats.shuffle(&mut rng);
            cats.truncate(k);
            cats
        }
        TargetsKind::Pairs => {
            eligible.shuffle(&mut rng);
            eligible
                .chunks_exact(2)
                .take(k)
                .map(|p| format!("{}{PAIR_SEPARATOR}{}", p[0], p[1]))
                .collect()
        }
    }
}

/// SplitMix64: a well-mixed seed from the run seed and a number.
pub fn mix(seed: u64, n: u64) -> u64 {
    godhs_sim::splitmix64(
        seed ^ n.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(0x6a09_e667_f3bc_c909),
    )
}

/// The simulator seed of house number `house_no` in a run seeded `seed`.
pub fn house_seed(seed: u64, house_no: usize) -> u64 {
    mix(seed, house_no as u64)
}

/// The eligible target types of a house, sorted by canonical form (one label per type: the
/// alphabetically first spelling in the scene).
pub fn eligible_targets(referee: &Referee, start: Pose2) -> Vec<String> {
    let mut types: std::collections::BTreeMap<String, String> = Default::default();
    for item in &referee.scene.ground_truth().items {
        if is_fixture(&item.label) {
            continue;
        }
        let c = canonical(&item.label);
        if c.is_empty() {
            continue;
        }
        let e = types.entry(c).or_insert_with(|| item.label.clone());
        if item.label < *e {
            *e = item.label.clone();
        }
    }
    let Some(field) = field_from(referee, start) else { return Vec::new() };
    types
        .into_values()
        .filter(|label| shortest_in_field(referee, &field, label).is_some())
        .collect()
}

/// The target draw's generator of house number `house_no` in a run seeded `seed`.
fn house_rng(seed: u64, house_no: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(mix(seed ^ 0x7461_7267, house_no as u64))
}

/// The protocol's targets for house number `house_no`: `k` eligible types, seeded.
pub fn pick_targets(
    referee: &Referee,
    start: Pose2,
    k: usize,
    seed: u64,
    house_no: usize,
) -> Vec<String> {
    let mut eligible = eligible_targets(referee, start);
    eligible.shuffle(&mut house_rng(seed, house_no));
    eligible.truncate(k);
    eligible
}

/// Reads a `targets.jsonl` written by an earlier run.
pub fn read_episodes(path: &Path) -> Result<Vec<Episode>, BenchError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| BenchError::Read { path: path.to_owned(), message: e.to_string() })?;
    let mut out = Vec::new();
    for (no, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let ep: Episode = serde_json::from_str(line).map_err(|e| BenchError::NotAnEpisode {
            path: path.to_owned(),
            line: no + 1,
            message: e.to_string(),
        })?;
        out.push(ep);
    }
    if out.is_empty() {
        return Err(BenchError::NoEpisodes { path: path.to_owned() });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixtures_are_recognised_in_every_spelling() {
        assert!(is_fixture("sink-with-faucet"));
        assert!(is_fixture("double-pillow"));
        assert!(is_fixture("DeskLamp"));
        assert!(is_fixture("HousePlant"));
        assert!(!is_fixture("Apple"));
        assert!(!is_fixture("CellPhone"));
        assert!(!is_fixture("ObjaAvocado"));
    }

    #[test]
    fn mixing_separates_houses_and_seeds() {
        assert_ne!(house_seed(0, 0), house_seed(0, 1));
        assert_ne!(house_seed(0, 0), house_seed(1, 0));
        assert_eq!(house_seed(7, 3), house_seed(7, 3));
    }
}

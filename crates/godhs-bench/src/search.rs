//! Running the search benchmark: every strategy on every episode, houses in parallel.
//!
//! Houses run in parallel on rayon's pool (one house per task: load, pick targets, explore
//! once, then every target with every strategy from a clone of the explored map); results
//! stream to the caller in house order, one [`Record`] per (episode, strategy), so memory
//! holds a few houses at a time whatever the run's size. A house that cannot be loaded or
//! explored, an episode that panics, and an episode that reaches the wall-clock limit each
//! become a failed [`Record`] with the reason, and the run goes on.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc;
use std::time::Instant;

use godhs_plan::Planner;
use godhs_reason::Reasoner;
use godhs_record::Recorder;
use godhs_scene::{AssetDatabase, Pose2};
use godhs_search::{
    explore_robot, search_goals_observed, Metrics, Outcome, SearchConfig, Strategy,
};
use godhs_sim::NoiseConfig;
use rayon::prelude::*;
use serde::{Deserialize, Deserializer, Serialize};

use crate::episodes::{house_seed, mix, pick_targets_of, Episode, HouseRef};
use crate::simulated::search_explored_recorded;
use crate::visibility::{visibility_by, Visibility, VisibilityConfig};

/// How the failure of a record that reached the wall-clock limit begins (`timed out: ...`).
pub const TIMED_OUT: &str = "timed out";

/// Where a run came from, written with every record.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Provenance {
    /// The run seed.
    pub seed: u64,
    /// `git describe --always --dirty` of the working directory the run started in, or
    /// `unknown`.
    pub git: String,
    /// The revision the binary was built from ([`BUILD_REVISION`]); absent in records older than
    /// it. Where it differs from `git`, the binary, not the tree, made the figures.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub build: String,
    /// The CPU model.
    pub cpu: String,
    /// The reasoner and model.
    pub reasoner: String,
    /// Answer cache mode: `off`, or `replay` for recorded answers.
    pub cache: String,
    /// Simulated-time budget per search, seconds.
    pub max_time_s: f64,
    /// Reasoner-call budget per search.
    pub max_reasoner_calls: usize,
    /// Wall-clock limit per search, seconds (none: infinite, written as `null`).
    #[serde(deserialize_with = "null_is_infinite")]
    pub max_wall_s: f64,
    /// Simulated seconds charged per reasoner call (in the search time and its budget).
    pub reasoning_s_per_call: f64,
    /// Targets per house.
    pub targets_per_house: usize,
    /// What each episode asks for (absent: one label).
    #[serde(default, skip_serializing_if = "crate::episodes::TargetsKind::is_label")]
    pub targets_kind: crate::episodes::TargetsKind,
    /// GODHS's dynamic updates (false: the paper's static order, `--no-dynamic`).
    pub dynamic: bool,
    /// GODHS searches what ClassifyCarrier left out before leaving a likely room (false:
    /// `--no-leftovers`).
    pub leftovers: bool,
    /// The part of a split run, `K/N` (`--shard`); absent for a whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
    /// The detector presets of the run with their numbers (`--noise`); absent: `none` alone.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub noise: Vec<(String, NoiseConfig)>,
    /// godhs-plus's objective (absent: `time`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    /// How unconfirmed detections are confirmed (absent: `again`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confirm_view: Option<String>,
    /// The target size views must fit in their frame, metres (`--fit-target-m`; absent: 0, the
    /// point alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit_target_m: Option<f64>,
    /// The detector seed (`--detector-seed`; absent: 0, the views' draws from the run's seeds
    /// alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detector_seed: Option<u64>,
}

/// JSON writes an infinite limit as `null`: read it back as infinite.
fn null_is_infinite<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// `git describe --always --dirty` of the workspace this code was built from, or `unknown`
/// (stamped by the build script; a builder without git may set `GODHS_BUILD_GIT`).
pub const BUILD_REVISION: &str = env!("GODHS_BUILD_GIT");

/// The version line of the `godhs` binary: the package version and [`BUILD_REVISION`].
pub const VERSION: &str =
    concat!(env!("CARGO_PKG_VERSION"), " (git ", env!("GODHS_BUILD_GIT"), ")");

/// `git describe --always --dirty` of the working directory, or `unknown`.
pub fn git_describe() -> String {
    std::process::Command::new("git")
        .args(["describe", "--always", "--dirty"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

impl Provenance {
    /// The revision behind the figures, for a summary's first line: the binary's, with the work
    /// tree's beside it where the two differ (`abc1234 (run in a tree at def5678)`), the tree's
    /// alone for a record older than the binary's stamp.
    pub fn revision(&self) -> String {
        if self.build.is_empty() || self.build == self.git {
            self.git.clone()
        } else {
            format!("{} (run in a tree at {})", self.build, self.git)
        }
    }

    /// The provenance of this process (git revision, CPU).
    pub fn here(seed: u64, reasoner: &str, cache: &str, cfg: &SearchConfig, k: usize) -> Self {
        let git = git_describe();
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_owned())
            })
            .unwrap_or_else(|| std::env::consts::ARCH.to_owned());
        Self {
            seed,
            git,
            build: BUILD_REVISION.to_owned(),
            cpu,
            reasoner: reasoner.to_owned(),
            cache: cache.to_owned(),
            max_time_s: cfg.max_time_s,
            max_reasoner_calls: cfg.max_reasoner_calls,
            max_wall_s: cfg.max_wall_s.unwrap_or(f64::INFINITY),
            reasoning_s_per_call: cfg.reasoning_s_per_call,
            targets_per_house: k,
            targets_kind: crate::episodes::TargetsKind::Label,
            dynamic: cfg.dynamic,
            leftovers: cfg.leftovers,
            shard: None,
            noise: Vec::new(),
            objective: (cfg.objective != godhs_search::Objective::Time)
                .then(|| cfg.objective.as_str().to_owned()),
            confirm_view: (cfg.confirm_view != godhs_search::ConfirmView::Again)
                .then(|| cfg.confirm_view.as_str().to_owned()),
            fit_target_m: (cfg.plan.view.fit_target_m > 0.0).then_some(cfg.plan.view.fit_target_m),
            detector_seed: None,
        }
    }
}

/// One (episode, strategy) result.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Record {
    /// The episode (for a house that failed to load: its house, no target).
    #[serde(flatten)]
    pub episode: Episode,
    /// The strategy.
    pub strategy: Strategy,
    /// `ok` or `failed`.
    pub status: String,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// The outcome, when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outcome: Option<Outcome>,
    /// Every metric, when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metrics: Option<Metrics>,
    /// Wall time of the search, milliseconds (exploration apart).
    pub wall_ms: f64,
    /// Wall time of the house's exploration, milliseconds (the same on each of its records).
    pub explore_wall_ms: f64,
    /// The visibility bound's verdict on the episode (the same on each of its records; absent
    /// when the run did not compute it, and in records of older runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub visibility: Option<Visibility>,
    /// Each target's find, for an episode of several (a pair); absent for one target.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub finds: Vec<godhs_search::TargetFind>,
    /// The detector preset the episode ran under (`none` when absent: records of runs before
    /// the noise sweep).
    #[serde(default = "no_noise", skip_serializing_if = "is_no_noise")]
    pub noise: String,
}

fn no_noise() -> String {
    "none".into()
}

fn is_no_noise(n: &String) -> bool {
    n == "none"
}

impl Record {
    /// Whether the episode ran to an outcome (it did not fail).
    pub fn ok(&self) -> bool {
        self.failure.is_none()
    }
}

/// A run's settings.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Strategies, in table order.
    pub strategies: Vec<Strategy>,
    /// Targets per house.
    pub targets_per_house: usize,
    /// What each episode asks for.
    pub targets_kind: crate::episodes::TargetsKind,
    /// The run seed.
    pub seed: u64,
    /// The search settings every episode starts from (strategy and seed are set per episode).
    pub search: SearchConfig,
    /// Episodes to record as MCAP files, if any.
    pub record: Option<RecordEpisodes>,
    /// The visibility bound's sampling, when the run computes it ([`crate::visibility()`]).
    pub visibility: Option<VisibilityConfig>,
    /// The detector models the episodes run under, each by its name (`--noise`): every episode
    /// with every strategy under each, on the same exploration. One, `none`, by default.
    pub noise: Vec<(String, NoiseConfig)>,
    /// Another draw of the detectors' noise on the same episodes
    /// ([`godhs_sim::Simulator::set_detector_seed`]); 0, the default, draws from the episodes'
    /// seeds alone. A perfect detector draws nothing, so it changes nothing there.
    pub detector_seed: u64,
}

/// The default of [`RunOptions::noise`]: the perfect detector.
pub fn perfect_detector() -> Vec<(String, NoiseConfig)> {
    vec![("none".into(), NoiseConfig::default())]
}

/// Which episodes a benchmark records, and where: one MCAP file per episode and strategy,
/// `DIR/episode-NNNNN-STRATEGY.mcap`, holding the search from where exploration left the robot
/// (the explored map, then the search; see `godhs-record`). The recorded search is the
/// episode's search: its record is the same, its wall time includes writing the file.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordEpisodes {
    /// The folder (it must exist).
    pub dir: std::path::PathBuf,
    /// The strategies whose episodes are recorded.
    pub strategies: Vec<Strategy>,
    /// Metadata written into every file beside the episode's own (git revision, reasoner).
    pub metadata: std::collections::BTreeMap<String, String>,
}

impl RecordEpisodes {
    /// The file of an episode's search with `strategy`.
    pub fn path(&self, episode: usize, strategy: Strategy) -> std::path::PathBuf {
        self.dir.join(format!("episode-{episode:05}-{}.mcap", strategy.as_str()))
    }

    /// [`Self::path`] under a detector preset: `-NOISE` before the extension unless `none`.
    pub fn path_under(
        &self,
        episode: usize,
        strategy: Strategy,
        noise: &str,
    ) -> std::path::PathBuf {
        if noise == "none" {
            return self.path(episode, strategy);
        }
        self.dir.join(format!("episode-{episode:05}-{}-{noise}.mcap", strategy.as_str()))
    }
}

/// What one house is to run: its reference, number, and (when rerunning a list) its episodes.
#[derive(Debug, Clone)]
pub struct HouseJob {
    /// The house.
    pub house: HouseRef,
    /// Its number in the run.
    pub house_no: usize,
    /// Episodes given by a `targets.jsonl`; `None` picks them by the protocol.
    pub given: Option<Vec<Episode>>,
    /// The first episode number of this house (protocol picks number from here).
    pub first_episode: usize,
}

/// A message from the workers.
#[derive(Debug)]
pub enum Message {
    /// One result.
    Record(Box<Record>),
    /// Something to tell the user that is not a result (a recording that could not be written).
    Note(String),
    /// A house is finished; `episodes` it ran (records = episodes x strategies).
    HouseDone {
        /// The house number.
        house_no: usize,
        /// Episodes run.
        episodes: usize,
    },
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

fn failed_house(job: &HouseJob, opts: &RunOptions, why: &str, send: &mut dyn FnMut(Message)) {
    for ((noise, _), &strategy) in
        presets(opts).into_iter().flat_map(|n| opts.strategies.iter().map(move |s| (n.clone(), s)))
    {
        let episode = Episode {
            episode: job.first_episode,
            house_no: job.house_no,
            explore_seed: 0,
            house: job.house.clone(),
            name: String::new(),
            rooms: 0,
            target: String::new(),
            kind: opts.targets_kind,
            seed: 0,
            start: [0.0; 3],
        };
        send(Message::Record(Box::new(Record {
            episode,
            strategy,
            status: "failed".into(),
            failure: Some(why.to_owned()),
            outcome: None,
            metrics: None,
            wall_ms: 0.0,
            explore_wall_ms: 0.0,
            visibility: None,
            finds: Vec::new(),
            noise,
        })));
    }
    send(Message::HouseDone { house_no: job.house_no, episodes: 0 });
}

/// The run's detector presets (the perfect detector alone when it names none).
fn presets(opts: &RunOptions) -> Vec<(String, NoiseConfig)> {
    if opts.noise.is_empty() {
        perfect_detector()
    } else {
        opts.noise.clone()
    }
}

/// Runs one house: every episode with every strategy.
pub fn run_house(
    job: &HouseJob,
    assets: Option<&AssetDatabase>,
    reasoner: &dyn Reasoner,
    opts: &RunOptions,
    send: &mut dyn FnMut(Message),
) {
    let scene = match job.house.load(assets) {
        Ok(s) => s,
        Err(e) => return failed_house(job, opts, &format!("the house did not load: {e}"), send),
    };
    let name = scene.name().to_owned();
    let rooms = scene.layout().rooms.len();
    // A rerun explores with the seed its episodes were run with.
    let seed = job
        .given
        .as_ref()
        .and_then(|g| g.first())
        .map_or_else(|| house_seed(opts.seed, job.house_no), |e| e.explore_seed);
    // Each preset is set on a copy of the explored robot below.
    let sim = match crate::simulated::simulator_with(scene, seed, NoiseConfig::default()) {
        Ok(s) => s,
        Err(e) => return failed_house(job, opts, &format!("the robot cannot start: {e}"), send),
    };
    let start = sim.state().base;
    let referee = sim.referee();
    let spec = sim.config().spec();
    let episodes: Vec<Episode> = match &job.given {
        Some(list) => list.clone(),
        None => pick_targets_of(
            opts.targets_kind,
            &referee,
            start,
            opts.targets_per_house,
            opts.seed,
            job.house_no,
        )
        .into_iter()
        .enumerate()
        .map(|(k, target)| Episode {
            episode: job.first_episode + k,
            house_no: job.house_no,
            explore_seed: seed,
            house: job.house.clone(),
            name: name.clone(),
            rooms,
            target,
            kind: opts.targets_kind,
            seed: mix(opts.seed, (job.first_episode + k) as u64),
            start: [start.x, start.y, start.yaw_rad],
        })
        .collect(),
    };
    let t = Instant::now();
    let explored = match catch_unwind(AssertUnwindSafe(|| explore_robot(sim, referee, seed))) {
        Ok(e) => e,
        Err(p) => {
            let why = format!("exploration panicked: {}", panic_text(p));
            return failed_house(job, opts, &why, send);
        }
    };
    let explore_wall_ms = t.elapsed().as_secs_f64() * 1e3;
    // The visibility bound sees the ground truth: it runs on the evaluator's handle, apart from
    // the searches, once per episode.
    let bound_planner =
        opts.visibility.as_ref().and_then(|_| Planner::new(&spec, opts.search.plan).ok());
    let presets = presets(opts);
    for ep in &episodes {
        // The bound of each goal, matched as the search matches (a category by its members); a
        // pair is visible when both are, and says why the first one that is not is not.
        let verdict = match (&opts.visibility, &bound_planner) {
            (Some(vc), Some(planner)) => {
                let from = Pose2::new(ep.start[0], ep.start[1], ep.start[2]);
                catch_unwind(AssertUnwindSafe(|| {
                    let each: Vec<crate::Visibility> = ep
                        .goals()
                        .iter()
                        .map(|g| {
                            let is = |l: &str| g.matches(l);
                            visibility_by(&explored.referee, from, planner, &spec.camera, &is, vc)
                        })
                        .collect();
                    each.iter().find(|v| !v.visible).or(each.last()).cloned()
                }))
                .ok()
                .flatten()
            }
            _ => None,
        };
        for ((noise, model), &strategy) in
            presets.iter().flat_map(|n| opts.strategies.iter().map(move |s| (n, s)))
        {
            // The same exploration under each detector model: only the views' draws differ.
            let mut noisy;
            let explored = if model.is_perfect() && noise == "none" {
                &explored
            } else {
                noisy = explored.clone();
                noisy.robot.set_noise(*model);
                noisy.robot.set_detector_seed(opts.detector_seed);
                &noisy
            };
            // Finds of a category or a pair are verified, for every strategy alike.
            let verify_finds = opts.search.verify_finds || !ep.kind.is_label();
            let cfg = SearchConfig { strategy, seed: ep.seed, verify_finds, ..opts.search.clone() };
            // Several goals are searched for in the reasoner's order, the same for every strategy.
            let goals = godhs_search::order_goals(&ep.goals(), reasoner, &cfg);
            let recorder =
                opts.record.as_ref().filter(|r| r.strategies.contains(&strategy)).and_then(|r| {
                    let mut meta = r.metadata.clone();
                    meta.insert("house".into(), ep.name.clone());
                    meta.insert("episode".into(), ep.episode.to_string());
                    meta.insert("target".into(), ep.target.clone());
                    meta.insert("strategy".into(), strategy.as_str().into());
                    meta.insert("noise".into(), noise.clone());
                    meta.insert("seed".into(), ep.seed.to_string());
                    match Recorder::create(&r.path_under(ep.episode, strategy, noise), &meta) {
                        Ok(rec) => Some(rec),
                        Err(e) => {
                            send(Message::Note(format!("episode {}: {e}", ep.episode)));
                            None
                        }
                    }
                });
            let t = Instant::now();
            let result = catch_unwind(AssertUnwindSafe(|| match &recorder {
                Some(rec) => search_explored_recorded(explored, reasoner, &goals, &cfg, rec)
                    .map(|(report, written)| (report, written.err())),
                None => {
                    let mut robot = explored.robot.clone();
                    search_goals_observed(&mut robot, explored, reasoner, &goals, &cfg, None)
                        .map(|r| (r, None))
                }
            }));
            let wall_ms = t.elapsed().as_secs_f64() * 1e3;
            let mut rec = Record {
                episode: ep.clone(),
                strategy,
                status: "ok".into(),
                failure: None,
                outcome: None,
                metrics: None,
                wall_ms,
                explore_wall_ms,
                visibility: verdict.clone(),
                finds: Vec::new(),
                noise: noise.clone(),
            };
            match result {
                Ok(Ok((report, unwritten))) => {
                    if let Some(e) = unwritten {
                        send(Message::Note(format!("episode {}: {e}", ep.episode)));
                    }
                    if let Outcome::BudgetExhausted { budget } = &report.outcome {
                        if budget.starts_with("wall-time") {
                            rec.failure = Some(format!("{TIMED_OUT}: {budget}"));
                        }
                    }
                    if report.finds.len() > 1 {
                        rec.finds = report.finds;
                    }
                    rec.outcome = Some(report.outcome);
                    rec.metrics = Some(report.metrics);
                }
                Ok(Err(e)) => rec.failure = Some(format!("the search could not start: {e}")),
                Err(p) => rec.failure = Some(format!("the search panicked: {}", panic_text(p))),
            }
            if rec.failure.is_some() {
                rec.status = "failed".into();
            }
            send(Message::Record(Box::new(rec)));
        }
    }
    send(Message::HouseDone { house_no: job.house_no, episodes: episodes.len() });
}

/// Runs every house on rayon's pool and hands each message to `sink` on the calling thread, in
/// house order (records of a house in episode, then strategy order). `tick` is called from the
/// workers as each record is made (for a progress bar).
pub fn run_benchmark(
    jobs: &[HouseJob],
    assets: Option<&AssetDatabase>,
    reasoner: &dyn Reasoner,
    opts: &RunOptions,
    tick: &(dyn Fn() + Sync),
    mut sink: impl FnMut(Message),
) {
    let (tx, rx) = mpsc::channel::<(usize, Message)>();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            jobs.par_iter().for_each_with(tx, |tx, job| {
                let mut send = |m: Message| {
                    if matches!(m, Message::Record(_)) {
                        tick();
                    }
                    let _ = tx.send((job.house_no, m));
                };
                run_house(job, assets, reasoner, opts, &mut send);
            });
        });
        // Reorder: hold each house's messages until every earlier house is done.
        let order: Vec<usize> = jobs.iter().map(|j| j.house_no).collect();
        let mut pending: std::collections::BTreeMap<usize, Vec<Message>> = Default::default();
        let mut done: std::collections::BTreeSet<usize> = Default::default();
        let mut next = 0;
        for (house_no, m) in rx {
            let finished = matches!(m, Message::HouseDone { .. });
            pending.entry(house_no).or_default().push(m);
            if finished {
                done.insert(house_no);
            }
            while next < order.len() && done.contains(&order[next]) {
                for m in pending.remove(&order[next]).unwrap_or_default() {
                    sink(m);
                }
                next += 1;
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_revision_is_the_binarys_with_the_tree_beside_it_where_they_differ() {
        let at = |git: &str, build: &str| Provenance {
            git: git.into(),
            build: build.into(),
            ..Provenance::default()
        };
        assert_eq!(at("abc1234", "abc1234").revision(), "abc1234");
        assert_eq!(at("abc1234", "").revision(), "abc1234", "a record older than the stamp");
        assert_eq!(
            at("abc1234", "def5678-dirty").revision(),
            "def5678-dirty (run in a tree at abc1234)"
        );
        assert!(!BUILD_REVISION.is_empty() && VERSION.contains(BUILD_REVISION));
    }
}

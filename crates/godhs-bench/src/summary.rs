//! The run's summary: the paper's Table I (R_r, R_c, R_i, OSR per strategy) and the rest of the
//! metrics, each a mean over episodes with its 95% house-clustered bootstrap interval (houses
//! resampled with their episodes, `stats`), for all houses and again
//! for houses with at least [`MANY_ROOMS`] rooms; the paper's published rows beside ours; the
//! failed episodes with their reasons; the benchmark issue's target checks.
//!
//! Rates (R_r, R_c, R_i, OSR, success, SPL) are means over every episode, so that all rows cover
//! the same episodes: a target never found counts 100% at every level (the paper's convention),
//! and so does an episode that failed (a panic, a wall-clock timeout), for the strategy it failed
//! for. Path, time and reasoner calls, which a failed episode does not have, are means over the
//! episodes that every strategy completed. Failures are counted per strategy and listed. A house
//! that did not load holds no episode: it is listed, for every strategy, and in no mean.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use godhs_search::Strategy;
use serde::Serialize;

use crate::search::{Provenance, Record, TIMED_OUT};
use crate::stats::{clustered_by_house, Estimate};
use crate::visibility::Unseen;

/// Houses with at least this many rooms form the second table (the paper's flat had seven).
pub const MANY_ROOMS: usize = 5;

/// The paper's Table I (percent): method, R_r, R_c, R_i, OSR. One flat, 81 runs, Isaac Sim.
pub const PAPER_TABLE_I: [(&str, [f64; 4]); 4] = [
    ("GPT-4o", [21.43, 20.53, 21.17, 21.03]),
    ("Qwen2.5", [33.85, 19.91, 19.74, 22.61]),
    ("Coverage", [58.57, 61.71, 60.56, 60.51]),
    ("Random", [47.14, 52.10, 53.38, 51.75]),
];

/// One strategy's row.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// The strategy.
    pub strategy: Strategy,
    /// Episodes averaged for the rates (failed ones among them, as not found).
    pub episodes: usize,
    /// Of those, episodes that failed (a panic, a wall-clock timeout): counted as not found.
    pub failed: usize,
    /// Episodes averaged for path, time and calls: those every strategy completed.
    pub paired: usize,
    /// Room search rate, percent.
    pub r_r: Estimate,
    /// Carrier search rate, percent.
    pub r_c: Estimate,
    /// Item search rate, percent.
    pub r_i: Estimate,
    /// Overall search rate, percent.
    pub osr: Estimate,
    /// Success rate, percent.
    pub success: Estimate,
    /// Episodes the visibility bound judged (0 when the run did not compute it).
    pub bounded: usize,
    /// Of those, episodes whose target the bound found visible.
    pub visible: usize,
    /// Success rate over the visible episodes, percent (absent when none was judged).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub success_visible: Option<Estimate>,
    /// SPL.
    pub spl: Estimate,
    /// Base path of the search, metres.
    pub path_m: Estimate,
    /// Simulated search time, seconds, reasoning charged (calls times the provenance's
    /// `reasoning_s_per_call`).
    pub time_s: Estimate,
    /// The same without the reasoning charge: travel, arm, opening, looking and scanning.
    pub time_without_reasoning_s: Estimate,
    /// Reasoner calls per episode.
    pub calls: Estimate,
    /// How many episodes searched 1, 2, ... rooms (index = rooms searched).
    pub rooms_searched: Vec<usize>,
}

/// A table: one group of houses.
#[derive(Debug, Clone, Serialize)]
pub struct Group {
    /// What the group is.
    pub name: String,
    /// Houses in it.
    pub houses: usize,
    /// Episodes every strategy completed (path, time and calls are averaged over these).
    pub paired: usize,
    /// Rows in strategy order.
    pub rows: Vec<Row>,
}

/// One (detector preset, strategy) row of the robustness sweep (`--noise a,b,c`): every figure
/// over all the episodes of that preset, failed ones counted as not found, house-clustered
/// intervals.
#[derive(Debug, Clone, Serialize)]
pub struct NoiseRow {
    /// The detector preset.
    pub noise: String,
    /// The strategy.
    pub strategy: Strategy,
    /// Episodes.
    pub episodes: usize,
    /// Success rate, percent (a false find is not a success).
    pub success: Estimate,
    /// Episodes ending on a false find, percent.
    pub false_finds: Estimate,
    /// Overall search rate, percent.
    pub osr: Estimate,
    /// Simulated search time, seconds (episodes that ran).
    pub time_s: Estimate,
    /// Camera views per episode (episodes that ran), confirmations and looks again included.
    pub views: Estimate,
    /// Of those, views taken to confirm a detection (mean per episode).
    pub confirm_views: f64,
    /// Looks again per episode (mean).
    pub relooks: f64,
}

/// The detector presets of a run's records, in the run's order (`none` alone for a run before
/// the sweep).
pub fn noise_levels(records: &[Record], provenance: &Provenance) -> Vec<String> {
    let mut out: Vec<String> = provenance.noise.iter().map(|(n, _)| n.clone()).collect();
    for r in records {
        if !out.contains(&r.noise) {
            out.push(r.noise.clone());
        }
    }
    if out.is_empty() {
        out.push("none".into());
    }
    out
}

fn noise_rows(
    records: &[Record],
    strategies: &[Strategy],
    levels: &[String],
    seed: u64,
) -> Vec<NoiseRow> {
    let mut out = Vec::new();
    for (li, level) in levels.iter().enumerate() {
        for (si, st) in strategies.iter().enumerate() {
            let recs: Vec<&Record> = records
                .iter()
                .filter(|r| r.noise == *level && r.strategy == *st && !r.episode.target.is_empty())
                .collect();
            if recs.is_empty() {
                continue;
            }
            let k = seed ^ ((li as u64 + 1) << 16) ^ ((si as u64 + 1) << 8);
            let rate = |i: usize, j: u64| {
                clustered_by_house(recs.iter().map(|r| (r.episode.house_no, rates(r)[i])), k ^ j)
                    .scaled(100.0)
            };
            let ran: Vec<(usize, &godhs_search::Metrics)> = recs
                .iter()
                .filter(|r| r.ok())
                .filter_map(|r| r.metrics.as_ref().map(|m| (r.episode.house_no, m)))
                .collect();
            let pick = |j: u64, f: &dyn Fn(&godhs_search::Metrics) -> f64| {
                clustered_by_house(ran.iter().map(|(h, m)| (*h, f(m))), k ^ j)
            };
            let mean = |f: &dyn Fn(&godhs_search::Metrics) -> f64| {
                ran.iter().map(|(_, m)| f(m)).sum::<f64>() / ran.len().max(1) as f64
            };
            let false_find = clustered_by_house(
                recs.iter().map(|r| {
                    let ff = matches!(r.outcome, Some(godhs_search::Outcome::FalseFind { .. }));
                    (r.episode.house_no, f64::from(u8::from(ff)))
                }),
                k ^ 3,
            )
            .scaled(100.0);
            out.push(NoiseRow {
                noise: level.clone(),
                strategy: *st,
                episodes: recs.len(),
                success: rate(4, 1),
                false_finds: false_find,
                osr: rate(3, 2),
                time_s: pick(4, &|m| m.time.total_s),
                views: pick(5, &|m| m.views as f64),
                confirm_views: mean(&|m| m.confirm_views as f64),
                relooks: mean(&|m| m.relooks as f64),
            });
        }
    }
    out
}

/// The robustness sweep's targets (issue 26) where its rows are there: under `realistic`,
/// godhs-plus succeeds in at least 99% with no false find and an OSR at most 1.3 times its own
/// noise-free OSR.
fn noise_checks(rows: &[NoiseRow]) -> Vec<(String, bool)> {
    let row = |n: &str, s: Strategy| rows.iter().find(|r| r.noise == n && r.strategy == s);
    let mut out = Vec::new();
    if let Some(r) = row("realistic", Strategy::GodhsPlus) {
        out.push((
            format!("godhs-plus success under realistic {:.2}% at least 99%", r.success.mean),
            r.success.mean >= 99.0,
        ));
        out.push((
            format!("godhs-plus false finds under realistic {:.2}% none", r.false_finds.mean),
            r.false_finds.mean == 0.0,
        ));
        if let Some(z) = row("none", Strategy::GodhsPlus) {
            out.push((
                format!(
                    "godhs-plus OSR under realistic {:.2}% at most 1.3 times its noise-free {:.2}%",
                    r.osr.mean, z.osr.mean
                ),
                r.osr.mean <= 1.3 * z.osr.mean,
            ));
        }
    }
    out
}

/// A failed episode.
#[derive(Debug, Clone, Serialize)]
pub struct Failure {
    /// The house.
    pub house: String,
    /// The target (empty when the house failed).
    pub target: String,
    /// The strategy.
    pub strategy: Strategy,
    /// Why.
    pub reason: String,
}

/// The whole summary (`summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Where the run came from.
    pub provenance: Provenance,
    /// Houses in the run.
    pub houses: usize,
    /// Episodes (house, target) in the run.
    pub episodes: usize,
    /// Records that failed.
    pub failed: Vec<Failure>,
    /// Of those, records that reached the wall-clock safety limit (`--episode-timeout-s`): the
    /// one failure that depends on the machine's load, reported apart. The search's own limits
    /// (simulated time, reasoner calls) end an episode as `budget_exhausted`, a result.
    pub wall_timeouts: usize,
    /// Outcomes per strategy: name -> count.
    pub outcomes: BTreeMap<String, BTreeMap<String, usize>>,
    /// All houses, then houses with at least [`MANY_ROOMS`] rooms.
    pub groups: Vec<Group>,
    /// The paper's Table I, as published.
    pub paper: Vec<(String, [f64; 4])>,
    /// Target checks on all houses: what, met.
    pub checks: Vec<(String, bool)>,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
    /// Where the wall time went, per strategy, and simulated over wall time per core.
    pub wall: WallTime,
    /// The robustness sweep: per detector preset and strategy (empty for a run under `none`
    /// alone). The tables above are the first preset's.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub robustness: Vec<NoiseRow>,
    /// The visibility bound over the run's episodes, when it was computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub visibility: Option<VisibilityCounts>,
}

/// The visibility bound's verdicts over a run's episodes.
#[derive(Debug, Clone, Default, Serialize)]
pub struct VisibilityCounts {
    /// Episodes judged.
    pub bounded: usize,
    /// Of which visible.
    pub visible: usize,
    /// Not visible, by why ([`crate::Unseen`], snake case).
    pub not_visible: BTreeMap<String, usize>,
    /// Not visible with the IK budget spent (which more IK might have found visible).
    pub budget_spent: usize,
    /// The episodes not visible: house, target, why.
    pub episodes: Vec<(String, String, String)>,
}

/// Where a run's wall time went: the searches' phases per strategy (mean milliseconds per
/// episode), exploration per house, and the simulated time the run covered per second of one
/// core's wall time.
#[derive(Debug, Clone, Default, Serialize)]
pub struct WallTime {
    /// Per strategy, in table order: mean milliseconds per episode of the search (all of it),
    /// segmentation, planning (features, candidates, IK, ordering), looking (executing views on
    /// the robot, its motion checks included), reasoning.
    pub phases: Vec<(Strategy, [f64; 10])>,
    /// Mean exploration wall time per house, milliseconds.
    pub explore_ms_per_house: f64,
    /// Simulated seconds (each house's exploration once, plus every search) over the wall
    /// seconds they took (exploration and searches, as one core spends them).
    pub sim_per_wall_s: f64,
}

/// The phase columns of [`WallTime::phases`].
pub const WALL_PHASES: [&str; 10] = [
    "search",
    "segmentation",
    "planning",
    "plan: features",
    "plan: candidates",
    "plan: IK",
    "plan: ordering",
    "plan: memo",
    "looking",
    "reasoning",
];

fn wall_time(records: &[Record], strategies: &[Strategy]) -> WallTime {
    let mut phases = Vec::new();
    for &st in strategies {
        let ms: Vec<[f64; 10]> = records
            .iter()
            .filter(|r| r.strategy == st)
            .filter_map(|r| r.metrics.as_ref().map(|m| (r, m)))
            .map(|(r, m)| {
                // Records of older runs have no whole-search field: the episode's wall time.
                let search = if m.wall_search_ms > 0.0 { m.wall_search_ms } else { r.wall_ms };
                [
                    search,
                    m.wall_segmentation_ms,
                    m.wall_planning_ms,
                    m.wall_plan_features_ms,
                    m.wall_plan_candidates_ms,
                    m.wall_plan_ik_ms,
                    m.wall_plan_ordering_ms,
                    m.wall_plan_memo_ms,
                    m.wall_looking_ms,
                    m.wall_reasoning_ms,
                ]
            })
            .collect();
        let n = ms.len().max(1) as f64;
        let mut mean = [0.0; 10];
        for row in &ms {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v / n;
            }
        }
        phases.push((st, mean));
    }
    let mut explore: BTreeMap<usize, (f64, f64)> = BTreeMap::new();
    let (mut sim_s, mut wall_ms) = (0.0, 0.0);
    for r in records {
        wall_ms += r.wall_ms;
        if let Some(m) = &r.metrics {
            sim_s += m.time.total_s;
            explore.entry(r.episode.house_no).or_insert((m.exploration_time_s, r.explore_wall_ms));
        }
    }
    for (sim, wall) in explore.values() {
        sim_s += sim;
        wall_ms += wall;
    }
    WallTime {
        phases,
        explore_ms_per_house: explore.values().map(|v| v.1).sum::<f64>()
            / explore.len().max(1) as f64,
        sim_per_wall_s: if wall_ms > 0.0 { sim_s / (wall_ms / 1e3) } else { 0.0 },
    }
}

/// An episode's key: house and episode number.
type Key = (usize, usize);

fn key(r: &Record) -> Key {
    (r.episode.house_no, r.episode.episode)
}

/// The rates of one record: R_r, R_c, R_i, OSR, success, SPL. An episode that failed (a panic, a
/// timeout) counts as not found, every rate 1 and success and SPL 0, so that every strategy's
/// rates cover the same episodes whatever failed where.
fn rates(r: &Record) -> [f64; 6] {
    match (&r.metrics, r.ok()) {
        (Some(m), true) => [m.r_r, m.r_c, m.r_i, m.osr, f64::from(u8::from(m.success)), m.spl],
        _ => NOT_FOUND,
    }
}

/// The rates R_r, R_c, R_i, OSR, success, SPL of an episode that failed: not found.
pub const NOT_FOUND: [f64; 6] = [1.0, 1.0, 1.0, 1.0, 0.0, 0.0];

/// One strategy's row over `recs`, its records of episodes (records of a house that did not load
/// hold no episode and are not among them). Rates cover every episode ([`rates`]); path, time and
/// calls, which a failed episode does not have, cover the episodes in `paired`, those every
/// strategy of the run completed.
fn row(strategy: Strategy, recs: &[&Record], paired: &BTreeSet<Key>, seed: u64) -> Row {
    // House-clustered intervals: a house's episodes are resampled together (stats module docs).
    let rate = |k: u64, i: usize| {
        clustered_by_house(recs.iter().map(|r| (r.episode.house_no, rates(r)[i])), seed ^ k)
    };
    let done: Vec<(usize, &godhs_search::Metrics)> = recs
        .iter()
        .filter(|r| r.ok() && paired.contains(&key(r)))
        .filter_map(|r| r.metrics.as_ref().map(|m| (r.episode.house_no, m)))
        .collect();
    let pick = |k: u64, f: &dyn Fn(&godhs_search::Metrics) -> f64| {
        clustered_by_house(done.iter().map(|(h, m)| (*h, f(m))), seed ^ k)
    };
    let mut rooms_searched = Vec::new();
    for m in recs.iter().filter(|r| r.ok()).filter_map(|r| r.metrics.as_ref()) {
        let n = m.rooms[0];
        if rooms_searched.len() <= n {
            rooms_searched.resize(n + 1, 0);
        }
        rooms_searched[n] += 1;
    }
    let seen: Vec<&&Record> =
        recs.iter().filter(|r| r.visibility.as_ref().is_some_and(|v| v.visible)).collect();
    let bounded = recs.iter().filter(|r| r.visibility.is_some()).count();
    let success_visible = (bounded > 0).then(|| {
        clustered_by_house(seen.iter().map(|r| (r.episode.house_no, rates(r)[4])), seed ^ 10)
            .scaled(100.0)
    });
    Row {
        strategy,
        bounded,
        visible: seen.len(),
        success_visible,
        episodes: recs.len(),
        failed: recs.iter().filter(|r| !r.ok()).count(),
        paired: done.len(),
        r_r: rate(1, 0).scaled(100.0),
        r_c: rate(2, 1).scaled(100.0),
        r_i: rate(3, 2).scaled(100.0),
        osr: rate(4, 3).scaled(100.0),
        success: rate(5, 4).scaled(100.0),
        spl: rate(6, 5),
        path_m: pick(7, &|m| m.base_path_m),
        time_s: pick(8, &|m| m.time.total_s),
        // The same houses resampled as for `time_s` (seed 8), so the two intervals pair.
        time_without_reasoning_s: pick(8, &|m| m.time.total_s - m.time.reasoning_s),
        calls: pick(9, &|m| m.reasoner_calls as f64),
        rooms_searched,
    }
}

fn group(name: &str, recs: &[&Record], strategies: &[Strategy], seed: u64) -> Group {
    let houses: BTreeSet<usize> = recs.iter().map(|r| r.episode.house_no).collect();
    let episodes: Vec<&Record> =
        recs.iter().filter(|r| !r.episode.target.is_empty()).copied().collect();
    let mut done: BTreeMap<Key, usize> = BTreeMap::new();
    for r in episodes.iter().filter(|r| r.ok() && strategies.contains(&r.strategy)) {
        *done.entry(key(r)).or_default() += 1;
    }
    let paired: BTreeSet<Key> =
        done.into_iter().filter(|(_, n)| *n == strategies.len()).map(|(k, _)| k).collect();
    let rows = strategies
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let mine: Vec<&Record> =
                episodes.iter().filter(|r| r.strategy == *s).copied().collect();
            row(*s, &mine, &paired, seed ^ ((k as u64 + 1) << 8))
        })
        .collect();
    Group { name: name.to_owned(), houses: houses.len(), paired: paired.len(), rows }
}

/// The target checks of the benchmark issue on a group (strategies missing are not checked).
pub fn checks(g: &Group) -> Vec<(String, bool)> {
    let row = |s: Strategy| g.rows.iter().find(|r| r.strategy == s && r.episodes > 0);
    let osr = |s: Strategy| row(s).map(|r| r.osr.mean);
    let mut out = Vec::new();
    if let (Some(a), Some(c)) = (osr(Strategy::Godhs), osr(Strategy::Coverage)) {
        out.push((format!("GODHS OSR {a:.2}% at most half of Coverage's {c:.2}%"), a <= 0.5 * c));
    }
    if let (Some(a), Some(r)) = (osr(Strategy::Godhs), osr(Strategy::Random)) {
        out.push((format!("GODHS OSR {a:.2}% below Random's {r:.2}%"), a < r));
    }
    if let (Some(p), Some(b)) = (row(Strategy::GodhsPlus), row(Strategy::Godhs)) {
        out.push((
            format!(
                "godhs-plus search time {:.1} s below GODHS's {:.1} s",
                p.time_s.mean, b.time_s.mean
            ),
            p.time_s.mean < b.time_s.mean,
        ));
        out.push((
            format!("godhs-plus path {:.1} m below GODHS's {:.1} m", p.path_m.mean, b.path_m.mean),
            p.path_m.mean < b.path_m.mean,
        ));
        out.push((
            format!("godhs-plus SPL {:.3} above GODHS's {:.3}", p.spl.mean, b.spl.mean),
            p.spl.mean > b.spl.mean,
        ));
        out.push((
            format!("godhs-plus OSR {:.2}% no worse than GODHS's {:.2}%", p.osr.mean, b.osr.mean),
            p.osr.mean <= b.osr.mean,
        ));
    }
    if let Some(v) = row(Strategy::Oracle).and_then(|r| r.success_visible.map(|e| (e, r))) {
        let (e, r) = v;
        out.push((
            format!(
                "Oracle success over the {} visible targets {:.2}% at least 99.5% (over all {} episodes {:.2}%)",
                r.visible, e.mean, r.episodes, r.success.mean
            ),
            e.mean >= 99.5,
        ));
    }
    if let Some(o) = osr(Strategy::Oracle) {
        let others: Vec<f64> = g
            .rows
            .iter()
            .filter(|r| r.strategy != Strategy::Oracle && r.episodes > 0)
            .map(|r| r.osr.mean)
            .collect();
        if !others.is_empty() {
            let low = others.iter().all(|x| o <= *x);
            out.push((format!("Oracle OSR {o:.2}% the lowest"), low));
        }
    }
    out
}

/// Summarises a run's records.
pub fn summarize(
    all_records: &[Record],
    strategies: &[Strategy],
    provenance: Provenance,
    wall_s: f64,
) -> Summary {
    let seed = provenance.seed;
    // Under several detector presets, Table I and the rest are the first preset's.
    let levels = noise_levels(all_records, &provenance);
    let robustness = if levels.len() > 1 || levels[0] != "none" {
        noise_rows(all_records, strategies, &levels, seed)
    } else {
        Vec::new()
    };
    let first: Vec<Record> = all_records.iter().filter(|r| r.noise == levels[0]).cloned().collect();
    let records = &first[..];
    let all: Vec<&Record> = records.iter().collect();
    let many: Vec<&Record> = records.iter().filter(|r| r.episode.rooms >= MANY_ROOMS).collect();
    let groups = vec![
        group("all houses", &all, strategies, seed),
        group(&format!("houses with at least {MANY_ROOMS} rooms"), &many, strategies, seed),
    ];
    let mut outcomes: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    for r in all_records {
        let name = match (&r.failure, &r.outcome) {
            (Some(_), _) => "failed",
            (None, Some(o)) => o.name(),
            (None, None) => "failed",
        };
        let who = if robustness.is_empty() {
            r.strategy.as_str().to_owned()
        } else {
            format!("{} ({})", r.strategy.as_str(), r.noise)
        };
        *outcomes.entry(who).or_default().entry(name.into()).or_default() += 1;
    }
    let wall_timeouts = records
        .iter()
        .filter(|r| r.failure.as_deref().is_some_and(|w| w.starts_with(TIMED_OUT)))
        .count();
    let failed = records
        .iter()
        .filter_map(|r| {
            r.failure.as_ref().map(|why| Failure {
                house: r.episode.house.describe(),
                target: r.episode.target.clone(),
                strategy: r.strategy,
                reason: why.clone(),
            })
        })
        .collect();
    let houses: BTreeSet<usize> = records.iter().map(|r| r.episode.house_no).collect();
    let episodes: BTreeSet<(usize, usize)> = records
        .iter()
        .filter(|r| !r.episode.target.is_empty())
        .map(|r| (r.episode.house_no, r.episode.episode))
        .collect();
    let mut checks = checks(&groups[0]);
    checks.extend(noise_checks(&robustness));
    let wall = wall_time(records, strategies);
    let mut judged: BTreeMap<(usize, usize), &Record> = BTreeMap::new();
    for r in records.iter().filter(|r| r.visibility.is_some()) {
        judged.entry(key(r)).or_insert(r);
    }
    let visibility = (!judged.is_empty()).then(|| {
        let mut v = VisibilityCounts { bounded: judged.len(), ..VisibilityCounts::default() };
        for r in judged.values() {
            let Some(b) = &r.visibility else { continue };
            if b.visible {
                v.visible += 1;
                continue;
            }
            let why = b.why.map_or("unknown", Unseen::as_str).to_owned();
            *v.not_visible.entry(why.clone()).or_default() += 1;
            v.budget_spent += usize::from(b.budget_spent);
            v.episodes.push((r.episode.house.describe(), r.episode.target.clone(), why));
        }
        v
    });
    Summary {
        provenance,
        houses: houses.len(),
        episodes: episodes.len(),
        failed,
        wall_timeouts,
        outcomes,
        groups,
        paper: PAPER_TABLE_I.iter().map(|(n, v)| ((*n).to_owned(), *v)).collect(),
        checks,
        wall_s,
        wall,
        visibility,
        robustness,
    }
}

pub(crate) fn ci(e: &Estimate, digits: usize) -> String {
    format!("{:.d$} [{:.d$}, {:.d$}]", e.mean, e.lo, e.hi, d = digits)
}

/// `summary.md`.
pub fn summary_markdown(s: &Summary) -> String {
    let mut o = String::new();
    let p = &s.provenance;
    let _ = writeln!(o, "# Search benchmark (Table I)\n");
    let _ = writeln!(
        o,
        "{} houses, {} episodes ({} targets per house), reasoner `{}` (cache {}), seed {}, git {}, {}; wall time {:.1} s.\n",
        s.houses, s.episodes, p.targets_per_house, p.reasoner, p.cache, p.seed, p.revision(), p.cpu, s.wall_s
    );
    let _ = writeln!(
        o,
        "Search time charges {} s of simulated time per reasoner call (`--reasoning-s`); budgets per search: {} s of simulated time, {} reasoner calls; wall-clock safety limit {} s (an episode that reaches it is a failure, listed below).\n",
        p.reasoning_s_per_call, p.max_time_s, p.max_reasoner_calls, p.max_wall_s
    );
    let off: Vec<&str> = [(!p.dynamic, "dynamic updates"), (!p.leftovers, "leftovers")]
        .iter()
        .filter(|(o, _)| *o)
        .map(|(_, n)| *n)
        .collect();
    if !off.is_empty() {
        let _ = writeln!(o, "GODHS ablated: {} off.\n", off.join(" and "));
    }
    match p.targets_kind {
        crate::episodes::TargetsKind::Label => {}
        crate::episodes::TargetsKind::Category => {
            let _ = writeln!(o, "Episodes ask for a category (`--targets category`): the nearest WordNet category above an item present; any member found ends the search, each find verified.\n");
        }
        crate::episodes::TargetsKind::Pairs => {
            let _ = writeln!(o, "Episodes ask for two items (`--targets pairs`): the search ends when both are found, each find verified; the rates, times and calls are the whole run's.\n");
        }
    }
    let _ = writeln!(
        o,
        "Rates in percent (lower is better: less of the house searched); every figure is a mean over episodes with its 95% bootstrap interval, houses resampled with their episodes (house-clustered).\n"
    );
    for g in &s.groups {
        let _ = writeln!(o, "## {} ({} houses)\n", g.name, g.houses);
        let _ =
            writeln!(o, "| Method | episodes | failed | R_r (%) | R_c (%) | R_i (%) | OSR (%) |");
        let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|---:|");
        for r in &g.rows {
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {} | {} | {} |",
                r.strategy.as_str(),
                r.episodes,
                r.failed,
                ci(&r.r_r, 2),
                ci(&r.r_c, 2),
                ci(&r.r_i, 2),
                ci(&r.osr, 2)
            );
        }
        for (name, v) in &s.paper {
            let _ = writeln!(
                o,
                "| paper: {name} (one flat, Isaac Sim) | 81 runs | - | {:.2} | {:.2} | {:.2} | {:.2} |",
                v[0], v[1], v[2], v[3]
            );
        }
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "Failed episodes count as not found in the rates, success and SPL; path, search time and reasoner calls are over the {} episodes every strategy completed.\n",
            g.paired
        );
        let _ = writeln!(
            o,
            "| Method | success (%) | over visible (%) | SPL | path (m) | search time (s) | without reasoning (s) | reasoner calls |"
        );
        let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|---:|---:|");
        // A pair's search has no SPL (a shortest tour through both is not computed).
        let several = s.provenance.targets_kind == crate::episodes::TargetsKind::Pairs;
        for r in &g.rows {
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                r.strategy.as_str(),
                ci(&r.success, 1),
                r.success_visible.as_ref().map_or("-".to_owned(), |e| format!(
                    "{} of {}",
                    ci(e, 1),
                    r.visible
                )),
                if several { "- (several targets)".to_owned() } else { ci(&r.spl, 3) },
                ci(&r.path_m, 1),
                ci(&r.time_s, 1),
                ci(&r.time_without_reasoning_s, 1),
                ci(&r.calls, 1)
            );
        }
        let _ = writeln!(o);
    }
    if let Some(v) = &s.visibility {
        let why: Vec<String> = v.not_visible.iter().map(|(k, n)| format!("{k} {n}")).collect();
        let _ = writeln!(
            o,
            "Visibility bound (evaluator-side, on the ground truth: some collision-free base pose and arm configuration sees the target; sampled, so a lower bound on what can be seen): {} of {} episodes visible; not visible: {}{}. \"Over visible\" is success over those episodes; the protocol keeps every episode.\n",
            v.visible,
            v.bounded,
            if why.is_empty() { "none".to_owned() } else { why.join(", ") },
            if v.budget_spent > 0 { format!(" ({} with the IK budget spent)", v.budget_spent) } else { String::new() }
        );
        if !v.episodes.is_empty() {
            let _ = writeln!(o, "| House | target | not visible because |\n|---|---|---|");
            for (house, target, why) in &v.episodes {
                let target = target.replace('|', "\\|");
                let _ = writeln!(o, "| {house} | {target} | {} |", why.replace('_', " "));
            }
            let _ = writeln!(o);
        }
    }
    if !s.robustness.is_empty() {
        let levels: Vec<String> = s.provenance.noise.iter().map(|(n, _)| n.clone()).collect();
        let _ = writeln!(
            o,
            "## Robustness: the same episodes under each detector preset ({})\n",
            levels.join(", ")
        );
        let _ = writeln!(o, "The tables above are under `{}`. Presets: docs/noise.md. A false find ends the search on the wrong object and is not a success. Search time and views are over the episodes that ran.\n", levels.first().map_or("none", String::as_str));
        let _ = writeln!(
            o,
            "| Detector | Method | episodes | success (%) | false finds (%) | OSR (%) | search time (s) | views | of which confirming | looks again |"
        );
        let _ = writeln!(o, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
        for r in &s.robustness {
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {:.2} |",
                r.noise,
                r.strategy.as_str(),
                r.episodes,
                ci(&r.success, 1),
                ci(&r.false_finds, 1),
                ci(&r.osr, 2),
                ci(&r.time_s, 1),
                ci(&r.views, 1),
                r.confirm_views,
                r.relooks
            );
        }
        let _ = writeln!(o);
    }
    let w = &s.wall;
    let _ = writeln!(o, "## Where the wall time goes\n");
    let _ = writeln!(
        o,
        "Simulated time over wall time per core: {:.0} (each house's exploration once and every search, over the wall time one core spent on them); exploration {:.0} ms per house. Mean milliseconds per episode (wall clock: these vary with the machine and its load):\n",
        w.sim_per_wall_s, w.explore_ms_per_house
    );
    let _ = writeln!(o, "| Method | {} |", WALL_PHASES.join(" | "));
    let _ = writeln!(o, "|---|{}", "---:|".repeat(WALL_PHASES.len()));
    for (st, v) in &w.phases {
        let cells: Vec<String> = v.iter().map(|x| format!("{x:.0}")).collect();
        let _ = writeln!(o, "| {} | {} |", st.as_str(), cells.join(" | "));
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "## Outcomes\n");
    for (strategy, counts) in &s.outcomes {
        let parts: Vec<String> = counts.iter().map(|(k, v)| format!("{k} {v}")).collect();
        let _ = writeln!(o, "- {strategy}: {}", parts.join(", "));
    }
    let _ = writeln!(o, "\n## Failed episodes: {}\n", s.failed.len());
    if s.wall_timeouts > 0 {
        let _ = writeln!(
            o,
            "{} of them reached the wall-clock safety limit of {} s, which depends on the machine's load, not on the search: rerun them on a less loaded machine or with a larger --episode-timeout-s.\n",
            s.wall_timeouts, p.max_wall_s
        );
    }
    for f in s.failed.iter().take(50) {
        let _ = writeln!(
            o,
            "- {} {} ({}): {}",
            f.house,
            if f.target.is_empty() { "(no target)" } else { &f.target },
            f.strategy.as_str(),
            f.reason
        );
    }
    if s.failed.len() > 50 {
        let _ = writeln!(o, "- ... and {} more (see summary.json)", s.failed.len() - 50);
    }
    if !s.checks.is_empty() {
        let _ = writeln!(o, "\n## Targets (all houses)\n");
        for (what, ok) in &s.checks {
            let _ = writeln!(o, "- [{}] {what}", if *ok { "met" } else { "MISSED" });
        }
    }
    o
}

/// `summary.csv`: one line per (group, strategy) with every mean and interval.
pub fn summary_csv(s: &Summary) -> String {
    let mut o = String::from("group,strategy,episodes,failed,paired");
    for m in [
        "r_r",
        "r_c",
        "r_i",
        "osr",
        "success",
        "spl",
        "path_m",
        "time_s",
        "time_without_reasoning_s",
        "calls",
    ] {
        let _ = write!(o, ",{m},{m}_lo,{m}_hi");
    }
    o.push('\n');
    for g in &s.groups {
        for r in &g.rows {
            let _ = write!(
                o,
                "{},{},{},{},{}",
                g.name,
                r.strategy.as_str(),
                r.episodes,
                r.failed,
                r.paired
            );
            for e in [
                r.r_r,
                r.r_c,
                r.r_i,
                r.osr,
                r.success,
                r.spl,
                r.path_m,
                r.time_s,
                r.time_without_reasoning_s,
                r.calls,
            ] {
                let _ = write!(o, ",{:.6},{:.6},{:.6}", e.mean, e.lo, e.hi);
            }
            o.push('\n');
        }
    }
    o
}

/// Renders rows as a left-aligned text table with a header.
pub fn text_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (w, c) in widths.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut out = String::new();
    let line = |out: &mut String, cells: Vec<&str>| {
        let mut s = String::new();
        for (i, (c, w)) in cells.iter().zip(&widths).enumerate() {
            if i > 0 {
                s.push_str("  ");
            }
            let _ = write!(s, "{c:<w$}");
        }
        out.push_str(s.trim_end());
        out.push('\n');
    };
    line(&mut out, header.to_vec());
    for r in rows {
        line(&mut out, r.iter().map(String::as_str).collect());
    }
    out
}

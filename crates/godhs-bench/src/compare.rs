//! Paired comparison of two search-benchmark runs (`godhs bench compare RUN_A RUN_B`).
//!
//! Both runs' `episodes.jsonl` are read and matched by episode (house number, episode number,
//! target) and strategy; runs whose episode lists differ are refused, with examples of what
//! differs, since a difference of means over different episodes is not a paired comparison.
//! Strategies in only one run are named and left out.
//!
//! For every strategy and metric the per-episode difference `B - A` is averaged, with its 95%
//! house-clustered bootstrap interval ([`crate::stats::clustered_by_house`]: a house's episodes are
//! resampled together), the counts of episodes where B is better, worse or equal (better is lower
//! for the rates, path, time and calls, higher for success and SPL; equal within 1e-9), and the
//! two-sided exact sign test over the episodes that are not equal (`p = min(1, 2 P(X <= k))`,
//! `X ~ Binomial(better + worse, 1/2)`, `k` the smaller count).
//!
//! Two strategies can be paired instead of two versions ([`pair_strategies`], `--strategy-a X
//! --strategy-b Y`): strategy X of run A against strategy Y of run B, which may be the same run,
//! episode by episode and under each detector preset; the pair is named `Y - X`. This is how a
//! claim such as "godhs-plus's OSR is no worse than GODHS's" gets its paired interval.
//!
//! Failed episodes are treated as the summary treats them: not found (every rate 1, success and
//! SPL 0) for the rates; path, time and calls are compared over the episodes both runs completed.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use crate::stats::{clustered_by_house, Estimate};

/// The metrics compared: name, whether lower is better, whether a failed episode has a value
/// (the rates do: not found).
pub const METRICS: [(&str, bool, bool); 10] = [
    ("osr", true, true),
    ("r_r", true, true),
    ("r_c", true, true),
    ("r_i", true, true),
    ("success", false, true),
    ("spl", false, true),
    ("path_m", true, false),
    ("time_s", true, false),
    ("time_without_reasoning_s", true, false),
    ("calls", true, false),
];

/// Differences within this are equal.
pub const EQUAL_WITHIN: f64 = 1e-9;

/// Why two runs cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A run's file could not be read.
    #[error("cannot read {path}: {source}; fix: pass a `godhs bench search --out` folder or its episodes.jsonl")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The records are gzipped (as `docs/results/` keeps them).
    #[error("{path} is gzipped; fix: `gunzip -k {path}` and pass the episodes.jsonl it writes")]
    Gzipped {
        /// The file.
        path: PathBuf,
    },
    /// A line is not an episode record.
    #[error(
        "{path}:{line}: {detail}; fix: pass an episodes.jsonl that `godhs bench search` wrote"
    )]
    Record {
        /// The file.
        path: PathBuf,
        /// The line (from 1).
        line: usize,
        /// What is wrong.
        detail: String,
    },
    /// The same episode and strategy twice in one run.
    #[error("{path}:{line}: {key} appears twice; fix: compare single runs, not joined files")]
    Duplicate {
        /// The file.
        path: PathBuf,
        /// The line of the second.
        line: usize,
        /// The episode and strategy.
        key: String,
    },
    /// The runs hold different episodes.
    #[error("the runs hold different episodes ({only_a} only in A, {only_b} only in B; e.g. {examples}); fix: run B with `--episodes A/targets.jsonl`, or compare runs of the same houses, seed and targets per house")]
    EpisodesDiffer {
        /// Episodes only in A.
        only_a: usize,
        /// Episodes only in B.
        only_b: usize,
        /// A few of them.
        examples: String,
    },
    /// No strategy is in both runs.
    #[error("no strategy is in both runs (A: {a}; B: {b}); fix: run B with A's --strategies")]
    NoCommonStrategy {
        /// A's strategies.
        a: String,
        /// B's strategies.
        b: String,
    },
    /// A strategy to pair is not in its run.
    #[error("{path} holds no episode of strategy `{strategy}` (it holds: {present}); fix: name one of those")]
    StrategyMissing {
        /// The run's file.
        path: PathBuf,
        /// The strategy asked for.
        strategy: String,
        /// The strategies the run holds (detector presets left off).
        present: String,
    },
    /// A run holds no episode.
    #[error("{path} holds no episode; fix: pass the output of a finished `godhs bench search`")]
    Empty {
        /// The file.
        path: PathBuf,
    },
}

/// One (episode, strategy) of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeResult {
    /// The house's number in the run.
    pub house_no: usize,
    /// The episode's number.
    pub episode: usize,
    /// The target.
    pub target: String,
    /// The strategy's name.
    pub strategy: String,
    /// Whether it ran to an outcome.
    pub ok: bool,
    /// The values of [`METRICS`], in order (NaN where a failed episode has none).
    pub values: [f64; METRICS.len()],
}

/// A run read from its folder.
#[derive(Debug, Clone)]
pub struct Run {
    /// Where it was read from.
    pub path: PathBuf,
    /// The revision its records name (the first record's): the binary's where recorded, else the
    /// work tree's.
    pub git: String,
    /// Its episode records (houses that did not load hold no episode and are left out).
    pub results: Vec<EpisodeResult>,
}

fn values(m: Option<&Value>) -> Option<[f64; METRICS.len()]> {
    let m = m?;
    let num = |v: Option<&Value>| v.and_then(Value::as_f64);
    let success = m.get("success")?.as_bool()?;
    let time = |k: &str| num(m.get("time").and_then(|t| t.get(k)));
    let total_s = time("total_s")?;
    Some([
        num(m.get("osr"))?,
        num(m.get("r_r"))?,
        num(m.get("r_c"))?,
        num(m.get("r_i"))?,
        f64::from(u8::from(success)),
        num(m.get("spl"))?,
        num(m.get("base_path_m"))?,
        total_s,
        total_s - time("reasoning_s")?,
        num(m.get("reasoner_calls"))?,
    ])
}

/// Reads a run: a `godhs bench search --out` folder (its `episodes.jsonl`) or the file itself.
pub fn read_run(path: &Path) -> Result<Run, CompareError> {
    let file = if path.is_dir() { path.join("episodes.jsonl") } else { path.to_path_buf() };
    if file.extension().is_some_and(|e| e == "gz") {
        return Err(CompareError::Gzipped { path: file });
    }
    let text = std::fs::read_to_string(&file)
        .map_err(|source| CompareError::Read { path: file.clone(), source })?;
    let mut results = Vec::new();
    let mut seen = BTreeSet::new();
    let mut git = String::new();
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |detail: String| CompareError::Record { path: file.clone(), line: k + 1, detail };
        let v: Value = serde_json::from_str(line).map_err(|e| bad(format!("not JSON ({e})")))?;
        let field = |name: &str| v.get(name).ok_or_else(|| bad(format!("no `{name}`")));
        let uint = |name: &str| {
            field(name)?
                .as_u64()
                .map(|n| n as usize)
                .ok_or_else(|| bad(format!("`{name}` is not a count")))
        };
        let text_of = |name: &str| {
            field(name)?
                .as_str()
                .map(str::to_owned)
                .ok_or_else(|| bad(format!("`{name}` is not text")))
        };
        if git.is_empty() {
            // The binary's revision where the record has it (it made the figures), else the
            // work tree's.
            let build = v.pointer("/provenance/build").and_then(Value::as_str);
            if let Some(g) = build.or_else(|| v.pointer("/provenance/git").and_then(Value::as_str))
            {
                git = g.to_owned();
            }
        }
        let target = text_of("target")?;
        if target.is_empty() {
            continue; // a house that did not load: no episode
        }
        let ok = text_of("status")? == "ok";
        let vals = match (ok, values(v.get("metrics"))) {
            (true, Some(vals)) => vals,
            (true, None) => return Err(bad("an `ok` record without complete `metrics`".into())),
            (false, _) => {
                let mut vals = [f64::NAN; METRICS.len()];
                vals[..6].copy_from_slice(&crate::summary::NOT_FOUND);
                vals
            }
        };
        let r = EpisodeResult {
            house_no: uint("house_no")?,
            episode: uint("episode")?,
            target,
            // A sweep's records pair per strategy and detector preset.
            strategy: with_preset(&text_of("strategy")?, v.get("noise").and_then(Value::as_str)),
            ok,
            values: vals,
        };
        let key = (r.house_no, r.episode, r.target.clone(), r.strategy.clone());
        if !seen.insert(key) {
            return Err(CompareError::Duplicate {
                path: file.clone(),
                line: k + 1,
                key: format!(
                    "house {} episode {} ({}), {}",
                    r.house_no, r.episode, r.target, r.strategy
                ),
            });
        }
        results.push(r);
    }
    if results.is_empty() {
        return Err(CompareError::Empty { path: file });
    }
    Ok(Run { path: file, git, results })
}

/// One metric of one strategy, B against A.
#[derive(Debug, Clone, Serialize)]
pub struct MetricDiff {
    /// The metric.
    pub metric: &'static str,
    /// Whether lower is better.
    pub lower_is_better: bool,
    /// Episodes compared.
    pub pairs: usize,
    /// A's mean over them.
    pub mean_a: f64,
    /// B's mean over them.
    pub mean_b: f64,
    /// `B - A` per episode: mean and 95% house-clustered interval.
    pub diff: Estimate,
    /// Episodes where B is better.
    pub better: usize,
    /// Episodes where B is worse.
    pub worse: usize,
    /// Episodes where they are equal.
    pub equal: usize,
    /// Two-sided exact sign test over the unequal episodes.
    pub sign_p: f64,
}

/// One strategy, B against A.
#[derive(Debug, Clone, Serialize)]
pub struct StrategyDiff {
    /// The strategy.
    pub strategy: String,
    /// Episodes.
    pub episodes: usize,
    /// Of those, failed in A.
    pub failed_a: usize,
    /// Of those, failed in B.
    pub failed_b: usize,
    /// Every metric.
    pub metrics: Vec<MetricDiff>,
}

/// The comparison (`--json`).
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Run A's file and git revision.
    pub a: (String, String),
    /// Run B's file and git revision.
    pub b: (String, String),
    /// Houses with episodes.
    pub houses: usize,
    /// Episodes (house, episode, target).
    pub episodes: usize,
    /// Strategies in both, compared.
    pub strategies: Vec<StrategyDiff>,
    /// Strategies in one run only, left out.
    pub left_out: Vec<String>,
}

/// The two-sided exact sign test: `min(1, 2 P(X <= min(better, worse)))` for
/// `X ~ Binomial(better + worse, 1/2)`; 1 when nothing differs.
pub fn sign_test(better: usize, worse: usize) -> f64 {
    let n = better + worse;
    if n == 0 {
        return 1.0;
    }
    let k = better.min(worse);
    let ln2n = n as f64 * std::f64::consts::LN_2;
    let mut ln_c = 0.0; // ln C(n, 0)
    let mut tail = 0.0;
    for i in 0..=k {
        if i > 0 {
            ln_c += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        tail += (ln_c - ln2n).exp();
    }
    (2.0 * tail).min(1.0)
}

type EpisodeKey = (usize, usize, String);

/// The name a record's strategy pairs under: `godhs-plus (harsh)` under a noisy preset, the
/// strategy alone under the perfect detector. [`split_preset`] takes it apart again.
fn with_preset(strategy: &str, noise: Option<&str>) -> String {
    match noise {
        Some(n) if n != "none" => format!("{strategy} ({n})"),
        _ => strategy.to_owned(),
    }
}

/// A [`with_preset`] name's strategy and preset: `"godhs-plus (harsh)"` is `("godhs-plus",
/// " (harsh)")`.
fn split_preset(strategy: &str) -> (&str, &str) {
    match strategy.find(" (") {
        Some(k) if strategy.ends_with(')') => strategy.split_at(k),
        _ => (strategy, ""),
    }
}

/// Strategy `x` of run `a` and strategy `y` of run `b` as two runs of one strategy named `y - x`
/// (under each detector preset apart), for [`compare`]: the two strategies paired episode by
/// episode. `a` and `b` may be the same run.
pub fn pair_strategies(a: &Run, b: &Run, x: &str, y: &str) -> Result<(Run, Run), CompareError> {
    let only = |r: &Run, s: &str| -> Result<Run, CompareError> {
        let results: Vec<EpisodeResult> = r
            .results
            .iter()
            .filter(|e| split_preset(&e.strategy).0 == s)
            .map(|e| {
                let preset = split_preset(&e.strategy).1;
                EpisodeResult { strategy: format!("{y} - {x}{preset}"), ..e.clone() }
            })
            .collect();
        if results.is_empty() {
            let mut present: Vec<&str> =
                r.results.iter().map(|e| split_preset(&e.strategy).0).collect();
            present.sort_unstable();
            present.dedup();
            return Err(CompareError::StrategyMissing {
                path: r.path.clone(),
                strategy: s.to_owned(),
                present: present.join(", "),
            });
        }
        Ok(Run { results, ..r.clone() })
    };
    Ok((only(a, x)?, only(b, y)?))
}

/// Compares run B against run A.
pub fn compare(a: &Run, b: &Run, seed: u64) -> Result<Comparison, CompareError> {
    let episodes = |r: &Run| -> BTreeSet<EpisodeKey> {
        r.results.iter().map(|x| (x.house_no, x.episode, x.target.clone())).collect()
    };
    let (ea, eb) = (episodes(a), episodes(b));
    if ea != eb {
        let only_a: Vec<&EpisodeKey> = ea.difference(&eb).collect();
        let only_b: Vec<&EpisodeKey> = eb.difference(&ea).collect();
        let show = |side: &str, ks: &[&EpisodeKey]| {
            ks.iter()
                .take(3)
                .map(|(h, e, t)| format!("{side}: house {h} episode {e} ({t})"))
                .collect::<Vec<_>>()
        };
        let mut examples = show("A", &only_a);
        examples.extend(show("B", &only_b));
        return Err(CompareError::EpisodesDiffer {
            only_a: only_a.len(),
            only_b: only_b.len(),
            examples: examples.join("; "),
        });
    }
    let strategies = |r: &Run| -> Vec<String> {
        let mut s: Vec<String> = Vec::new();
        for x in &r.results {
            if !s.contains(&x.strategy) {
                s.push(x.strategy.clone());
            }
        }
        s
    };
    let (sa, sb) = (strategies(a), strategies(b));
    let common: Vec<String> = sa.iter().filter(|s| sb.contains(s)).cloned().collect();
    if common.is_empty() {
        return Err(CompareError::NoCommonStrategy { a: sa.join(", "), b: sb.join(", ") });
    }
    let left_out: Vec<String> =
        sa.iter().chain(&sb).filter(|s| !common.contains(s)).cloned().collect();
    let index = |r: &Run| -> BTreeMap<(EpisodeKey, String), EpisodeResult> {
        r.results
            .iter()
            .map(|x| (((x.house_no, x.episode, x.target.clone()), x.strategy.clone()), x.clone()))
            .collect()
    };
    let (ia, ib) = (index(a), index(b));
    let mut out = Vec::new();
    for (si, strategy) in common.iter().enumerate() {
        // Both runs hold every episode, but a strategy may be missing on some (a run cut short).
        let pairs: Vec<(&EpisodeResult, &EpisodeResult)> = ea
            .iter()
            .filter_map(|e| {
                let k = (e.clone(), strategy.clone());
                Some((ia.get(&k)?, ib.get(&k)?))
            })
            .collect();
        let metrics = METRICS
            .iter()
            .enumerate()
            .map(|(mi, &(metric, lower_is_better, _))| {
                let mut diffs = Vec::new();
                let (mut sum_a, mut sum_b, mut n) = (0.0, 0.0, 0usize);
                let (mut better, mut worse, mut equal) = (0, 0, 0);
                for (x, y) in &pairs {
                    let (va, vb) = (x.values[mi], y.values[mi]);
                    if !va.is_finite() || !vb.is_finite() {
                        continue;
                    }
                    let d = vb - va;
                    diffs.push((x.house_no, d));
                    sum_a += va;
                    sum_b += vb;
                    n += 1;
                    if d.abs() <= EQUAL_WITHIN {
                        equal += 1;
                    } else if (d < 0.0) == lower_is_better {
                        better += 1;
                    } else {
                        worse += 1;
                    }
                }
                let k = seed ^ ((si as u64 + 1) << 8) ^ (mi as u64 + 1);
                MetricDiff {
                    metric,
                    lower_is_better,
                    pairs: n,
                    mean_a: if n > 0 { sum_a / n as f64 } else { 0.0 },
                    mean_b: if n > 0 { sum_b / n as f64 } else { 0.0 },
                    diff: clustered_by_house(diffs, k),
                    better,
                    worse,
                    equal,
                    sign_p: sign_test(better, worse),
                }
            })
            .collect();
        out.push(StrategyDiff {
            strategy: strategy.clone(),
            episodes: pairs.len(),
            failed_a: pairs.iter().filter(|(x, _)| !x.ok).count(),
            failed_b: pairs.iter().filter(|(_, y)| !y.ok).count(),
            metrics,
        });
    }
    let houses: BTreeSet<usize> = ea.iter().map(|(h, _, _)| *h).collect();
    Ok(Comparison {
        a: (a.path.display().to_string(), a.git.clone()),
        b: (b.path.display().to_string(), b.git.clone()),
        houses: houses.len(),
        episodes: ea.len(),
        strategies: out,
        left_out,
    })
}

/// A p-value as text: three decimals, or two significant digits below 0.001.
fn p_value(p: f64) -> String {
    if p < 1e-3 {
        format!("{p:.1e}")
    } else {
        format!("{p:.3}")
    }
}

/// The comparison as Markdown: one table per strategy.
pub fn comparison_markdown(c: &Comparison) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "# Paired comparison: B - A\n");
    let _ = writeln!(o, "- A: {} (git {})", c.a.0, c.a.1);
    let _ = writeln!(o, "- B: {} (git {})", c.b.0, c.b.1);
    let _ = writeln!(
        o,
        "- {} episodes in {} houses, matched by house, episode, target and strategy. Rates in percent. Interval: 95% bootstrap, houses resampled with their episodes. Sign test: two-sided, exact, over the unequal episodes. Failed episodes count as not found in the rates; path, time and calls are over the episodes both runs completed.",
        c.episodes, c.houses
    );
    if !c.left_out.is_empty() {
        let _ = writeln!(o, "- In one run only, left out: {}", c.left_out.join(", "));
    }
    for s in &c.strategies {
        let _ = writeln!(
            o,
            "\n## {} ({} episodes; failed: A {}, B {})\n",
            s.strategy, s.episodes, s.failed_a, s.failed_b
        );
        let _ = writeln!(o, "| metric | A | B | B - A [95%] | better | worse | equal | sign p |");
        let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|---:|---:|");
        for m in &s.metrics {
            let k = if matches!(m.metric, "osr" | "r_r" | "r_c" | "r_i" | "success") {
                100.0
            } else {
                1.0
            };
            let d = m.diff.scaled(k);
            let _ = writeln!(
                o,
                "| {}{} | {:.3} | {:.3} | {:+.3} [{:+.3}, {:+.3}] | {} | {} | {} | {} |",
                m.metric,
                if m.lower_is_better { "" } else { " (higher is better)" },
                m.mean_a * k,
                m.mean_b * k,
                d.mean,
                d.lo,
                d.hi,
                m.better,
                m.worse,
                m.equal,
                p_value(m.sign_p)
            );
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(house_no: usize, strategy: &str, osr: f64) -> EpisodeResult {
        let mut values = [0.0; METRICS.len()];
        values[0] = osr;
        EpisodeResult {
            house_no,
            episode: house_no,
            target: "Mug".into(),
            strategy: strategy.into(),
            ok: true,
            values,
        }
    }

    #[test]
    fn two_strategies_of_one_run_pair_episode_by_episode_under_each_preset() {
        let run = Run {
            path: "run/episodes.jsonl".into(),
            git: "abc".into(),
            results: vec![
                result(0, "godhs", 0.2),
                result(0, "godhs-plus", 0.1),
                result(0, "godhs (harsh)", 0.5),
                result(0, "godhs-plus (harsh)", 0.6),
                result(1, "godhs", 0.3),
                result(1, "godhs-plus", 0.3),
                result(1, "godhs (harsh)", 0.4),
                result(1, "godhs-plus (harsh)", 0.4),
                result(0, "coverage", 0.9),
                result(1, "coverage", 0.9),
            ],
        };
        let (a, b) = pair_strategies(&run, &run, "godhs", "godhs-plus").unwrap();
        let c = compare(&a, &b, 0).unwrap();
        let names: Vec<&str> = c.strategies.iter().map(|s| s.strategy.as_str()).collect();
        assert_eq!(names, ["godhs-plus - godhs", "godhs-plus - godhs (harsh)"]);
        let osr = &c.strategies[0].metrics[0];
        assert_eq!((osr.better, osr.worse, osr.equal), (1, 0, 1));
        assert!((osr.mean_a - 0.25).abs() < 1e-12 && (osr.mean_b - 0.2).abs() < 1e-12);
        let harsh = &c.strategies[1].metrics[0];
        assert_eq!((harsh.better, harsh.worse, harsh.equal), (0, 1, 1));
        assert!(c.left_out.is_empty(), "coverage is not part of the pair");
        let e = pair_strategies(&run, &run, "godhs", "oracle").unwrap_err().to_string();
        assert!(e.contains("`oracle`") && e.contains("coverage, godhs, godhs-plus"), "{e}");
        assert!(e.contains("fix:"), "{e}");
    }

    #[test]
    fn a_preset_name_splits_back_into_its_strategy_and_preset() {
        for (name, noise) in
            [("godhs-plus", Some("harsh")), ("godhs", Some("none")), ("oracle", None)]
        {
            let label = with_preset(name, noise);
            let preset = noise.filter(|n| *n != "none").map(|n| format!(" ({n})"));
            assert_eq!(split_preset(&label), (name, preset.as_deref().unwrap_or("")));
        }
    }

    #[test]
    fn gzipped_records_are_refused_with_the_command_that_opens_them() {
        let e = read_run(Path::new("docs/results/units-val/episodes.jsonl.gz")).unwrap_err();
        let e = e.to_string();
        assert!(e.contains("gunzip -k docs/results/units-val/episodes.jsonl.gz"), "{e}");
    }

    #[test]
    fn the_sign_test_matches_hand_computed_binomials() {
        assert_eq!(sign_test(0, 0), 1.0);
        // 5 better, 0 worse: 2 / 32.
        assert!((sign_test(5, 0) - 0.0625).abs() < 1e-12);
        // 8 against 2: 2 (1 + 10 + 45) / 1024.
        assert!((sign_test(2, 8) - 112.0 / 1024.0).abs() < 1e-12);
        assert_eq!(sign_test(3, 3), 1.0);
        // Large counts stay finite and tiny.
        let p = sign_test(2000, 1000);
        assert!(p > 0.0 && p < 1e-50, "{p}");
    }
}

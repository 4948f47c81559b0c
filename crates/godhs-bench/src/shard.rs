//! Splitting a search benchmark across machines and joining the parts.
//!
//! A shard `K/N` (1 <= K <= N) runs the houses whose position in the run's house list is
//! `K - 1` modulo `N`: whole houses, so a house is explored once, and interleaved, so that the
//! shards get houses of every size. A house keeps its number and its episodes their numbers,
//! seeds and targets, so the union of the N shards is the run without `--shard`, episode by
//! episode (only wall times differ). The machines are scheduled by whatever the user has (a
//! Slurm job array, a Kubernetes Indexed Job: `docs/sharding.md`); nothing here schedules.
//!
//! [`merge_shards`] reads the shards' `episodes.jsonl` and checks that they belong together
//! before joining them: every record's provenance equal but for the shard (seed, git revision,
//! reasoner, budgets, targets per house, ablations), the same strategies in the same order, each
//! of `1/N .. N/N` present once, and no episode in two shards.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use godhs_search::Strategy;
use serde_json::Value;

use crate::search::{HouseJob, Provenance, Record};

/// The K-th of N parts of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which part, from 1.
    pub k: usize,
    /// How many parts.
    pub n: usize,
}

impl Shard {
    /// Parses `K/N` with `1 <= K <= N`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let fix = "give K/N with 1 <= K <= N, for example --shard 2/8";
        let (k, n) = s.split_once('/').ok_or_else(|| format!("`{s}` is not K/N; {fix}"))?;
        let num =
            |t: &str| t.trim().parse::<usize>().map_err(|_| format!("`{s}` is not K/N; {fix}"));
        let (k, n) = (num(k)?, num(n)?);
        if n == 0 || k == 0 || k > n {
            return Err(format!("`{s}`: K must be between 1 and N, and N at least 1; {fix}"));
        }
        Ok(Shard { k, n })
    }

    /// This shard's houses of a run's house list (module docs).
    pub fn select(self, jobs: Vec<HouseJob>) -> Vec<HouseJob> {
        jobs.into_iter()
            .enumerate()
            .filter(|(i, _)| i % self.n == self.k - 1)
            .map(|(_, j)| j)
            .collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A shard's file could not be read.
    #[error("cannot read {}: {message}; fix: pass folders that `godhs bench search --shard K/N --out DIR` wrote", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the system said.
        message: String,
    },
    /// A line is not a record.
    #[error("{}:{line}: {detail}; fix: pass episodes.jsonl files that `godhs bench search` wrote", path.display())]
    Record {
        /// The file.
        path: PathBuf,
        /// The line, from 1.
        line: usize,
        /// What is wrong.
        detail: String,
    },
    /// The shards differ in something other than the shard.
    #[error("{} and {} differ in {what}; fix: merge shards of one run (the same command, revision and flags, only --shard differing)", a.display(), b.display())]
    Differ {
        /// The first shard.
        a: PathBuf,
        /// The shard that differs.
        b: PathBuf,
        /// What differs.
        what: String,
    },
    /// Not every shard is there, or one is there twice.
    #[error("{detail}; fix: pass the output folder of each of the N shards once")]
    Shards {
        /// Which are missing or repeated.
        detail: String,
    },
    /// An episode is in two shards.
    #[error("{key} is in both {} and {}; fix: merge shards of one run", a.display(), b.display())]
    Overlap {
        /// The episode and strategy.
        key: String,
        /// One shard.
        a: PathBuf,
        /// The other.
        b: PathBuf,
    },
}

/// Shards joined into one run.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The run's provenance (no shard).
    pub provenance: Provenance,
    /// The same as JSON, as every record line carries it.
    pub provenance_json: Value,
    /// Strategies in table order.
    pub strategies: Vec<Strategy>,
    /// Every record, by house, episode and strategy order.
    pub records: Vec<Record>,
    /// The shards' wall times added up, seconds (their `summary.json`; 0 where missing).
    pub wall_s: f64,
}

struct ShardRun {
    dir: PathBuf,
    shard: Shard,
    provenance: Value,
    strategies: Vec<Strategy>,
    records: Vec<Record>,
    wall_s: f64,
}

/// A run's records as `godhs bench search` wrote them (its folder or its `episodes.jsonl`): the
/// provenance every line carries (checked equal), the strategies in table order, the records and
/// the run's wall time (from its `summary.json`, 0 where missing). The same reading as a
/// shard's, for re-summarising a whole run (`godhs bench summarize`).
pub fn read_run_records(dir: &Path) -> Result<Merged, MergeError> {
    let r = read_records(dir)?;
    let provenance = serde_json::from_value(r.provenance.clone()).map_err(|e| {
        MergeError::Record { path: r.file.clone(), line: 1, detail: format!("provenance ({e})") }
    })?;
    Ok(Merged {
        provenance,
        provenance_json: r.provenance,
        strategies: r.strategies,
        records: r.records,
        wall_s: r.wall_s,
    })
}

struct RunRecords {
    file: PathBuf,
    provenance: Value,
    strategies: Vec<Strategy>,
    records: Vec<Record>,
    wall_s: f64,
}

fn read_records(dir: &Path) -> Result<RunRecords, MergeError> {
    let file = if dir.is_dir() { dir.join("episodes.jsonl") } else { dir.to_path_buf() };
    let text = std::fs::read_to_string(&file)
        .map_err(|e| MergeError::Read { path: file.clone(), message: e.to_string() })?;
    let mut provenance: Option<Value> = None;
    let mut records = Vec::new();
    let mut strategies: Vec<Strategy> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |detail: String| MergeError::Record { path: file.clone(), line: i + 1, detail };
        let mut v: Value =
            serde_json::from_str(line).map_err(|e| bad(format!("not JSON ({e})")))?;
        let p = v
            .as_object_mut()
            .and_then(|o| o.remove("provenance"))
            .ok_or_else(|| bad("no `provenance`".into()))?;
        match &provenance {
            None => provenance = Some(p),
            Some(first) if *first != p => {
                return Err(bad("its provenance differs from the first line's".into()))
            }
            Some(_) => {}
        }
        let r: Record =
            serde_json::from_value(v).map_err(|e| bad(format!("not a record ({e})")))?;
        if !strategies.contains(&r.strategy) {
            strategies.push(r.strategy);
        }
        records.push(r);
    }
    let provenance = provenance.ok_or_else(|| MergeError::Record {
        path: file.clone(),
        line: 0,
        detail: "no records".into(),
    })?;
    let summary = file.with_file_name("summary.json");
    let wall_s = std::fs::read_to_string(summary)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .and_then(|v| v.get("wall_s").and_then(Value::as_f64))
        .unwrap_or(0.0);
    Ok(RunRecords { file, provenance, strategies, records, wall_s })
}

fn read_shard(dir: &Path) -> Result<ShardRun, MergeError> {
    let RunRecords { file, provenance, strategies, records, wall_s } = read_records(dir)?;
    let shard = provenance
        .get("shard")
        .and_then(Value::as_str)
        .ok_or_else(|| MergeError::Record {
            path: file.clone(),
            line: 1,
            detail: "not a shard (its provenance names none: it was run without --shard)".into(),
        })
        .and_then(|s| {
            Shard::parse(s).map_err(|e| MergeError::Record {
                path: file.clone(),
                line: 1,
                detail: format!("shard {e}"),
            })
        })?;
    Ok(ShardRun { dir: dir.to_path_buf(), shard, provenance, strategies, records, wall_s })
}

/// The fields of two provenances that differ, the shard aside.
fn differences(a: &Value, b: &Value) -> Vec<String> {
    let keys: BTreeSet<&String> = a
        .as_object()
        .into_iter()
        .chain(b.as_object())
        .flat_map(|o| o.keys())
        .filter(|k| k.as_str() != "shard")
        .collect();
    keys.into_iter()
        .filter(|k| a.get(k.as_str()) != b.get(k.as_str()))
        .map(|k| {
            let show = |v: &Value, k: &str| v.get(k).map_or("nothing".to_owned(), Value::to_string);
            format!("{k} ({} against {})", show(a, k), show(b, k))
        })
        .collect()
}

/// Joins the output folders (or `episodes.jsonl` files) of the N shards of one run.
pub fn merge_shards(dirs: &[PathBuf]) -> Result<Merged, MergeError> {
    let runs: Vec<ShardRun> = dirs.iter().map(|d| read_shard(d)).collect::<Result<_, _>>()?;
    let Some(first) = runs.first() else {
        return Err(MergeError::Shards { detail: "no shard given".into() });
    };
    for r in &runs[1..] {
        let diff = differences(&first.provenance, &r.provenance);
        if !diff.is_empty() {
            return Err(MergeError::Differ {
                a: first.dir.clone(),
                b: r.dir.clone(),
                what: diff.join(", "),
            });
        }
        if r.shard.n != first.shard.n {
            return Err(MergeError::Differ {
                a: first.dir.clone(),
                b: r.dir.clone(),
                what: format!("the number of shards ({} against {})", first.shard, r.shard),
            });
        }
        if r.strategies != first.strategies {
            let names = |s: &[Strategy]| s.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(",");
            return Err(MergeError::Differ {
                a: first.dir.clone(),
                b: r.dir.clone(),
                what: format!(
                    "strategies ({} against {})",
                    names(&first.strategies),
                    names(&r.strategies)
                ),
            });
        }
    }
    let n = first.shard.n;
    let mut seen: BTreeMap<usize, &Path> = BTreeMap::new();
    for r in &runs {
        if let Some(other) = seen.insert(r.shard.k, &r.dir) {
            return Err(MergeError::Shards {
                detail: format!(
                    "shard {} is given twice ({} and {})",
                    r.shard,
                    other.display(),
                    r.dir.display()
                ),
            });
        }
    }
    let missing: Vec<String> =
        (1..=n).filter(|k| !seen.contains_key(k)).map(|k| format!("{k}/{n}")).collect();
    if !missing.is_empty() {
        return Err(MergeError::Shards {
            detail: format!("shard {} is missing", missing.join(", ")),
        });
    }
    let strategies = first.strategies.clone();
    let order = |s: Strategy| strategies.iter().position(|x| *x == s).unwrap_or(usize::MAX);
    let mut owner: BTreeMap<(usize, usize, usize), &Path> = BTreeMap::new();
    let mut records = Vec::new();
    for r in &runs {
        for rec in &r.records {
            let key = (rec.episode.house_no, rec.episode.episode, order(rec.strategy));
            if let Some(other) = owner.insert(key, &r.dir) {
                return Err(MergeError::Overlap {
                    key: format!(
                        "house {} episode {} ({})",
                        rec.episode.house_no,
                        rec.episode.episode,
                        rec.strategy.as_str()
                    ),
                    a: other.to_path_buf(),
                    b: r.dir.clone(),
                });
            }
            records.push(rec.clone());
        }
    }
    records.sort_by_key(|r| (r.episode.house_no, r.episode.episode, order(r.strategy)));
    let mut provenance_json = first.provenance.clone();
    if let Some(o) = provenance_json.as_object_mut() {
        o.remove("shard");
    }
    let provenance: Provenance = serde_json::from_value(provenance_json.clone()).map_err(|e| {
        MergeError::Record { path: first.dir.clone(), line: 1, detail: format!("provenance ({e})") }
    })?;
    Ok(Merged {
        provenance,
        provenance_json,
        strategies,
        records,
        wall_s: runs.iter().map(|r| r.wall_s).sum(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_specs_parse_or_say_what_is_wrong() {
        assert_eq!(Shard::parse("2/8"), Ok(Shard { k: 2, n: 8 }));
        assert_eq!(Shard::parse("1/1"), Ok(Shard { k: 1, n: 1 }));
        for bad in ["3/2", "0/0", "0/3", "a/b", "2", "/", "1/-1", ""] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains("K/N") || e.contains("between 1 and N"), "{bad}: {e}");
        }
    }

    #[test]
    fn shards_split_the_houses_disjointly_and_cover_them() {
        let job = |n: usize| HouseJob {
            house: crate::episodes::HouseRef { source: PathBuf::from("h.jsonl"), index: n },
            house_no: n,
            given: None,
            first_episode: n * 5,
        };
        let all: Vec<HouseJob> = (0..10).map(job).collect();
        let mut got: Vec<usize> = Vec::new();
        for k in 1..=3 {
            let part = Shard { k, n: 3 }.select(all.clone());
            assert!(part.iter().all(|j| j.house_no % 3 == k - 1));
            got.extend(part.iter().map(|j| j.house_no));
        }
        got.sort_unstable();
        assert_eq!(got, (0..10).collect::<Vec<_>>());
    }
}

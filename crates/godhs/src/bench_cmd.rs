//! `godhs bench ...`: benchmarks.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use godhs_bench::{
    bench_scene, planner_checks, planner_markdown, summarize_planner, FeatureResult,
};
use godhs_plan::PlanConfig;
use godhs_scene::{import_house, AssetDatabase};
use godhs_scene::{load_scene, Scene};

use crate::{write_output, InputError};

#[derive(Debug, Args)]
pub(crate) struct PlannerArgs {
    /// Scenes: native JSON files, and/or ProcTHOR JSONL files (then --assets; the first --limit
    /// houses of each are used). Default: examples/flat.json.
    #[arg(long, num_args = 1..)]
    pub scenes: Vec<PathBuf>,
    /// Houses taken from each JSONL.
    #[arg(long, default_value_t = 10)]
    pub limit: usize,
    /// The ProcTHOR asset database (for JSONL scenes).
    #[arg(long)]
    pub assets: Option<PathBuf>,
    /// Seed of the simulator.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write one JSON line per carrier feature to this file.
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// Check the planner's target figures after the table; exit 1 when one is missed.
    #[arg(long)]
    pub check: bool,
    /// Plan as the planner did before whole-arm collision checking (no arm collision checks,
    /// its rounds and chassis tries), to measure what the checks cost.
    #[arg(long)]
    pub no_arm_collisions: bool,
}

fn load_all(args: &PlannerArgs) -> Result<Vec<Scene>> {
    let paths = if args.scenes.is_empty() {
        vec![PathBuf::from("examples/flat.json")]
    } else {
        args.scenes.clone()
    };
    let mut scenes = Vec::new();
    let mut db: Option<AssetDatabase> = None;
    for p in &paths {
        if p.extension().is_some_and(|e| e == "jsonl") {
            if db.is_none() {
                let Some(a) = &args.assets else {
                    eprintln!("error: {} is a ProcTHOR JSONL; pass the asset database with --assets (e.g. ../shared/data/procthor/asset-database.json)", p.display());
                    return Err(InputError.into());
                };
                db = Some(AssetDatabase::load(a)?);
            }
            let db = db.as_ref().expect("loaded above");
            for index in 0..args.limit {
                match import_house(p, index, db) {
                    Ok((scene, _, _)) => scenes.push(scene),
                    Err(e) if index > 0 && e.to_string().contains("there is no house at index") => {
                        break
                    }
                    Err(e) => return Err(e.into()),
                }
            }
        } else {
            scenes.push(load_scene(p)?);
        }
    }
    Ok(scenes)
}

pub(crate) fn planner(args: &PlannerArgs) -> Result<ExitCode> {
    let scenes = load_all(args)?;
    let n = scenes.len();
    let mut all: Vec<FeatureResult> = Vec::new();
    let config = if args.no_arm_collisions {
        PlanConfig::without_arm_collisions()
    } else {
        PlanConfig::default()
    };
    for scene in scenes {
        let name = scene.name().to_owned();
        match bench_scene(scene, config, args.seed) {
            Ok(r) => all.extend(r),
            Err(e) => eprintln!("warning: {name} skipped: {e}"),
        }
    }
    if let Some(path) = &args.results {
        let mut text = String::new();
        for r in &all {
            text.push_str(&serde_json::to_string(r)?);
            text.push('\n');
        }
        write_output(Some(path), &text)?;
    }
    let summary = summarize_planner(&all, n, config.arm_collisions);
    if args.json {
        write_output(None, &format!("{:#}\n", serde_json::to_value(&summary)?))?;
    } else {
        write_output(None, &planner_markdown(&summary))?;
    }
    if args.check {
        let results = planner_checks(&summary);
        let mut text = String::from("\ntargets:\n");
        for (what, ok) in &results {
            text.push_str(&format!("  [{}] {what}\n", if *ok { "met" } else { "MISSED" }));
        }
        eprint!("{text}");
        if results.iter().any(|(_, ok)| !ok) {
            return Ok(ExitCode::from(1));
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, Args)]
pub(crate) struct CompareArgs {
    /// Run A: a `godhs bench search --out` folder, or its episodes.jsonl.
    pub a: PathBuf,
    /// Run B, compared against A (differences are B - A).
    pub b: PathBuf,
    /// Seed of the bootstrap.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
    /// Pair two strategies instead of two versions: this strategy of run A against
    /// --strategy-b of run B (A and B may be the same folder), under each detector preset.
    #[arg(long, value_name = "STRATEGY", requires = "strategy_b")]
    pub strategy_a: Option<String>,
    /// The strategy of run B paired against --strategy-a of run A.
    #[arg(long, value_name = "STRATEGY", requires = "strategy_a")]
    pub strategy_b: Option<String>,
}

/// `godhs bench compare A B`.
pub(crate) fn compare(args: &CompareArgs) -> Result<ExitCode> {
    use godhs_bench::{comparison_markdown, read_run};
    let pair = read_run(&args.a)
        .and_then(|a| Ok((a, read_run(&args.b)?)))
        .and_then(|(a, b)| match (&args.strategy_a, &args.strategy_b) {
            (Some(x), Some(y)) => godhs_bench::pair_strategies(&a, &b, x, y),
            _ => Ok((a, b)),
        })
        .and_then(|(a, b)| godhs_bench::compare(&a, &b, args.seed));
    let c = match pair {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return Err(InputError.into());
        }
    };
    if args.json {
        write_output(None, &format!("{:#}\n", serde_json::to_value(&c)?))?;
    } else {
        write_output(None, &comparison_markdown(&c))?;
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, Args)]
pub(crate) struct RequestsArgs {
    /// Corpora to read (`request<TAB>target | target` lines, `#` comments); default: the two
    /// built in (the development corpus and the held-out one).
    #[arg(long = "corpus", value_name = "FILE.tsv")]
    pub corpora: Vec<PathBuf>,
    /// Times each request is parsed for the timing.
    #[arg(long, default_value_t = 100)]
    pub repeat: usize,
}

/// `godhs bench requests`: the share of each corpus parsed as intended, the misses, and the
/// parse time per request (the vocabulary's one-off load reported apart).
pub(crate) fn requests(args: &RequestsArgs) -> Result<ExitCode> {
    use std::time::Instant;
    if args.repeat == 0 {
        return Err(crate::input("--repeat must be at least 1".into()));
    }
    let t = Instant::now();
    let _ = godhs_reason::read_request("orange");
    let load_ms = t.elapsed().as_secs_f64() * 1e3;
    let corpora: Vec<(String, String)> = if args.corpora.is_empty() {
        vec![
            ("built-in development corpus".into(), godhs_reason::REQUEST_CORPUS.into()),
            ("built-in held-out corpus".into(), godhs_reason::REQUEST_CORPUS_HELD_OUT.into()),
        ]
    } else {
        args.corpora
            .iter()
            .map(|p| {
                std::fs::read_to_string(p)
                    .map(|t| (p.display().to_string(), t))
                    .map_err(|e| crate::input(format!("{}: {e}", p.display())))
            })
            .collect::<Result<_, _>>()?
    };
    let mut out = format!("vocabulary loaded in {load_ms:.1} ms (once per process)\n");
    for (name, text) in &corpora {
        let results =
            godhs_reason::read_corpus(text).map_err(|e| crate::input(format!("{name}: {e}")))?;
        let right = results.iter().filter(|r| r.correct()).count();
        let mut times: Vec<f64> = Vec::new();
        for r in &results {
            let t = Instant::now();
            for _ in 0..args.repeat {
                let _ = godhs_reason::read_request(&r.request);
            }
            times.push(t.elapsed().as_secs_f64() * 1e6 / args.repeat as f64);
        }
        times.sort_by(f64::total_cmp);
        let pct = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
        out += &format!(
            "{name}: {right} of {} read as intended ({:.1}%); parse time per request median {:.0} us, p90 {:.0} us, max {:.0} us\n",
            results.len(),
            100.0 * right as f64 / results.len().max(1) as f64,
            pct(0.5),
            pct(0.9),
            pct(1.0)
        );
        for r in results.iter().filter(|r| !r.correct()) {
            out +=
                &format!("  miss: {:?} intended {:?}, read {:?}\n", r.request, r.intended, r.read);
        }
    }
    write_output(None, &out)?;
    Ok(ExitCode::SUCCESS)
}

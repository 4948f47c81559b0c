//! `godhs bench search`: the paper's Table I over many houses (see `godhs_bench::search`).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use godhs_bench::{git_describe, RecordEpisodes, TargetsKind, VisibilityConfig};
use godhs_bench::{
    merge_shards, read_episodes, read_run_records, Episode, HouseRef, Shard, Summary,
};
use godhs_bench::{report_html, report_pictures};
use godhs_bench::{run_benchmark, HouseJob, Message, Provenance, Record, RunOptions};
use godhs_bench::{summarize, summary_csv, summary_markdown};
use godhs_reason::Reasoner;
use godhs_reason::ReasonerSpec;
use godhs_scene::AssetDatabase;
use godhs_search::{SearchConfig, Strategy};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::{input, write_output, SearchReasonerArgs};

#[derive(Debug, Args)]
pub(crate) struct SearchBenchArgs {
    /// Houses: ProcTHOR JSONL files (every house, or the first --limit) and/or native scenes.
    #[arg(long, num_args = 1..)]
    pub houses: Vec<PathBuf>,
    /// The ProcTHOR asset database (default: asset-database.json beside the JSONL).
    #[arg(long)]
    pub assets: Option<PathBuf>,
    /// Houses taken from each JSONL (default: all).
    #[arg(long)]
    pub limit: Option<usize>,
    /// Targets picked per house by the protocol.
    #[arg(long, default_value_t = 5)]
    pub targets_per_house: usize,
    /// What each episode asks for: `label` (one item type, the paper's protocol), `category`
    /// (a WordNet category above an item type present: fruit, tableware, ...; any member found
    /// ends it) or `pairs` (two item types, both to be found in one run). Finds of categories
    /// and pairs are verified (VerifyFind), for every strategy alike.
    #[arg(long, default_value = "label", value_name = "KIND")]
    pub targets: String,
    /// Strategies, comma-separated, in table order (godhs-plus may be added).
    #[arg(long, default_value = "godhs,coverage,random,oracle,flat")]
    pub strategies: String,
    #[command(flatten)]
    pub reasoner: SearchReasonerArgs,
    /// Detector presets, comma-separated: every episode runs with every strategy under each, on
    /// the same exploration (`none,realistic,harsh` is the robustness sweep; see docs/noise.md).
    /// Default: the config file's `detector.preset`, else `none`.
    #[arg(long, value_name = "PRESETS")]
    pub noise: Option<String>,
    #[command(flatten)]
    pub options: crate::search_cmd::SearchOptionArgs,
    /// The run seed (exploration noise, target choice, the Random strategy).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Another draw of the detector's noise on the same episodes (0: the episodes' own draw).
    /// Runs under a few detector seeds say how much a noisy figure owes to one draw.
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub detector_seed: u64,
    /// Rerun exactly the episodes of a targets.jsonl written by an earlier run.
    #[arg(long)]
    pub episodes: Option<PathBuf>,
    /// Where the results go.
    #[arg(long, default_value = "bench-results/search")]
    pub out: PathBuf,
    /// Print summary.json to standard output (instead of summary.md).
    #[arg(long)]
    pub json: bool,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Wall-clock limit per search, seconds; a search that reaches it is a failed episode.
    #[arg(long, default_value_t = 120.0)]
    pub episode_timeout_s: f64,
    /// GODHS keeps the paper's static order (no re-evaluation after failed looks); an ablation,
    /// written in the provenance and the summary.
    #[arg(long)]
    pub no_dynamic: bool,
    /// GODHS leaves a room without searching the carriers ClassifyCarrier left out (the
    /// paper's loop); an ablation, written in the provenance and the summary.
    #[arg(long)]
    pub no_leftovers: bool,
    /// Skip the pictures of chosen episodes in report.html.
    #[arg(long)]
    pub no_pictures: bool,
    /// Skip the visibility bound (whether each episode's target can be seen at all from some
    /// collision-free base pose and arm configuration; the summary then gives success over all
    /// episodes only).
    #[arg(long)]
    pub no_visibility: bool,
    /// Exit 1 when a target figure of the benchmark is missed.
    #[arg(long)]
    pub check: bool,
    /// Run only the K-th of N parts of the house list (houses K-1, K-1+N, ...), for one machine
    /// of a split run; `godhs bench merge` joins the parts.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Record each episode's search as an MCAP file of ROS 2 messages in this folder
    /// (`episode-NNNNN-STRATEGY.mcap`; open them in Foxglove, read them with
    /// `godhs record info`).
    #[arg(long, value_name = "DIR")]
    pub record_episodes: Option<PathBuf>,
    /// The strategies whose episodes `--record-episodes` records, comma-separated (default:
    /// every strategy of the run).
    #[arg(long, requires = "record_episodes")]
    pub record_strategies: Option<String>,
}

#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// The output folders of the shards (each `bench search --shard K/N --out DIR`).
    #[arg(required = true, num_args = 1..)]
    pub shards: Vec<PathBuf>,
    /// Where the joined run goes.
    #[arg(long)]
    pub out: PathBuf,
    /// Print summary.json to standard output (instead of summary.md).
    #[arg(long)]
    pub json: bool,
    /// Exit 1 when a target figure of the benchmark is missed.
    #[arg(long)]
    pub check: bool,
}

/// Houses of a JSONL: its non-blank lines (an unreadable file gives one house that fails).
fn jsonl_houses(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(1, |t| t.lines().filter(|l| !l.trim().is_empty()).count())
}

fn jobs(a: &SearchBenchArgs) -> Result<Vec<HouseJob>> {
    if let Some(path) = &a.episodes {
        let list = read_episodes(path).map_err(|e| input(format!("--episodes: {e}")))?;
        let mut jobs: Vec<HouseJob> = Vec::new();
        for ep in list {
            match jobs.last_mut() {
                Some(j) if j.house == ep.house => j.given.get_or_insert_with(Vec::new).push(ep),
                _ => jobs.push(HouseJob {
                    house: ep.house.clone(),
                    house_no: ep.house_no,
                    first_episode: ep.episode,
                    given: Some(vec![ep]),
                }),
            }
        }
        return Ok(jobs);
    }
    if a.houses.is_empty() {
        return Err(input(
            "--houses is missing: pass a ProcTHOR JSONL (e.g. ../shared/data/procthor/houses-val.jsonl) or scene files".into(),
        ));
    }
    let mut refs = Vec::new();
    for p in &a.houses {
        if p.extension().is_some_and(|e| e == "jsonl") {
            let n = jsonl_houses(p).min(a.limit.unwrap_or(usize::MAX));
            refs.extend((0..n).map(|index| HouseRef { source: p.clone(), index }));
        } else {
            refs.push(HouseRef { source: p.clone(), index: 0 });
        }
    }
    let k = a.targets_per_house;
    Ok(refs
        .into_iter()
        .enumerate()
        .map(|(n, house)| HouseJob { house, house_no: n, given: None, first_episode: n * k })
        .collect())
}

fn assets(a: &SearchBenchArgs, jobs: &[HouseJob]) -> Result<Option<AssetDatabase>> {
    let Some(first) = jobs.iter().find(|j| j.house.is_jsonl()) else { return Ok(None) };
    let path = match &a.assets {
        Some(p) => p.clone(),
        None => {
            let beside = first.house.source.with_file_name("asset-database.json");
            if !beside.exists() {
                return Err(input(format!(
                    "{} is a ProcTHOR JSONL and no asset-database.json lies beside it; pass the asset database with --assets",
                    first.house.source.display()
                )));
            }
            beside
        }
    };
    AssetDatabase::load(&path).map(Some).map_err(|e| input(format!("--assets: {e}")))
}

pub(crate) fn run_bench(a: &SearchBenchArgs) -> Result<ExitCode> {
    let strategies: Vec<Strategy> = a
        .strategies
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(Strategy::parse)
        .collect::<Result<_, _>>()
        .map_err(|e| input(format!("--strategies: {e}")))?;
    if strategies.is_empty() {
        return Err(input("--strategies is empty; e.g. --strategies godhs,coverage".into()));
    }
    if a.targets_per_house == 0 {
        return Err(input("--targets-per-house must be at least 1".into()));
    }
    let Some(targets_kind) = TargetsKind::parse(&a.targets) else {
        return Err(input(format!("--targets {:?}: choose label, category or pairs", a.targets)));
    };
    let timeout_ok = a.episode_timeout_s.is_finite() && a.episode_timeout_s > 0.0;
    if !timeout_ok {
        return Err(input("--episode-timeout-s must be positive".into()));
    }
    if let Some(0) = a.threads {
        return Err(input("--threads must be at least 1".into()));
    }
    let shard = match &a.shard {
        Some(s) => Some(Shard::parse(s).map_err(|e| input(format!("--shard {e}")))?),
        None => None,
    };
    let record_strategies = match &a.record_strategies {
        Some(list) => {
            let chosen: Vec<Strategy> = list
                .split(',')
                .filter(|s| !s.trim().is_empty())
                .map(Strategy::parse)
                .collect::<Result<_, _>>()
                .map_err(|e| input(format!("--record-strategies: {e}")))?;
            if let Some(s) = chosen.iter().find(|s| !strategies.contains(s)) {
                return Err(input(format!(
                    "--record-strategies: {} is not among --strategies {}",
                    s.as_str(),
                    a.strategies
                )));
            }
            chosen
        }
        None => strategies.clone(),
    };
    if let Some(dir) = &a.record_episodes {
        std::fs::create_dir_all(dir).map_err(|e| {
            input(format!(
                "--record-episodes {}: cannot create the folder: {e}\n  fix: give a folder you may write to",
                dir.display()
            ))
        })?;
        let probe = dir.join(".godhs-write-probe");
        std::fs::write(&probe, b"").map_err(|e| {
            input(format!(
                "--record-episodes {}: cannot write there: {e}\n  fix: give a folder you may write to",
                dir.display()
            ))
        })?;
        let _ = std::fs::remove_file(&probe);
    }
    let options = a.options.parse()?;
    let noise = a.reasoner.detectors(a.noise.as_deref())?;
    let (reasoner, spec, reasoning_s) = a.reasoner.build(None)?;
    let cache = if matches!(spec, ReasonerSpec::Replay(_)) { "replay" } else { "off" };
    let jobs = match shard {
        Some(s) => s.select(jobs(a)?),
        None => jobs(a)?,
    };
    let db = assets(a, &jobs)?;
    create_out(&a.out)?;
    if let Some(n) = a.threads {
        // Only the first call in a process sets the global pool; later calls keep it.
        let _ = rayon::ThreadPoolBuilder::new().num_threads(n).build_global();
    }
    let mut base = SearchConfig {
        reasoning_s_per_call: reasoning_s,
        max_wall_s: Some(a.episode_timeout_s),
        dynamic: !a.no_dynamic,
        leftovers: !a.no_leftovers,
        verify_finds: !targets_kind.is_label(),
        ..SearchConfig::default()
    };
    options.apply(&mut base);
    let opts = RunOptions {
        strategies: strategies.clone(),
        targets_per_house: a.targets_per_house,
        targets_kind,
        seed: a.seed,
        search: base.clone(),
        record: a.record_episodes.as_ref().map(|dir| RecordEpisodes {
            dir: dir.clone(),
            strategies: record_strategies.clone(),
            metadata: [
                ("git".to_owned(), git_describe()),
                ("build".to_owned(), godhs_bench::BUILD_REVISION.to_owned()),
                ("godhs_version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
                ("reasoner".to_owned(), reasoner.name().to_owned()),
                ("reasoning_s_per_call".to_owned(), reasoning_s.to_string()),
            ]
            .into_iter()
            .collect(),
        }),
        visibility: (!a.no_visibility).then(VisibilityConfig::default),
        noise: noise.clone(),
        detector_seed: a.detector_seed,
    };
    let mut provenance =
        Provenance::here(a.seed, reasoner.name(), cache, &base, a.targets_per_house);
    provenance.shard = shard.map(|s| s.to_string());
    provenance.targets_kind = targets_kind;
    provenance.detector_seed = (a.detector_seed != 0).then_some(a.detector_seed);
    if !(noise.len() == 1 && noise[0].0 == "none") {
        provenance.noise = noise.clone();
    }
    let total: usize = jobs
        .iter()
        .map(|j| {
            j.given.as_ref().map_or(a.targets_per_house, Vec::len) * strategies.len() * noise.len()
        })
        .sum();
    let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} episodes ({per_sec}, {elapsed} so far, about {eta} left) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let open = |name: &str| -> Result<std::io::BufWriter<std::fs::File>> {
        let p = a.out.join(name);
        Ok(std::io::BufWriter::new(
            std::fs::File::create(&p).with_context(|| format!("cannot write {}", p.display()))?,
        ))
    };
    let mut results = open("episodes.jsonl")?;
    let mut targets = open("targets.jsonl")?;
    let mut records: Vec<Record> = Vec::new();
    let mut written: Option<(usize, usize)> = None;
    let mut io_error: Option<anyhow::Error> = None;
    let t0 = Instant::now();
    let tick = || bar.inc(1);
    let k = a.targets_per_house;
    let n_strategies = strategies.len();
    let provenance_json = serde_json::to_value(&provenance)?;
    run_benchmark(&jobs, db.as_ref(), reasoner.as_ref(), &opts, &tick, |m| match m {
        Message::Record(rec) => {
            let mut line = serde_json::to_value(&*rec).unwrap_or_default();
            line["provenance"] = provenance_json.clone();
            let mut step = || -> Result<()> {
                writeln!(results, "{line}")?;
                let key = (rec.episode.house_no, rec.episode.episode);
                if !rec.episode.target.is_empty() && written != Some(key) {
                    writeln!(targets, "{}", serde_json::to_string::<Episode>(&rec.episode)?)?;
                    written = Some(key);
                }
                Ok(())
            };
            if let Err(e) = step() {
                io_error.get_or_insert(e);
            }
            records.push(*rec);
        }
        Message::Note(note) => bar.println(format!("note: {note}")),
        Message::HouseDone { episodes, .. } => {
            // Whole houses reach the files: a run cut short leaves complete lines.
            if let Err(e) = results.flush().and_then(|()| targets.flush()) {
                io_error.get_or_insert(e.into());
            }
            // The bar assumed K episodes per house; correct for houses with fewer.
            let expected = (k * n_strategies) as u64;
            let got = (episodes.max(1) * n_strategies) as u64;
            if got < expected {
                bar.set_length(bar.length().unwrap_or(0).saturating_sub(expected - got));
            }
        }
    });
    bar.finish_and_clear();
    if let Some(e) = io_error {
        return Err(e.context("writing the episode results"));
    }
    results.flush()?;
    targets.flush()?;
    let wall_s = t0.elapsed().as_secs_f64();
    let summary = summarize(&records, &strategies, provenance, wall_s);
    let pics = if a.no_pictures {
        Vec::new()
    } else {
        report_pictures(&records, &strategies, db.as_ref(), reasoner.as_ref(), &base)
    };
    finish(&a.out, &summary, &pics, a.json, a.check)
}

#[derive(Debug, Args)]
pub(crate) struct SummarizeArgs {
    /// A `bench search` output folder, or its episodes.jsonl.
    pub run: PathBuf,
    /// Where the summary and report go (default: the run's folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print summary.json to standard output (instead of summary.md).
    #[arg(long)]
    pub json: bool,
    /// Exit 1 when a target figure of the benchmark is missed.
    #[arg(long)]
    pub check: bool,
}

/// `godhs bench summarize`: a run's summary written again from its records (the wall time from
/// its summary.json, where there is one; no episode pictures in the report).
pub(crate) fn run_summarize(a: &SummarizeArgs) -> Result<ExitCode> {
    let run = read_run_records(&a.run).map_err(|e| input(e.to_string()))?;
    let out = match &a.out {
        Some(o) => o.clone(),
        None if a.run.is_dir() => a.run.clone(),
        None => a.run.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf),
    };
    create_out(&out)?;
    let summary = summarize(&run.records, &run.strategies, run.provenance, run.wall_s);
    finish(&out, &summary, &[], a.json, a.check)
}

/// Creates the output folder `out` (and its parents).
fn create_out(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create the output folder {}", out.display()))
}

/// Writes the summary (Markdown, CSV, JSON) and the report into `out`, prints the summary, and
/// gives exit status 1 when `check` and a target figure is missed.
fn finish(
    out: &Path,
    summary: &Summary,
    pics: &[godhs_bench::Picture],
    json_out: bool,
    check: bool,
) -> Result<ExitCode> {
    let md = summary_markdown(summary);
    let json = format!("{:#}\n", serde_json::to_value(summary)?);
    write_output(Some(&out.join("summary.md")), &md)?;
    write_output(Some(&out.join("summary.csv")), &summary_csv(summary))?;
    write_output(Some(&out.join("summary.json")), &json)?;
    write_output(Some(&out.join("report.html")), &report_html(summary, pics))?;
    if json_out {
        write_output(None, &json)?;
    } else {
        write_output(None, &md)?;
        eprintln!("results in {}", out.display());
    }
    if check && summary.checks.iter().any(|(_, ok)| !ok) {
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// `godhs bench merge`: the shards' records joined, written as one run's (no pictures in the
/// report: they need the houses and the reasoner; the shards' own reports have theirs).
pub(crate) fn run_merge(a: &MergeArgs) -> Result<ExitCode> {
    let merged = merge_shards(&a.shards).map_err(|e| input(e.to_string()))?;
    create_out(&a.out)?;
    let mut episodes = String::new();
    let mut targets = String::new();
    let mut last: Option<(usize, usize)> = None;
    for rec in &merged.records {
        let mut line = serde_json::to_value(rec)?;
        line["provenance"] = merged.provenance_json.clone();
        episodes.push_str(&format!("{line}\n"));
        let key = (rec.episode.house_no, rec.episode.episode);
        if !rec.episode.target.is_empty() && last != Some(key) {
            targets.push_str(&serde_json::to_string::<Episode>(&rec.episode)?);
            targets.push('\n');
            last = Some(key);
        }
    }
    write_output(Some(&a.out.join("episodes.jsonl")), &episodes)?;
    write_output(Some(&a.out.join("targets.jsonl")), &targets)?;
    let summary =
        summarize(&merged.records, &merged.strategies, merged.provenance.clone(), merged.wall_s);
    finish(&a.out, &summary, &[], a.json, a.check)
}

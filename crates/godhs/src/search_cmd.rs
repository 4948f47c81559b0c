//! `godhs search`: Algorithm 1 (or a baseline) on one scene, with a readable account.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Result;
use clap::Args;
use std::collections::BTreeMap;

use godhs_bench::{
    explore_in_simulator_with, git_describe, search_in_simulator_recorded, SimulatedError,
};
use godhs_reason::{read_request, Reasoner, Target, Transcript};
use godhs_record::Recorder;
use godhs_robot::segment_robot;
use godhs_search::{account, order_goals, search_goals_observed, to_jsonl, SearchConfig, Strategy};

use crate::sim_cmd::load_source;
use crate::{input, write_output, SceneSource, SearchReasonerArgs};

#[derive(Debug, Args)]
pub(crate) struct SearchArgs {
    #[command(flatten)]
    pub source: SceneSource,
    /// What to find, as an exact label (for example `orange` or `cell phone`).
    #[arg(long, required_unless_present = "request", conflicts_with = "request")]
    pub target: Option<String>,
    /// What to find, in words: "the orange", "something to eat", "a mug or a cup", "my keys and
    /// my wallet". Read by the reasoner (ParseRequest) and said before the search starts; every
    /// target is searched for in one run, each find verified (VerifyFind).
    #[arg(long, value_name = "WORDS")]
    pub request: Option<String>,
    /// With --request: stop when a part of the request names nothing the vocabulary knows,
    /// instead of searching for its exact words.
    #[arg(long, requires = "request")]
    pub strict: bool,
    /// godhs (Algorithm 1), coverage, random, oracle, flat, or godhs-plus (cost-aware, beyond the
    /// paper).
    #[arg(long, default_value = "godhs")]
    pub strategy: String,
    #[command(flatten)]
    pub reasoner: SearchReasonerArgs,
    /// Seed of the simulator and of the random strategy.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Seed of the search alone (the random strategy's draws), the simulator and its
    /// exploration keeping --seed: a benchmark record's `seed` where --seed is its
    /// `explore_seed`, to replay it exactly (default: --seed).
    #[arg(long, value_name = "N")]
    pub search_seed: Option<u64>,
    /// Keep the paper's static order (no re-evaluation after failed looks).
    #[arg(long)]
    pub no_dynamic: bool,
    /// GODHS leaves a room without searching the carriers ClassifyCarrier left out, however
    /// likely (the paper's loop; by default it searches them while one is likelier than the
    /// next room's likeliest carrier).
    #[arg(long)]
    pub no_leftovers: bool,
    /// The simulated detector: none (perfect, the default), realistic or harsh (misses rising
    /// with distance, grazing views and occlusion; false detections; confused labels; position
    /// noise: see docs/noise.md). Overrides `detector.preset` of the config file, whose other
    /// `[detector]` keys apply over the preset.
    #[arg(long, value_name = "PRESET")]
    pub noise: Option<String>,
    /// Another draw of the detector's noise on the same scene, seed and actions (0, the
    /// default: the seed's own draw; the same as `godhs bench search --detector-seed`).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub detector_seed: u64,
    #[command(flatten)]
    pub options: SearchOptionArgs,
    /// Budget of simulated search time, seconds.
    #[arg(long, default_value_t = 7200.0)]
    pub max_time_s: f64,
    /// Budget of reasoner calls.
    #[arg(long, default_value_t = 500)]
    pub max_calls: usize,
    /// Write the trace (JSON Lines) to this file.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Record the search (exploration included) as an MCAP file of ROS 2 messages: map, tf,
    /// detections, markers, decisions (open it in Foxglove; `godhs record info FILE`).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Draw the explored map and the route to this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The targets of `--target` or `--request`, and how the request was read (said before the
/// search starts).
fn goals_of(a: &SearchArgs, reasoner: &dyn Reasoner) -> Result<(Vec<Target>, Option<String>)> {
    let Some(request) = &a.request else {
        let target = a.target.clone().unwrap_or_default();
        if target.trim().is_empty() {
            return Err(input(
                "--target is empty; name the object to find (for example --target orange)".into(),
            ));
        }
        // "--target 'the orange'" is an exact label no detector gives: point to --request.
        let words: Vec<String> = target.split_whitespace().map(str::to_lowercase).collect();
        if words.len() > 1 && words.iter().any(|w| godhs_reason::STOP_WORDS.contains(&w.as_str())) {
            eprintln!(
                "note: --target is an exact label; for words such as {target:?} use --request {target:?}"
            );
        }
        return Ok((vec![Target::exact(&target)], None));
    };
    let reading = read_request(request).map_err(|e| input(format!("--request: {e}")))?;
    let mut said = String::new();
    if !reading.unknown.is_empty() {
        let names = reading.unknown.join("\", \"");
        if a.strict {
            return Err(input(format!(
                "--request: \"{names}\" names nothing the vocabulary knows; say it another way, or leave out --strict to search for its exact words"
            )));
        }
        said += &format!(
            "not in the vocabulary: \"{names}\"; searching for a detection with exactly that label\n"
        );
    }
    let readings = reading.targets.clone();
    let chosen: Vec<Target> = match reasoner.parse_request(&reading.text, &readings) {
        Ok(d) => {
            let keys: Vec<usize> = d.order().iter().filter_map(|k| k.parse().ok()).collect();
            let mut out: Vec<Target> =
                keys.iter().filter_map(|&i| readings.get(i).cloned()).collect();
            if out.is_empty() {
                said += "the reasoner chose none of the readings: all are searched for\n";
                out = readings.clone();
            }
            out
        }
        Err(e) => {
            said += &format!(
                "the reasoner could not read the request ({e}): the embedded reading stands\n"
            );
            readings.clone()
        }
    };
    if chosen.is_empty() {
        return Err(input(format!("--request: \"{}\" names no object", reading.text)));
    }
    let cfg = SearchConfig::default();
    let ordered = order_goals(&chosen, reasoner, &cfg);
    said += &format!("request \"{}\" read as:\n", reading.text);
    for (k, t) in ordered.iter().enumerate() {
        let via = if t.via == "exact" { String::new() } else { format!(" [{}]", t.via) };
        said += &format!("  {}. {}{via}\n", k + 1, t.describe());
    }
    if ordered.len() > 1 {
        said += "  searched in this order: the target the reasoner places most surely first; every view looks for all\n";
    }
    Ok((ordered, Some(said)))
}

/// The search's options shared by `godhs search` and `godhs bench search`.
#[derive(Debug, Args)]
pub(crate) struct SearchOptionArgs {
    /// What godhs-plus minimises: time (search time, the default) or units (the OSR).
    #[arg(long, default_value = "time", value_name = "OBJECTIVE")]
    pub objective: String,
    /// How a detection no other view of its look saw is confirmed: again (the unit's views
    /// once more, the default) or aimed (one view aimed at it from another pose).
    #[arg(long, default_value = "again", value_name = "VIEW")]
    pub confirm_view: String,
    /// Views must fit a target of this size (metres, the edge of a box standing on a covered
    /// point) in the frame, not only the point: for a detector that misses what is partly out
    /// of view. 0 (the default) asks for the point alone; 0.15 is the size measured on train
    /// (docs/noise.md).
    #[arg(long, default_value_t = 0.0, value_name = "METRES")]
    pub fit_target_m: f64,
}

impl SearchOptionArgs {
    /// These options checked, a bad value refused by its flag (before the command does anything).
    pub(crate) fn parse(&self) -> Result<SearchOptions> {
        Ok(SearchOptions {
            objective: godhs_search::Objective::parse(&self.objective)
                .map_err(|e| input(format!("--objective: {e}")))?,
            confirm_view: godhs_search::ConfirmView::parse(&self.confirm_view)
                .map_err(|e| input(format!("--confirm-view: {e}")))?,
            fit_target_m: godhs_plan::check_fit_target_m(self.fit_target_m)
                .map_err(|e| input(format!("--fit-target-m: {e}")))?,
        })
    }
}

/// [`SearchOptionArgs`] checked.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SearchOptions {
    objective: godhs_search::Objective,
    confirm_view: godhs_search::ConfirmView,
    fit_target_m: f64,
}

impl SearchOptions {
    /// Sets these options in `cfg`.
    pub(crate) fn apply(self, cfg: &mut SearchConfig) {
        cfg.objective = self.objective;
        cfg.confirm_view = self.confirm_view;
        cfg.plan.view.fit_target_m = self.fit_target_m;
    }
}

pub(crate) fn run(a: &SearchArgs) -> Result<ExitCode> {
    let strategy = Strategy::parse(&a.strategy).map_err(|e| input(format!("--strategy: {e}")))?;
    if a.target.as_deref().is_some_and(|t| t.trim().is_empty()) {
        return Err(input(
            "--target is empty; name the object to find (for example --target orange)".into(),
        ));
    }
    if a.max_time_s.is_nan() || a.max_time_s <= 0.0 {
        return Err(input("--max-time-s must be positive".into()));
    }
    let options = a.options.parse()?;
    if a.noise.as_deref().is_some_and(|n| n.contains(',')) {
        return Err(input(
            "--noise: a search runs under one preset\n  fix: name one of none, realistic, harsh (a sweep is `godhs bench search --noise none,realistic,harsh`)".into(),
        ));
    }
    let noise = match a.reasoner.detectors(a.noise.as_deref())?.pop() {
        Some((_, m)) => m,
        None => godhs_robot::DetectorModel::default(),
    };
    let transcript = Arc::new(Transcript::default());
    let (reasoner, _, reasoning_s) = a.reasoner.build(Some(transcript))?;
    let (goals, said) = goals_of(a, reasoner.as_ref())?;
    if let Some(said) = &said {
        if a.json {
            eprint!("{said}");
        } else {
            print!("{said}");
        }
    }
    let named: Vec<&str> = goals.iter().map(|g| g.concept.as_str()).collect();
    let scene = load_source(&a.source)?;
    // The recording's file is created before the search, so a bad path costs nothing.
    let recorder = match &a.record {
        Some(path) => {
            let mut meta: BTreeMap<String, String> = [
                ("scene", a.source.scene.display().to_string()),
                ("target", named.join(" | ")),
                ("request", a.request.clone().unwrap_or_default()),
                ("strategy", strategy.as_str().to_owned()),
                ("reasoner", reasoner.name().to_owned()),
                ("seed", a.seed.to_string()),
                ("reasoning_s_per_call", reasoning_s.to_string()),
                ("max_time_s", a.max_time_s.to_string()),
                ("git", git_describe()),
                ("build", godhs_bench::BUILD_REVISION.to_owned()),
                ("godhs_version", env!("CARGO_PKG_VERSION").to_owned()),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_owned(), v))
            .collect();
            if a.detector_seed != 0 {
                meta.insert("detector_seed".into(), a.detector_seed.to_string());
            }
            if let Some(search_seed) = a.search_seed {
                meta.insert("search_seed".into(), search_seed.to_string());
            }
            Some(Recorder::create(path, &meta).map_err(|e| input(format!("--record {e}")))?)
        }
        None => None,
    };
    let mut cfg = SearchConfig {
        strategy,
        seed: a.search_seed.unwrap_or(a.seed),
        dynamic: !a.no_dynamic,
        leftovers: !a.no_leftovers,
        reasoning_s_per_call: reasoning_s,
        max_time_s: a.max_time_s,
        max_reasoner_calls: a.max_calls,
        verify_finds: a.request.is_some(),
        ..SearchConfig::default()
    };
    options.apply(&mut cfg);
    let start_error = |e: &dyn std::fmt::Display| {
        input(format!(
            "{}: {e}\n  fix: move the scene's robot_start onto free floor",
            a.source.scene.display()
        ))
    };
    let (report, explored, recorded) = match &recorder {
        Some(rec) => {
            match search_in_simulator_recorded(
                scene,
                reasoner.as_ref(),
                &goals,
                &cfg,
                a.seed,
                noise,
                a.detector_seed,
                rec,
            ) {
                Ok(r) => (r.report, r.explored, Some(r.written)),
                Err(SimulatedError::Sim(e)) => return Err(start_error(&e)),
                Err(SimulatedError::Search(e)) => return Err(input(e.to_string())),
            }
        }
        None => {
            let explored = explore_in_simulator_with(scene, a.seed, noise, a.detector_seed)
                .map_err(|e| start_error(&e))?;
            let mut robot = explored.robot.clone();
            let report =
                search_goals_observed(&mut robot, &explored, reasoner.as_ref(), &goals, &cfg, None)
                    .map_err(|e| input(e.to_string()))?;
            (report, explored, None)
        }
    };
    if let Some(p) = &a.trace {
        write_output(Some(p), &to_jsonl(&report.trace))?;
    }
    if let Some(p) = &a.svg {
        let seg = segment_robot(&explored.robot);
        write_output(Some(p), &godhs_sim::map_svg(&explored.robot, Some(&seg)))?;
    }
    if a.json {
        write_output(None, &format!("{:#}\n", serde_json::to_value(&report)?))?;
    } else {
        let mut text = account(&report);
        if report.finds.len() > 1 {
            text += "per target:\n";
            for f in &report.finds {
                match (&f.found, f.t_s, f.units) {
                    (Some(l), Some(t), Some(u)) => {
                        text += &format!(
                            "  {}: found {l} at {t:.1} s, {u} units searched by then\n",
                            f.target
                        )
                    }
                    _ => text += &format!("  {}: not found\n", f.target),
                }
            }
        }
        write_output(None, &text)?;
    }
    match recorded {
        Some(Err(e)) => Err(anyhow::anyhow!(e)),
        Some(Ok(path)) => {
            eprintln!("recorded: {}", path.display());
            Ok(ExitCode::SUCCESS)
        }
        None => Ok(ExitCode::SUCCESS),
    }
}

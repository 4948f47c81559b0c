//! `godhs reasoner eval`: parses the flags, loads the houses, runs
//! [`godhs_bench::evaluate`] and prints its report.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use godhs_bench::{evaluate, load_houses};
use godhs_scene::AssetDatabase;

use crate::write_output;

#[derive(Debug, Args)]
pub(crate) struct EvalArgs {
    /// ProcTHOR JSONL of houses.
    #[arg(long)]
    houses: PathBuf,
    /// The ProcTHOR asset database.
    #[arg(long)]
    assets: PathBuf,
    /// Only the first N houses.
    #[arg(long)]
    limit: Option<usize>,
    #[command(flatten)]
    reasoner: crate::ReasonerArgs,
    /// Also print, per level, the true types where the reasoner loses most to the frequency
    /// baseline (count, reasoner MRR, frequency MRR); at the room and carrier levels also per
    /// target.
    #[arg(long)]
    breakdown: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub(crate) fn eval(a: &EvalArgs) -> Result<ExitCode> {
    let (reasoner, _) = a.reasoner.build(None)?;
    let db = AssetDatabase::load(&a.assets)?;
    let scenes = load_houses(&a.houses, &db, a.limit)?;
    let report = evaluate(&reasoner, &scenes)?;
    if a.json {
        write_output(None, &format!("{:#}\n", report.summary))?;
    } else {
        write_output(None, &report.text(a.breakdown))?;
    }
    Ok(ExitCode::SUCCESS)
}

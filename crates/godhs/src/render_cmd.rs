//! `godhs render`: a top-down picture of a scene, explored, with a search trace drawn over it.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use godhs_bench::{render_svg_with, trace_seed, RenderOptions};
use godhs_robot::segment_robot;
use godhs_search::{from_jsonl, Event};
use godhs_sim::{SimConfig, Simulator};

use crate::sim_cmd::load_source;
use crate::{input, write_output, SceneSource};

#[derive(Debug, Args)]
pub(crate) struct RenderArgs {
    #[command(flatten)]
    pub source: SceneSource,
    /// A trace written by `godhs search --trace` (the route, views, order and find are drawn).
    #[arg(long, conflicts_with = "record")]
    pub trace: Option<PathBuf>,
    /// A recording written by `godhs search --record`: the trace it holds is drawn (the same
    /// picture as from the trace file).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Seed of the exploration (default: the trace's, else 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Label every recognised carrier with the detector's label.
    #[arg(long)]
    pub labels: bool,
    /// The picture: FILE.svg, or FILE.png (rasterised with resvg).
    #[arg(long)]
    pub out: PathBuf,
}

pub(crate) fn run(a: &RenderArgs) -> Result<ExitCode> {
    let ext = a.out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let png = match ext.as_deref() {
        Some("svg") => false,
        Some("png") => true,
        _ => return Err(input(format!("--out {}: name a .svg or a .png file", a.out.display()))),
    };
    let trace: Option<Vec<Event>> = match &a.trace {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| input(format!("--trace {}: cannot read it: {e}", p.display())))?;
            let events =
                from_jsonl(&text).map_err(|e| input(format!("--trace {}: {e}", p.display())))?;
            if events.is_empty() {
                return Err(input(format!("--trace {}: the trace is empty", p.display())));
            }
            Some(events)
        }
        None => match &a.record {
            Some(p) => {
                let bytes = std::fs::read(p)
                    .map_err(|e| input(format!("--record {}: cannot read it: {e}", p.display())))?;
                let rec = godhs_record::read_recording(&bytes)
                    .map_err(|e| input(format!("--record {}: {e}", p.display())))?;
                if let Some(why) = &rec.truncated {
                    eprintln!(
                        "warning: --record {} is cut short ({why}); drawing what it holds",
                        p.display()
                    );
                }
                if rec.trace.is_empty() {
                    return Err(input(format!(
                        "--record {}: the recording holds no trace (/godhs/trace is empty)",
                        p.display()
                    )));
                }
                Some(rec.trace)
            }
            None => None,
        },
    };
    let seed = a.seed.or_else(|| trace.as_deref().and_then(trace_seed)).unwrap_or(0);
    let scene = load_source(&a.source)?;
    let mut sim = match Simulator::new(scene, SimConfig::default(), seed) {
        Ok(s) => s,
        Err(e) => {
            return Err(input(format!(
                "{}: {e}\n  fix: move the scene's robot_start onto free floor",
                a.source.scene.display()
            )))
        }
    };
    sim.explore();
    let seg = segment_robot(&sim);
    if let Some(t) = &trace {
        let rooms = t.iter().find_map(|e| match e {
            Event::Explored { rooms, .. } => Some(*rooms),
            _ => None,
        });
        if rooms.is_some_and(|r| r != seg.rooms.len()) {
            eprintln!(
                "warning: the trace's map had {} rooms, this exploration has {}: is the trace from this scene and seed?",
                rooms.unwrap_or(0),
                seg.rooms.len()
            );
        }
    }
    let opts = RenderOptions { carrier_labels: a.labels };
    let svg = render_svg_with(&sim, &seg, trace.as_deref(), opts);
    if png {
        let bytes = godhs_bench::svg_to_png(&svg).map_err(|e| anyhow::anyhow!(e))?;
        std::fs::write(&a.out, bytes)
            .with_context(|| format!("cannot write {}", a.out.display()))?;
    } else {
        write_output(Some(&a.out), &svg)?;
    }
    Ok(ExitCode::SUCCESS)
}

//! `godhs record info`: what a recording holds, like `ros2 bag info`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use godhs_record::read_recording;

use crate::{input, write_output};

#[derive(Debug, Args)]
pub(crate) struct InfoArgs {
    /// A recording written by `godhs search --record` or `godhs bench search --record-episodes`.
    pub file: PathBuf,
    /// Print JSON (topics, counts, time range, metadata, truncation).
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn info(a: &InfoArgs) -> Result<ExitCode> {
    let bytes = std::fs::read(&a.file)
        .map_err(|e| input(format!("{}: cannot read it: {e}", a.file.display())))?;
    let rec = read_recording(&bytes).map_err(|e| input(format!("{}: {e}", a.file.display())))?;
    if a.json {
        let topics: serde_json::Map<String, serde_json::Value> = rec
            .topics
            .iter()
            .map(|(name, t)| {
                let v = serde_json::json!({
                    "type": t.message_type, "count": t.count,
                    "first_s": t.first_ns as f64 / 1e9, "last_s": t.last_ns as f64 / 1e9,
                });
                (name.clone(), v)
            })
            .collect();
        let v = serde_json::json!({
            "file": a.file.display().to_string(),
            "bytes": bytes.len(),
            "messages": rec.messages(),
            "truncated": rec.truncated,
            "metadata": rec.metadata,
            "topics": topics,
            "problems": rec.problems,
        });
        write_output(None, &format!("{v:#}\n"))?;
    } else {
        write_output(
            None,
            &format!("file:      {}\n{}", a.file.display(), rec.info_text(bytes.len())),
        )?;
    }
    // A cut recording is reported, and read as far as it goes: not an error of this command.
    Ok(ExitCode::SUCCESS)
}

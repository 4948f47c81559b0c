//! `godhs ask QUERY ...`: one query against any reasoner.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Result;
use clap::{Args, ValueEnum};
use godhs_reason::ReasonerSpec;
use godhs_reason::{build_reasoner, Transcript};
use godhs_reason::{Decision, ReasonError, Reasoner};
use godhs_scene::Feature;
use serde_json::json;

use crate::write_output;

/// The seven queries: the five of the hierarchy and the request's two.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum AskQuery {
    /// Room type from the objects seen (needs --objects; --room-types optional).
    InferRoom,
    /// Rank rooms for the target (needs --target and --rooms).
    SortRooms,
    /// Which objects can hold the target (needs --target and --objects; --room-type optional).
    ClassifyCarrier,
    /// Rank carriers for the target (needs --target and --objects; --room-type optional).
    SortCarriers,
    /// Which regions of a carrier to inspect (needs --target and --carrier; --features optional).
    ReasonFeatures,
    /// Which readings of a request in words are meant (needs --request; the readings are the
    /// embedded reading's).
    ParseRequest,
    /// Whether a detection is what was asked for (needs --target, the concept, and --seen).
    VerifyFind,
}

#[derive(Debug, Args)]
pub(crate) struct AskArgs {
    /// Which query.
    #[arg(value_enum)]
    query: AskQuery,
    /// What the robot searches for, for example `orange`.
    #[arg(long, default_value = "")]
    target: String,
    /// Rooms to rank, comma-separated: room types, or `id=type` pairs.
    #[arg(long, value_delimiter = ',')]
    rooms: Vec<String>,
    /// Objects, comma-separated: the objects seen (infer-room) or the candidate carriers.
    #[arg(long, value_delimiter = ',')]
    objects: Vec<String>,
    /// Allowed room types for infer-room, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "kitchen,living room,bedroom,bathroom,dining room,study,corridor"
    )]
    room_types: Vec<String>,
    /// The room's type, for classify-carrier and sort-carriers.
    #[arg(long, default_value = "room")]
    room_type: String,
    /// The request in words, for parse-request ("my keys and my wallet").
    #[arg(long, default_value = "")]
    request: String,
    /// The label the detector gave, for verify-find.
    #[arg(long, default_value = "")]
    seen: String,
    /// The carrier's label, for reason-features.
    #[arg(long, default_value = "")]
    carrier: String,
    /// Features to choose from, comma-separated (default: all four).
    #[arg(long, value_delimiter = ',', default_value = "top,bottom,sides,inside")]
    features: Vec<String>,
    /// embedded | order | ollama:MODEL | openai:MODEL | replay:DIR (default: the config's, else embedded).
    #[arg(long)]
    reasoner: Option<String>,
    /// Settings file (godhs.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Print machine-readable JSON.
    #[arg(long)]
    json: bool,
}

fn pairs(items: &[String]) -> Vec<(String, String)> {
    items
        .iter()
        .filter(|s| !s.trim().is_empty())
        .enumerate()
        .map(|(i, s)| match s.split_once('=') {
            Some((k, v)) => (k.trim().to_owned(), v.trim().to_owned()),
            None => (
                if s.trim().is_empty() { format!("{i}") } else { s.trim().to_owned() },
                s.trim().to_owned(),
            ),
        })
        .collect()
}

pub(crate) fn ask(a: &AskArgs) -> Result<ExitCode> {
    let cfg = match &a.config {
        Some(p) => godhs_reason::load_config(p).map_err(|e| crate::input(e.to_string()))?,
        None => Default::default(),
    };
    let spec = match &a.reasoner {
        Some(s) => ReasonerSpec::parse(s).map_err(|e| crate::input(format!("--reasoner: {e}")))?,
        None => cfg.spec().unwrap_or(ReasonerSpec::Embedded),
    };
    let transcript = Arc::new(Transcript::default());
    let reasoner = build_reasoner(&spec, &cfg.settings(), Some(transcript.clone()))
        .map_err(|e| crate::input(format!("--reasoner: {e}")))?;
    let need = |ok: bool, what: &str| if ok { Ok(()) } else { Err(crate::input(what.to_owned())) };
    let prepared = match a.query {
        AskQuery::InferRoom => {
            need(
                !a.objects.is_empty(),
                "infer-room needs --objects (the labels seen in the room)",
            )?;
            let objs: Vec<&str> = a.objects.iter().map(String::as_str).collect();
            let types: Vec<&str> = a.room_types.iter().map(String::as_str).collect();
            godhs_reason::prepare_infer_room(&objs, &types)
        }
        AskQuery::SortRooms => {
            need(
                !a.target.trim().is_empty() && !a.rooms.is_empty(),
                "sort-rooms needs --target and --rooms",
            )?;
            godhs_reason::prepare_sort_rooms(&a.target, &pairs(&a.rooms))
        }
        AskQuery::ClassifyCarrier | AskQuery::SortCarriers => {
            need(
                !a.target.trim().is_empty() && !a.objects.is_empty(),
                "this query needs --target and --objects",
            )?;
            if a.query == AskQuery::ClassifyCarrier {
                godhs_reason::prepare_classify_carrier(&a.target, &a.room_type, &pairs(&a.objects))
            } else {
                godhs_reason::prepare_sort_carriers(&a.target, &a.room_type, &pairs(&a.objects))
            }
        }
        AskQuery::ReasonFeatures => {
            need(
                !a.target.trim().is_empty() && !a.carrier.trim().is_empty(),
                "reason-features needs --target and --carrier",
            )?;
            let mut fs = Vec::new();
            for f in &a.features {
                let f = Feature::parse(f.trim()).ok_or_else(|| {
                    crate::input(format!(
                        "--features: `{f}` is not a feature; use top, bottom, sides, inside"
                    ))
                })?;
                fs.push(f);
            }
            godhs_reason::prepare_reason_features(&a.target, &a.carrier, &fs)
        }
        AskQuery::ParseRequest => {
            let reading = godhs_reason::read_request(&a.request)
                .map_err(|e| crate::input(format!("--request: {e}")))?;
            if !reading.unknown.is_empty() {
                eprintln!("not in the vocabulary: {}", reading.unknown.join(", "));
            }
            godhs_reason::prepare_parse_request(&reading.text, &reading.targets)
        }
        AskQuery::VerifyFind => {
            need(
                !a.target.trim().is_empty() && !a.seen.trim().is_empty(),
                "verify-find needs --target (the concept asked for) and --seen (the label detected)",
            )?;
            godhs_reason::prepare_verify_find(&a.target, &a.seen)
        }
    };
    let outcome = reasoner.decide(&prepared);
    let exchanges = transcript.exchanges();
    // Scoring reasoners read completion sentences, not the chat prompt.
    let scoring = matches!(spec, ReasonerSpec::Lm(_) | ReasonerSpec::EmbeddedLm(_));
    let (version, prompt) = if scoring {
        let r = godhs_reason::render_completion(&prepared.query);
        let lines: Vec<String> = r
            .continuations
            .iter()
            .zip(&prepared.query.candidates)
            .map(|(c, cand)| format!("{}: {}{c}", cand.id, r.prefix))
            .collect();
        (r.version, lines.join("\n"))
    } else {
        (
            godhs_reason::template_version(prepared.query.kind).to_owned(),
            godhs_reason::render_prompt(&prepared.query),
        )
    };
    if a.json {
        let v = json!({
            "reasoner": reasoner.name(),
            "query": prepared.query,
            "template": version,
            "prompt": prompt,
            "exchanges": exchanges,
            "decision": outcome.as_ref().ok(),
            "error": outcome.as_ref().err().map(ToString::to_string),
        });
        write_output(None, &format!("{v:#}\n"))?;
    } else {
        let mut out = format!(
            "reasoner: {}\n\n{} ({version}):\n{prompt}\n",
            reasoner.name(),
            if scoring { "scored sentences" } else { "prompt" },
        );
        for (k, e) in exchanges.iter().enumerate() {
            let said = match &e.response {
                Ok(r) => format!(
                    "{} ({:?}{})",
                    r.text,
                    r.finish,
                    if r.cache_hit { ", recorded" } else { "" }
                ),
                Err(err) => format!("error: {err}"),
            };
            out.push_str(&format!("\nraw answer {}: {said}\n", k + 1));
        }
        let hierarchy = godhs_reason::QueryKind::ALL.contains(&prepared.query.kind);
        if reasoner.name().starts_with("embedded") && hierarchy && !prepared.query.target.is_empty()
        {
            let (room, recep) =
                godhs_reason::Knowledge::get().explain_object(&prepared.query.target);
            let show = |r: Option<(&str, &str)>| {
                r.map_or("nothing (uninformed)".to_owned(), |(c, via)| format!("'{c}' ({via})"))
            };
            out.push_str(&format!(
                "
target '{}' resolves to {} for rooms, {} for receptacles\n",
                prepared.query.target,
                show(room),
                show(recep)
            ));
        }
        match &outcome {
            Ok(d) => out.push_str(&describe(d)),
            Err(e) => out.push_str(&format!("\nno valid decision: {e}\n")),
        }
        write_output(None, &out)?;
    }
    match outcome {
        Ok(_) => Ok(ExitCode::SUCCESS),
        Err(ReasonError::NoCandidates { .. }) => {
            eprintln!("error: nothing to choose from: every candidate was dropped while cleaning");
            Ok(ExitCode::from(2))
        }
        Err(e) => {
            eprintln!("error: no valid decision: {e}");
            Ok(ExitCode::from(1))
        }
    }
}

fn describe(d: &Decision) -> String {
    let p = d.provenance();
    let mut s = String::from("\ncorrections:");
    if p.corrections.is_empty() {
        s.push_str(" none");
    }
    for c in &p.corrections {
        s.push_str(&format!("\n  {}", serde_json::to_string(c).unwrap_or_default()));
    }
    s.push_str(&format!("\n\ndecision: {}\n", d.order().join(", ")));
    if let Some(probs) = d.probabilities() {
        s.push_str(&format!(
            "probabilities: {}\n",
            probs.iter().map(|p| format!("{p:.3}")).collect::<Vec<_>>().join(", ")
        ));
    }
    s.push_str(&format!(
        "provenance: backend {}, model {}, re-asks {}, requests {}, recorded {}, fallback {}{}\n",
        p.backend,
        if p.model.is_empty() { "-" } else { &p.model },
        p.reasks,
        p.requests,
        p.cache_hit,
        p.fallback.as_deref().unwrap_or("no"),
        if p.uninformed { ", uninformed (input order)" } else { "" }
    ));
    s
}

//! Reading a recording back: what `godhs record info` prints and `godhs render --record` draws.

use std::collections::BTreeMap;

use godhs_msgs::{decode, StringMsg};
use godhs_search::{from_jsonl, Event};

/// One topic of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicSummary {
    /// Its message type (the schema's name).
    pub message_type: String,
    /// Messages read.
    pub count: u64,
    /// Log time of the first and last of them, nanoseconds.
    pub first_ns: u64,
    /// See `first_ns`.
    pub last_ns: u64,
}

/// What a recording holds, as far as it could be read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    /// Metadata records by name (`godhs`, and `godhs.end` when the recording was finished).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Topics by name, with what was read of each.
    pub topics: BTreeMap<String, TopicSummary>,
    /// The search's trace, from `/godhs/trace`.
    pub trace: Vec<Event>,
    /// Set when the file ends before its summary (a process killed mid-search, a copy cut
    /// short): what stopped the reading. Everything before it was read.
    pub truncated: Option<String>,
    /// Messages that did not decode (each named by topic and sequence).
    pub problems: Vec<String>,
}

impl Recording {
    /// Log times of the first and last message, nanoseconds.
    pub fn time_range_ns(&self) -> Option<(u64, u64)> {
        let first = self.topics.values().map(|t| t.first_ns).min()?;
        let last = self.topics.values().map(|t| t.last_ns).max()?;
        Some((first, last))
    }

    /// Messages read, all topics.
    pub fn messages(&self) -> u64 {
        self.topics.values().map(|t| t.count).sum()
    }

    /// A summary like `ros2 bag info`'s: metadata, time range, topics with types and counts.
    pub fn info_text(&self, bytes: usize) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(s, "size:      {bytes} bytes");
        match self.time_range_ns() {
            Some((a, b)) => {
                let _ = writeln!(
                    s,
                    "time:      {:.3} s to {:.3} s ({:.3} s, simulated)",
                    a as f64 / 1e9,
                    b as f64 / 1e9,
                    (b - a) as f64 / 1e9
                );
            }
            None => {
                let _ = writeln!(s, "time:      no messages");
            }
        }
        let _ = writeln!(s, "messages:  {}", self.messages());
        match &self.truncated {
            Some(why) => {
                let _ = writeln!(s, "state:     TRUNCATED ({why}); what is listed was read");
            }
            None => {
                let _ = writeln!(s, "state:     complete");
            }
        }
        for (name, fields) in &self.metadata {
            let _ = writeln!(s, "metadata {name}:");
            for (k, v) in fields {
                let _ = writeln!(s, "  {k}: {v}");
            }
        }
        let _ = writeln!(s, "topics:");
        let width = self.topics.keys().map(String::len).max().unwrap_or(0);
        for (name, t) in &self.topics {
            let _ = writeln!(
                s,
                "  {name:<width$}  {:>6} msgs  {}",
                t.count,
                t.message_type,
                width = width
            );
        }
        for p in &self.problems {
            let _ = writeln!(s, "problem: {p}");
        }
        s
    }
}

/// Why a file is not a recording at all.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// It does not start with MCAP's magic bytes.
    #[error("not an MCAP file (it does not start with MCAP's magic bytes)\n  fix: pass a file written by godhs search --record")]
    NotMcap,
}

/// Reads `bytes` as far as they go; never panics on a cut or damaged file.
pub fn read_recording(bytes: &[u8]) -> Result<Recording, ReadError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(ReadError::NotMcap);
    }
    let mut rec = Recording::default();
    let stream = mcap::MessageStream::new(bytes).map_err(|_| ReadError::NotMcap)?;
    for m in stream {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                rec.truncated = Some(e.to_string());
                break;
            }
        };
        let topic = m.channel.topic.clone();
        let ty = m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
        let t = rec.topics.entry(topic.clone()).or_insert(TopicSummary {
            message_type: ty,
            count: 0,
            first_ns: m.log_time,
            last_ns: m.log_time,
        });
        t.count += 1;
        t.first_ns = t.first_ns.min(m.log_time);
        t.last_ns = t.last_ns.max(m.log_time);
        if topic == "/godhs/trace" {
            let event = decode::<StringMsg>(&m.data)
                .map_err(|e| e.to_string())
                .and_then(|s| from_jsonl(&s.data).map_err(|e| e.to_string()));
            match event {
                Ok(events) => rec.trace.extend(events),
                Err(e) => rec.problems.push(format!("/godhs/trace message {}: {e}", m.sequence)),
            }
        }
    }
    // Metadata records lie outside the chunks: one linear pass over the records.
    for r in mcap::read::LinearReader::new(bytes).into_iter().flatten() {
        match r {
            Ok(mcap::records::Record::Metadata(m)) => {
                rec.metadata.insert(m.name, m.metadata);
            }
            Ok(_) => {}
            Err(_) => break,
        }
    }
    Ok(rec)
}

//! Errors of loading, validating and importing scenes.
//!
//! Validation never stops at the first problem: it collects every [`Issue`], each naming the
//! file, the JSON path (a JSON Pointer such as `/carriers/3/size_m/1`), what is wrong and how to
//! fix it, so that one run of `godhs scene validate` lists everything to mend.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

/// One problem found in a scene, with its place and a fix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Issue {
    /// The file (or `<memory>`) the problem is in.
    pub file: String,
    /// JSON Pointer to the offending value (`""` for the whole document).
    pub path: String,
    /// What is wrong, with the measured values.
    pub problem: String,
    /// How to fix it.
    pub fix: String,
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = if self.path.is_empty() { "/" } else { &self.path };
        write!(f, "{}: {}: {}\n  fix: {}", self.file, path, self.problem, self.fix)
    }
}

/// Why a scene could not be loaded.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}\n  fix: check the path and its permissions", path.display())]
    Io {
        /// The path that failed.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is larger than the loader accepts.
    #[error("{file}: the file has {bytes} bytes, more than the limit of {limit} bytes\n  fix: split the scene or remove unused data")]
    TooLarge {
        /// The file.
        file: String,
        /// Its size.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// The text is not a scene document (bad JSON, wrong types, unknown fields, ...).
    #[error("{}: {path}: {message}\n  fix: {fix}", position(file, *line, *column))]
    Parse {
        /// The file.
        file: String,
        /// 1-based line of the error (0 when unknown).
        line: usize,
        /// 1-based column of the error (0 when unknown).
        column: usize,
        /// JSON Pointer to the value being read.
        path: String,
        /// The parser's message.
        message: String,
        /// How to fix it.
        fix: String,
    },
    /// The document parsed but breaks the model's invariants.
    #[error("{}", render_issues(file, issues))]
    Invalid {
        /// The file.
        file: String,
        /// Every problem found.
        issues: Vec<Issue>,
    },
}

fn position(file: &str, line: usize, column: usize) -> String {
    match (line, column) {
        (0, _) => file.to_owned(),
        (l, 0) => format!("{file}:{l}"),
        (l, c) => format!("{file}:{l}:{c}"),
    }
}

fn render_issues(file: &str, issues: &[Issue]) -> String {
    let mut s = format!("{file}: {} problem(s) in the scene", issues.len());
    for i in issues {
        s.push('\n');
        s.push_str(&i.to_string());
    }
    s
}

impl SceneError {
    /// The issues of an invalid scene, or one pseudo-issue describing any other error.
    pub fn issues(&self) -> Vec<Issue> {
        match self {
            SceneError::Invalid { issues, .. } => issues.clone(),
            SceneError::Parse { file, path, message, fix, .. } => vec![Issue {
                file: file.clone(),
                path: path.clone(),
                problem: message.clone(),
                fix: fix.clone(),
            }],
            other => vec![Issue {
                file: String::new(),
                path: String::new(),
                problem: other.to_string(),
                fix: String::new(),
            }],
        }
    }
}

/// Builds a JSON Pointer from path segments, escaping `~` and `/` as RFC 6901 says.
pub fn pointer<I, S>(segments: I) -> String
where
    I: IntoIterator<Item = S>,
    S: fmt::Display,
{
    let mut out = String::new();
    for s in segments {
        out.push('/');
        out.push_str(&s.to_string().replace('~', "~0").replace('/', "~1"));
    }
    out
}

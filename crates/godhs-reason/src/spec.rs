//! Choosing a reasoner: `embedded | order | ollama:MODEL | openai:MODEL | replay:DIR |
//! lm:MODEL.gguf | embedded+lm:MODEL.gguf`.

use std::path::PathBuf;

/// A reasoner named on the command line or in `godhs.toml`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ReasonerSpec {
    /// The embedded offline reasoner (the default).
    Embedded,
    /// The uninformed input-order reasoner.
    Order,
    /// A model served by Ollama.
    Ollama(String),
    /// A model served by an OpenAI-compatible server.
    OpenAi(String),
    /// Answers recorded in a directory, replayed offline.
    Replay(PathBuf),
    /// A GGUF model in-process, scoring candidates (feature `llm`).
    Lm(PathBuf),
    /// The commonsense tables times a GGUF model's scores (feature `llm`).
    EmbeddedLm(PathBuf),
}

impl ReasonerSpec {
    /// Parses a spec; the error says what is allowed.
    pub fn parse(s: &str) -> Result<Self, crate::SetupError> {
        Self::parse_text(s).map_err(crate::SetupError)
    }

    fn parse_text(s: &str) -> Result<Self, String> {
        let s = s.trim();
        let (kind, arg) = s.split_once(':').map_or((s, ""), |(a, b)| (a, b));
        let need = |what: &str| {
            if arg.is_empty() {
                Err(format!(
                    "`{kind}:` needs {what}, e.g. `{kind}:{}`",
                    match kind {
                        "replay" => "recordings/run1",
                        "lm" | "embedded+lm" => "models/SmolLM2-135M-Instruct.Q4_1.gguf",
                        _ => "qwen2.5:7b",
                    }
                ))
            } else {
                Ok(())
            }
        };
        match kind {
            "embedded" if arg.is_empty() => Ok(Self::Embedded),
            "order" if arg.is_empty() => Ok(Self::Order),
            "ollama" => need("a model name").map(|_| Self::Ollama(arg.to_owned())),
            "openai" => need("a model name").map(|_| Self::OpenAi(arg.to_owned())),
            "replay" => need("a directory").map(|_| Self::Replay(PathBuf::from(arg))),
            "lm" => need("a GGUF file").map(|_| Self::Lm(PathBuf::from(arg))),
            "embedded+lm" => need("a GGUF file").map(|_| Self::EmbeddedLm(PathBuf::from(arg))),
            _ => Err(format!("unknown reasoner `{s}`: use embedded, order, ollama:MODEL, openai:MODEL, replay:DIR, lm:MODEL.gguf or embedded+lm:MODEL.gguf")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_explain_errors() {
        assert_eq!(ReasonerSpec::parse("embedded"), Ok(ReasonerSpec::Embedded));
        assert_eq!(
            ReasonerSpec::parse("ollama:qwen2.5:7b"),
            Ok(ReasonerSpec::Ollama("qwen2.5:7b".into()))
        );
        assert_eq!(ReasonerSpec::parse("openai:gpt-4o"), Ok(ReasonerSpec::OpenAi("gpt-4o".into())));
        assert_eq!(ReasonerSpec::parse("replay:rec"), Ok(ReasonerSpec::Replay("rec".into())));
        assert!(ReasonerSpec::parse("ollama:").unwrap_err().0.contains("model"));
        assert!(ReasonerSpec::parse("gpt").unwrap_err().0.contains("unknown reasoner"));
        assert_eq!(ReasonerSpec::parse("lm:m.gguf"), Ok(ReasonerSpec::Lm("m.gguf".into())));
        assert_eq!(
            ReasonerSpec::parse("embedded+lm:m.gguf"),
            Ok(ReasonerSpec::EmbeddedLm("m.gguf".into()))
        );
        assert!(ReasonerSpec::parse("lm:").unwrap_err().0.contains("GGUF"));
    }
}

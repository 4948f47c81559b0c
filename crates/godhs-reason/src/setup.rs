//! Why a reasoner could not be set up: a spec, a config file, a backend, a recording or a model
//! that is not usable. The message names the file, the key or the setting, and the fix.

/// A reasoner that could not be set up, with what to do about it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct SetupError(pub String);

impl From<String> for SetupError {
    fn from(message: String) -> Self {
        Self(message)
    }
}

impl From<&str> for SetupError {
    fn from(message: &str) -> Self {
        Self(message.to_owned())
    }
}

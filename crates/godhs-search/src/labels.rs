//! Matching a detector's label against the target the user typed: case, spaces, separators,
//! CamelCase, a ProcTHOR `Obja` prefix and a plural `s` do not matter ("orange" matches
//! "Orange", "oranges" and "ObjaOrange"; "cell phone" matches "CellPhone"). The comparable form
//! is the reasoner's label normaliser's ([`canonical`]), so there is one.

pub use godhs_reason::canonical;

/// Whether a detected label names the target.
pub fn matches(target: &str, label: &str) -> bool {
    let t = canonical(target);
    !t.is_empty() && t == canonical(label)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_match_across_spellings() {
        assert!(matches("orange", "Orange"));
        assert!(matches("oranges", "orange"));
        assert!(matches("orange", "ObjaOrange"));
        assert!(matches("cell phone", "CellPhone"));
        assert!(matches("glass", "Glass"));
        assert!(!matches("orange", "apple"));
        assert!(!matches("", ""));
        assert!(!matches("pen", "pencil"));
    }
}

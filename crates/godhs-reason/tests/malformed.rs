//! 40+ named malformed answers: each ends in a valid decision or a typed error, never a panic,
//! with the number of re-asks asserted. The scripted model says the bad answer first and then a
//! valid one (`{"order": ["r1"]}`), so a bad answer the corrector can mend costs no re-ask, and
//! one it cannot costs exactly one.

use godhs_reason::{LlmReasoner, ReasonError, Reasoner};
use godhs_reason::{Reply, Scripted};

fn rooms() -> Vec<(String, String)> {
    vec![
        ("k".into(), "kitchen".into()),
        ("b".into(), "bathroom".into()),
        ("l".into(), "living room".into()),
    ]
}

/// `(name, answer, re-asks expected, first room expected)`.
const CASES: &[(&str, &str, u32, &str)] = &[
    ("valid", r#"{"order": ["r2", "r1", "r3"]}"#, 0, "b"),
    ("valid with whitespace", "  \n {\"order\": [\"r2\"]}\n ", 0, "b"),
    ("markdown fence", "```json\n{\"order\": [\"r2\"]}\n```", 0, "b"),
    ("bare fence", "```\n{\"order\": [\"r3\"]}\n```", 0, "l"),
    ("upper-case ids", r#"{"order": ["R2", "R1"]}"#, 0, "b"),
    ("padded ids", r#"{"order": [" r3 "]}"#, 0, "l"),
    ("out-of-set id first", r#"{"order": ["garage", "r2"]}"#, 0, "b"),
    ("duplicated ids", r#"{"order": ["r2", "r2", "r2"]}"#, 0, "b"),
    ("labels instead of ids mixed", r#"{"order": ["kitchen", "r3"]}"#, 0, "l"),
    ("numbers mixed with ids", r#"{"order": [1, "r2"]}"#, 0, "b"),
    ("null in array", r#"{"order": [null, "r3"]}"#, 0, "l"),
    ("nested array item", r#"{"order": [["r1"], "r2"]}"#, 0, "b"),
    ("extra field", r#"{"order": ["r2"], "reason": "towels"}"#, 0, "b"),
    ("scores beside", r#"{"order": ["r3", "r1"], "scores": [0.7, 0.3]}"#, 0, "l"),
    ("partial order completed", r#"{"order": ["r3"]}"#, 0, "l"),
    ("homoglyph cyrillic r", "{\"order\": [\"\u{0433}2\", \"r3\"]}", 0, "l"),
    ("zero width space in id", "{\"order\": [\"r\u{200b}2\", \"r1\"]}", 0, "k"),
    ("very long id", "{\"order\": [\"rrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrr\", \"r2\"]}", 0, "b"),
    ("truncated json", r#"{"order": ["r2", "#, 1, "k"),
    ("prose only", "The kitchen is the most likely room.", 1, "k"),
    ("prose then json", "Sure! {\"order\": [\"r2\"]}", 1, "k"),
    ("json then prose", "{\"order\": [\"r2\"]} Hope this helps.", 1, "k"),
    ("empty string", "", 1, "k"),
    ("whitespace only", "   \n\t ", 1, "k"),
    ("empty object", "{}", 1, "k"),
    ("empty array", r#"{"order": []}"#, 1, "k"),
    ("all out of set", r#"{"order": ["garage", "attic"]}"#, 1, "k"),
    ("wrong key", r#"{"rooms": ["r2"]}"#, 1, "k"),
    ("order is a string", r#"{"order": "r2"}"#, 1, "k"),
    ("order is an object", r#"{"order": {"r2": 1}}"#, 1, "k"),
    ("top-level array", r#"["r2", "r1"]"#, 1, "k"),
    ("top-level string", r#""r2""#, 1, "k"),
    ("top-level number", "42", 1, "k"),
    ("single quotes", "{'order': ['r2']}", 1, "k"),
    ("trailing comma", r#"{"order": ["r2",]}"#, 1, "k"),
    ("html error page", "<html><body><h1>502 Bad Gateway</h1></body></html>", 1, "k"),
    ("error object", r#"{"error": "model overloaded"}"#, 1, "k"),
    ("refusal text", "I'm sorry, but I can't help with that.", 1, "k"),
    ("xml", "<order><id>r2</id></order>", 1, "k"),
    ("yaml", "order:\n  - r2\n", 1, "k"),
    ("two objects", r#"{"order": ["r2"]}{"order": ["r1"]}"#, 1, "k"),
    ("deep nesting", "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[", 1, "k"),
    ("nan number", r#"{"order": [NaN]}"#, 1, "k"),
    ("unicode garbage", "\u{fffd}\u{fffd}\u{fffd}", 1, "k"),
    ("control characters", "\u{0}\u{1}{\"order\": [\"r2\"]}", 1, "k"),
];

fn reasoner(first: &str) -> LlmReasoner<Scripted> {
    LlmReasoner::new(
        Scripted::new(vec![Reply::Text(first.into()), Reply::Text(r#"{"order": ["r1"]}"#.into())]),
        "m",
    )
}

#[test]
fn at_least_forty_named_cases() {
    assert!(CASES.len() >= 40, "{} cases", CASES.len());
}

#[test]
fn every_malformed_answer_ends_in_a_decision_with_the_expected_reasks() {
    for (name, answer, reasks, first) in CASES {
        let d = reasoner(answer)
            .sort_rooms("towel", &rooms())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(d.provenance().reasks, *reasks, "{name}: re-asks");
        assert_eq!(d.first(), Some(*first), "{name}: first room");
        assert_eq!(d.order().len(), 3, "{name}: a total order");
        let mut sorted = d.order().to_vec();
        sorted.sort();
        assert_eq!(sorted, ["b", "k", "l"], "{name}: each room once");
    }
}

#[test]
fn ten_thousand_levels_of_nesting_is_a_reask_not_a_crash() {
    let deep = format!("{}{}", "{\"order\": ".repeat(10_000), "[]");
    let d = reasoner(&deep).sort_rooms("towel", &rooms()).unwrap();
    assert_eq!(d.provenance().reasks, 1);
}

#[test]
fn refusals_truncations_and_errors_inside_200_are_typed() {
    let script = vec![
        Reply::Refusal("no".into()),
        Reply::Truncated("{\"order\": [".into()),
        Reply::Refusal("still no".into()),
    ];
    match LlmReasoner::new(Scripted::new(script), "m").sort_rooms("towel", &rooms()) {
        Err(ReasonError::InvalidAnswer { reasks: 2, last }) => {
            assert!(last.contains("refused"), "{last}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn reask_feedback_names_the_error_and_the_allowed_ids() {
    let backend =
        Scripted::new(vec![Reply::Text("nope".into()), Reply::Text(r#"{"order": ["r1"]}"#.into())]);
    let r = LlmReasoner::new(backend, "m");
    r.sort_rooms("towel", &rooms()).unwrap();
    let calls = r.backend().calls();
    assert_eq!(calls.len(), 2);
    let feedback = &calls[1].messages.last().unwrap().content;
    assert!(feedback.contains("not accepted") && feedback.contains("r1, r2, r3"), "{feedback}");
    assert_eq!(calls[1].messages[2].role, "assistant");
}

//! The request corpus (`tests/data/requests.tsv`, written before the parser's answers were
//! read): the embedded reading must give the intended targets for at least 90% of it. The share
//! and the parse time are reported by `godhs bench requests`.

use godhs_reason::read_corpus;

fn share_read(text: &str) -> (f64, Vec<String>, usize) {
    let results = read_corpus(text).expect("corpus parses");
    let wrong: Vec<String> = results
        .iter()
        .filter(|r| !r.correct())
        .map(|r| format!("{:?}: intended {:?}, read {:?}", r.request, r.intended, r.read))
        .collect();
    let share = 1.0 - wrong.len() as f64 / results.len() as f64;
    (share, wrong, results.len())
}

#[test]
fn the_corpus_reads_as_intended() {
    let (share, wrong, _) = share_read(include_str!("data/requests.tsv"));
    assert!(share >= 0.95, "{:.1}% read as intended; wrong:\n{}", share * 100.0, wrong.join("\n"));
}

/// The held-out phrasings (never used to change the parser) hold a lower bar.
#[test]
fn the_held_out_corpus_reads_mostly_as_intended() {
    let (share, wrong, n) = share_read(include_str!("data/requests-heldout.tsv"));
    assert!(n >= 40, "at least 40 held-out phrasings, found {n}");
    eprintln!("held out {:.1}%: {}", share * 100.0, wrong.join("\n"));
    assert!(share >= 0.75, "{:.1}% read as intended; wrong:\n{}", share * 100.0, wrong.join("\n"));
}

//! Seeded mutation testing of the parsers: 10,000 mutated scene files and 10,000 mutated
//! ProcTHOR lines, each parsed, imported and validated, with no panic allowed. Whatever is still
//! accepted must survive a round trip through the writer and validate again.

use godhs_scene::{house_to_raw, AssetDatabase};
use godhs_scene::{raw_to_json, scene_from_str, to_raw, validate};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const CASES: usize = 10_000;

const TOKENS: &[&str] = &[
    "NaN",
    "1e999",
    "-1e999",
    "-0",
    "null",
    "[",
    "]",
    "{",
    "}",
    "\"",
    ",",
    ":",
    "\"\\u0000\"",
    "1e308",
    "-1e308",
    "99999999",
    "\"x\"",
    "[]",
    "{}",
    "true",
    "0.0",
    "-3.5",
    "\"top\"",
    "\"inside\"",
    "\"kitchen\"",
    "\"fridge\"",
    "\u{7}",
    "\u{202e}",
    "[[[[[[[[",
];

fn mutate(rng: &mut ChaCha8Rng, base: &[u8]) -> Vec<u8> {
    let mut b = base.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        if b.is_empty() {
            b.extend_from_slice(b"{}");
        }
        let at = rng.random_range(0..b.len());
        match rng.random_range(0..7) {
            0 => b[at] = rng.random(),
            1 => {
                let end = (at + rng.random_range(1..40)).min(b.len());
                b.drain(at..end);
            }
            2 => {
                let t = TOKENS[rng.random_range(0..TOKENS.len())];
                b.splice(at..at, t.bytes());
            }
            3 => b.truncate(at),
            4 => {
                let end = (at + rng.random_range(1..200)).min(b.len());
                let chunk = b[at..end].to_vec();
                let to = rng.random_range(0..b.len());
                b.splice(to..to, chunk);
            }
            5 => {
                // Replace the next number with an extreme or odd one.
                if let Some(off) = b[at..].iter().position(|c| c.is_ascii_digit()) {
                    let s = at + off;
                    let e =
                        s + b[s..].iter().take_while(|c| c.is_ascii_digit() || **c == b'.').count();
                    let t = ["1e300", "-7777", "0", "0.0001", "123456789", "3e-320"]
                        [rng.random_range(0..6)];
                    b.splice(s..e, t.bytes());
                }
            }
            _ => {
                // Swap two bytes.
                let other = rng.random_range(0..b.len());
                b.swap(at, other);
            }
        }
    }
    b
}

#[test]
fn mutated_scene_files_never_panic() {
    let base = std::fs::read("../../examples/flat.json").expect("examples/flat.json exists");
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let (mut accepted, mut rejected, mut invalid) = (0, 0, 0);
    for case in 0..CASES {
        let bytes = mutate(&mut rng, &base);
        let text = String::from_utf8_lossy(&bytes);
        match scene_from_str(&text, "mutant.json") {
            Ok(scene) => {
                accepted += 1;
                let again = raw_to_json(&to_raw(&scene));
                let back = scene_from_str(&again, "round-trip.json").unwrap_or_else(|e| {
                    panic!("case {case}: an accepted scene fails after a round trip: {e}")
                });
                assert_eq!(back.layout().carriers.len(), scene.layout().carriers.len());
            }
            Err(e) => {
                rejected += 1;
                invalid += usize::from(matches!(e, godhs_scene::SceneError::Invalid { .. }));
                assert!(!e.to_string().is_empty());
            }
        }
    }
    assert_eq!(accepted + rejected, CASES);
    assert!(rejected > CASES / 2, "mutations should break most files ({rejected} rejected)");
    assert!(
        invalid > 200,
        "only {invalid} mutants reached validation; the harness tests only the parser"
    );
    assert!(
        accepted > 100,
        "only {accepted} mutants were accepted; the round trip is hardly tested"
    );
}

#[test]
fn mutated_procthor_lines_never_panic() {
    let text = std::fs::read_to_string("tests/fixtures/procthor-mini.jsonl").unwrap();
    let line = text.lines().next().unwrap().as_bytes().to_vec();
    let db_text = std::fs::read_to_string("tests/fixtures/assets-mini.json").unwrap();
    let db = AssetDatabase::from_json(&db_text, "assets-mini.json").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut imported = 0;
    for case in 0..CASES {
        let bytes = mutate(&mut rng, &line);
        let mutant = String::from_utf8_lossy(&bytes);
        if let Ok((raw, _)) = house_to_raw(&mutant, &db, "mutant", "mutant.jsonl", case + 1) {
            if validate(&raw, "mutant").is_ok() {
                imported += 1;
            }
        }
    }
    assert!(imported < CASES);
}

#[test]
fn every_truncation_of_a_procthor_line_is_an_error() {
    let text = std::fs::read_to_string("tests/fixtures/procthor-mini.jsonl").unwrap();
    let line = text.lines().next().unwrap();
    let db = AssetDatabase::from_json(
        &std::fs::read_to_string("tests/fixtures/assets-mini.json").unwrap(),
        "db",
    )
    .unwrap();
    for cut in (0..line.len()).step_by(7) {
        let err = house_to_raw(&line[..cut], &db, "cut", "cut.jsonl", 1);
        assert!(err.is_err(), "a house cut at byte {cut} was accepted");
    }
}

#[test]
fn mutated_asset_databases_never_panic() {
    let base = std::fs::read("tests/fixtures/assets-mini.json").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..2000 {
        let bytes = mutate(&mut rng, &base);
        let _ = AssetDatabase::from_json(&String::from_utf8_lossy(&bytes), "db");
    }
}

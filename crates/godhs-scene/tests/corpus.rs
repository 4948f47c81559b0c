//! The bad-input corpus: every malformed scene file gives its exact, snapshotted error, never a
//! panic. Files live in `tests/corpus/scene/`; add one and run `cargo insta review` (or
//! `INSTA_UPDATE=always cargo test`) to record its message.

use std::path::Path;

use godhs_scene::{load_scene, scene_from_str, SceneError};

fn corpus_files() -> Vec<std::path::PathBuf> {
    let dir = Path::new("tests/corpus/scene");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("the corpus directory exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

#[test]
fn corpus_has_at_least_25_cases() {
    assert!(corpus_files().len() >= 25, "only {} corpus files", corpus_files().len());
}

#[test]
fn every_corpus_file_is_rejected_with_its_snapshotted_error() {
    for path in corpus_files() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let err = match load_scene(&path) {
            Ok(_) => panic!("{} was accepted, but it is in the bad-input corpus", path.display()),
            Err(e) => e,
        };
        insta::assert_snapshot!(name, err.to_string());
    }
}

#[test]
fn the_base_of_the_corpus_is_valid() {
    let scene = load_scene(Path::new("tests/fixtures/valid-small.json")).unwrap();
    assert_eq!(scene.layout().carriers.len(), 2);
}

#[test]
fn fifty_megabytes_of_nesting_is_a_parse_error_not_a_crash() {
    for prefix in ["", "{\"format\": ", "{\"rooms\": [{\"polygon\": "] {
        let mut text = String::with_capacity(50 * 1024 * 1024 + 64);
        text.push_str(prefix);
        text.extend(std::iter::repeat_n('[', 50 * 1024 * 1024));
        match scene_from_str(&text, "nested.json") {
            Err(SceneError::Parse { .. }) => {}
            other => panic!("expected a parse error, got {other:?}"),
        }
    }
    let mut deep = String::from("{\"name\": ");
    deep.extend(std::iter::repeat_n("{\"a\": ", 200_000));
    let err = scene_from_str(&deep, "deep.json").unwrap_err();
    assert!(matches!(err, SceneError::Parse { .. }), "{err}");
}

#[test]
fn a_missing_file_names_the_path() {
    let err = load_scene(Path::new("tests/corpus/does-not-exist.json")).unwrap_err();
    assert!(err.to_string().contains("does-not-exist.json"), "{err}");
    assert!(matches!(err, SceneError::Io { .. }));
}

//! The committed JSON Schema (`schema/scene.schema.json`) must equal the one generated from the
//! raw types. After changing them, regenerate it with
//! `cargo run -p godhs -- scene schema --out schema/scene.schema.json`
//! (or run this test with `GODHS_UPDATE_SCHEMA=1`).

use godhs_scene::scene_schema_json;

const COMMITTED: &str = "../../schema/scene.schema.json";

#[test]
fn committed_schema_matches_the_code() {
    let generated = scene_schema_json();
    if std::env::var_os("GODHS_UPDATE_SCHEMA").is_some() {
        std::fs::write(COMMITTED, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(COMMITTED).unwrap_or_default();
    assert!(
        committed == generated,
        "schema/scene.schema.json has drifted from the raw types; regenerate it with \
         `cargo run -p godhs -- scene schema --out schema/scene.schema.json`"
    );
}

#[test]
fn schema_denies_unknown_fields_and_lists_features() {
    let schema: serde_json::Value = serde_json::from_str(&scene_schema_json()).unwrap();
    assert_eq!(schema["additionalProperties"], serde_json::json!(false));
    let text = schema.to_string();
    for f in ["top", "bottom", "sides", "inside", "open_passage"] {
        assert!(text.contains(f), "{f} missing from the schema");
    }
}

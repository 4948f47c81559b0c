//! The committed schema of `godhs.toml` must equal the one generated from the code
//! (regenerate: `GODHS_UPDATE_SCHEMA=1 cargo test -p godhs-reason --test schema`).

#[test]
fn committed_config_schema_matches_the_code() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../schema/godhs.toml.schema.json");
    let generated = godhs_reason::config_schema_json();
    if std::env::var_os("GODHS_UPDATE_SCHEMA").is_some() {
        std::fs::write(path, &generated).unwrap();
    }
    assert!(
        std::fs::read_to_string(path).unwrap_or_default() == generated,
        "schema/godhs.toml.schema.json has drifted; regenerate it"
    );
}

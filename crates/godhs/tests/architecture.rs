//! ARCHITECTURE.md's "may depend on" column is the law: every normal dependency of a workspace
//! crate on another workspace crate, as `cargo metadata` reports it, must be one the column
//! allows (tests and benches may use more: dev-dependencies are not checked).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

/// The crates each crate may depend on, read from the table in ARCHITECTURE.md.
fn allowed(names: &BTreeSet<String>) -> BTreeMap<String, BTreeSet<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let libraries: BTreeSet<String> = names.iter().filter(|n| *n != "godhs").cloned().collect();
    let mut out = BTreeMap::new();
    for line in text.lines().filter(|l| l.starts_with("| `godhs")) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let name = cells[0].trim_matches('`').to_owned();
        let rule = *cells.last().unwrap();
        let set: BTreeSet<String> = match rule {
            "nothing of ours" => BTreeSet::new(),
            "all crates" => names.iter().filter(|n| **n != name).cloned().collect(),
            "all library crates" => libraries.iter().filter(|n| **n != name).cloned().collect(),
            list => list.split(',').map(|c| c.trim().trim_matches('`').to_owned()).collect(),
        };
        out.insert(name, set);
    }
    out
}

#[test]
fn every_dependency_between_our_crates_is_one_the_architecture_allows() {
    let out = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let packages = meta["packages"].as_array().unwrap();
    let names: BTreeSet<String> =
        packages.iter().map(|p| p["name"].as_str().unwrap().to_owned()).collect();
    let allowed = allowed(&names);
    let mut problems = Vec::new();
    for p in packages {
        let name = p["name"].as_str().unwrap();
        let Some(may) = allowed.get(name) else {
            problems.push(format!("{name} has no row in ARCHITECTURE.md's table"));
            continue;
        };
        for d in p["dependencies"].as_array().unwrap() {
            let dep = d["name"].as_str().unwrap();
            let normal = d["kind"].is_null();
            if normal && names.contains(dep) && !may.contains(dep) {
                problems
                    .push(format!("{name} depends on {dep}, which ARCHITECTURE.md does not allow"));
            }
        }
    }
    assert!(problems.is_empty(), "{problems:#?}");
    // The boundary itself: search and plan see the robot, never the simulator.
    for c in ["godhs-search", "godhs-plan"] {
        assert!(!allowed[c].contains("godhs-sim"), "{c} may not depend on godhs-sim");
    }
}

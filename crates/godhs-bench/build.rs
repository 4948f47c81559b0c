//! Stamps the binary with the revision it is built from, so that a benchmark record names the
//! code that produced it, not the work tree it happened to run in.
//!
//! `GODHS_BUILD_GIT` is `git describe --always --dirty` of the workspace at build time, or
//! `unknown` where there is no git (a source archive). A builder without git can set
//! `GODHS_BUILD_GIT` in the environment; it is taken as given.
//!
//! The script runs again when the commit moves (`HEAD`, the branches, packed refs) or any
//! file under `crates/` or the workspace manifests changes, so a build from an edited tree says
//! `-dirty`. Those are the changes that rebuild the binary anyway.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-env-changed=GODHS_BUILD_GIT");
    let revision = match std::env::var("GODHS_BUILD_GIT") {
        Ok(given) if !given.trim().is_empty() => {
            let given = given.trim();
            // One line: cargo reads the script's output line by line.
            assert!(
                !given.chars().any(char::is_control),
                "GODHS_BUILD_GIT={given:?}: a revision is one line of text; fix: set it to one \
                 word such as `git describe --always --dirty` prints"
            );
            given.to_owned()
        }
        _ => from_git().unwrap_or_else(|| "unknown".to_owned()),
    };
    println!("cargo:rustc-env=GODHS_BUILD_GIT={revision}");
}

/// The workspace's revision, watching what would change it.
fn from_git() -> Option<String> {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR")?);
    let workspace = manifest.parent()?.parent()?.to_path_buf();
    for watched in ["crates", "Cargo.toml", "Cargo.lock"] {
        println!("cargo:rerun-if-changed={}", workspace.join(watched).display());
    }
    let git_dir = git(&workspace, &["rev-parse", "--absolute-git-dir"])?;
    let git_dir = Path::new(&git_dir);
    let refs = ["HEAD", "packed-refs", "refs/heads"].map(|p| git_dir.join(p));
    // A path that does not exist would make cargo run the script on every build.
    for watched in refs.iter().filter(|p| p.exists()) {
        println!("cargo:rerun-if-changed={}", watched.display());
    }
    git(&workspace, &["describe", "--always", "--dirty"])
}

/// One git command's trimmed output, or `None` where git is missing or fails.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout).trim().to_owned();
    (out.status.success() && !text.is_empty()).then_some(text)
}

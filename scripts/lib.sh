# Shared by the scripts and .ci/run (source it; it sets nothing else).
#
# godhs_bin [--all-features]: prints the path of the godhs binary that `cargo test --workspace`
# (with the same flags) builds for the command-line tests, building it when needed. The scripts
# run this binary instead of `cargo run -p godhs`: `cargo run` resolves features for one package,
# and `cargo build` leaves out the dev-dependencies' features, so either would compile
# dependencies and the workspace again after the tests' build.
godhs_bin() {
  cargo test -q --workspace "$@" --no-run --message-format=json-render-diagnostics \
    | python3 -c '
import json, sys
exe = None
for line in sys.stdin:
    try:
        m = json.loads(line)
    except ValueError:
        continue
    t = m.get("target", {})
    if m.get("reason") == "compiler-artifact" and t.get("name") == "godhs" \
            and t.get("kind") == ["bin"] and not m.get("profile", {}).get("test"):
        exe = m.get("executable")
if not exe:
    sys.exit("godhs_bin: cargo built no godhs binary")
print(exe)
'
}

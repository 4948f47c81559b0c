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

# write_run_md DEST COMMAND...: DEST/run.md naming the command, the git revision (RESULTS_GIT
# when set: take it before the run writes anything tracked), the build of the binary that wrote
# DEST/episodes.jsonl.gz where there is one, the machine and the date.
write_run_md() {
  local dest="$1"
  shift
  mkdir -p "$dest"
  {
    echo "# How this was measured"
    echo
    echo "- Command: \`$*\`"
    echo "- Git: ${RESULTS_GIT:-$(git describe --always --dirty 2>/dev/null || echo unknown)}"
    if [ -f "$dest/episodes.jsonl.gz" ]; then
      echo "- Build (the binary that wrote the records, their \`provenance.build\`): $(gzip -dc "$dest/episodes.jsonl.gz" | head -n 1 \
        | python3 -c 'import json, sys; print(json.loads(sys.stdin.read()).get("provenance", {}).get("build") or "not recorded")')"
    fi
    echo "- Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo)"
    echo "- Date: $(date -u +%Y-%m-%d)"
  } > "$dest/run.md"
}

# publish_results SRC DEST COMMAND...: copies a benchmark's summary (summary.md, .json, .csv
# where present, and episodes.jsonl gzipped, so `godhs bench compare` can pair a later run
# against it after `gunzip -k`) from SRC to DEST under docs/results/, with run.md
# (write_run_md). DEST's own README.md is left alone.
publish_results() {
  local src="$1" dest="$2"
  shift 2
  mkdir -p "$dest"
  for f in summary.md summary.json summary.csv; do
    if [ -f "$src/$f" ]; then cp "$src/$f" "$dest/$f"; fi
  done
  if [ -f "$src/episodes.jsonl" ]; then gzip -9nc "$src/episodes.jsonl" > "$dest/episodes.jsonl.gz"; fi
  write_run_md "$dest" "$@"
}

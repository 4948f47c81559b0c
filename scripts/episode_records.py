"""Reading `godhs bench search` records, for the scripts beside this file (stdlib only).

- `read(path)`: the records of a run folder (its episodes.jsonl, or the episodes.jsonl.gz that
  docs/results/ keeps) or of the file itself, gzipped or not, parsed; a missing file or a line
  that is not JSON exits with status 2 naming it.
- `without_wall(v)`: a record with what a wall clock decides taken out (fields named `wall_ms`,
  `wall_*` or `*_wall_ms`).
- `search_command(...)`: the `godhs search` that replays one record (its house, exploration and
  search seeds, target, strategy, budgets, ablations and settings, the detector preset's numbers
  as its provenance lists them).
"""

import gzip
import json
import os
import sys

DETECTOR_KEYS = (
    "miss_probability",
    "miss_per_m",
    "miss_grazing",
    "miss_occluded",
    "false_per_view",
    "confusion_probability",
    "position_sigma_m",
)


def fail(msg):
    print(f"{os.path.basename(sys.argv[0])}: {msg}", file=sys.stderr)
    sys.exit(2)


def read(path):
    if os.path.isdir(path):
        plain = os.path.join(path, "episodes.jsonl")
        path = plain if os.path.exists(plain) else plain + ".gz"
    if not os.path.exists(path):
        fail(f"{path} does not exist; give a `godhs bench search` folder or its episodes.jsonl")
    opener = gzip.open if path.endswith(".gz") else open
    out = []
    with opener(path, "rt", encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                out.append(json.loads(line))
            except ValueError as e:
                fail(f"{path}:{n}: not a JSON record ({e})")
    return out


def without_wall(v):
    if isinstance(v, dict):
        return {
            k: without_wall(x)
            for k, x in v.items()
            if not (k == "wall_ms" or k.startswith("wall_") or k.endswith("_wall_ms"))
        }
    if isinstance(v, list):
        return [without_wall(x) for x in v]
    return v


def search_command(r, godhs, houses, assets, config, objective=None):
    """The replaying command of record `r`; the detector's numbers go to the file `config`.

    `objective` replaces the record's godhs-plus objective where given.
    """
    p = r["provenance"]
    cmd = [
        godhs, "search",
        "--scene", houses, "--index", str(r["index"]),
        "--seed", str(r["explore_seed"]), "--search-seed", str(r["seed"]),
        "--target", r["target"], "--strategy", r["strategy"],
        "--reasoning-s", repr(float(p["reasoning_s_per_call"])),
        "--max-time-s", repr(float(p["max_time_s"])),
        "--max-calls", str(p["max_reasoner_calls"]),
        "--json",
    ]
    if assets:
        cmd += ["--assets", assets]
    if not p.get("dynamic", True):
        cmd.append("--no-dynamic")
    if not p.get("leftovers", True):
        cmd.append("--no-leftovers")
    settings = {k: p.get(k) for k in ("objective", "confirm_view", "fit_target_m", "detector_seed")}
    if objective is not None:
        settings["objective"] = objective
    for key, value in settings.items():
        if value is not None:
            cmd += ["--" + key.replace("_", "-"), str(value)]
    preset = r.get("noise", "none")
    numbers = dict(p.get("noise", [])).get(preset)
    if numbers is None and preset != "none":
        fail(f"record {r['house_no']}/{r['target']}/{r['strategy']} names detector preset "
             f"{preset!r}, which its provenance does not list")
    if numbers is not None:
        lines = ["[detector]", f'preset = "{preset}"']
        lines += [f"{k} = {float(numbers[k])!r}" for k in DETECTOR_KEYS if k in numbers]
        with open(config, "w", encoding="utf-8") as f:
            f.write("\n".join(lines) + "\n")
        cmd += ["--config", config]
    return cmd

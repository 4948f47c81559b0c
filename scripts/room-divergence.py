#!/usr/bin/env python3
"""Where godhs-plus's rooms go: the episodes of a `godhs bench search` run with strategies godhs
and godhs-plus where one of the two finds the target in the first room it enters and the other
does not, each traced again with `godhs search` and sorted by what the first choice was.

Usage:
  scripts/room-divergence.py RUN_DIR HOUSES.jsonl [--assets FILE] [--godhs BIN] [--traces DIR]
                             [--objective units|time]

RUN_DIR holds the run's episodes.jsonl (or give the file, gzipped as docs/results keeps it); HOUSES.jsonl is the ProcTHOR file
the run read (the record's index is its place there); --assets defaults to the
asset-database.json beside it. Each episode is traced for both strategies with the command
that replays its record (scripts/episode_records.py, as scripts/replay-episodes runs it;
--objective overrides the record's); the traces are kept in --traces (default: a temporary
folder) and reused when there.

Printed: per episode, the first room each strategy enters, the probability SortRooms gave it,
godhs-plus's first carrier, the top rooms; then the counts by
  tie        the two most probable rooms have the same probability (SortRooms cannot tell them
             apart: rooms of one type),
  who wins   which strategy found the target in its first room,
  start      whether godhs-plus's first carrier lies in GODHS's first room.
A diagnostic for docs/experiments (no figure of the benchmark depends on it); stdlib only.
"""
import argparse
import collections
import json
import os
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
from episode_records import read, search_command  # noqa: E402

TIE = 1e-3  # SortRooms probabilities this close are the same room to the reasoner


def records(path):
    by_episode = collections.defaultdict(dict)
    for r in read(path):
        if r.get("status") != "ok" or r.get("noise", "none") != "none":
            continue
        by_episode[(r["house_no"], r["episode"])][r["strategy"]] = r
    return by_episode


def trace(args, r, strategy):
    out = os.path.join(args.traces, f"{r['house_no']}-{r['episode']}-{strategy}.jsonl")
    if not os.path.exists(out):
        config = os.path.join(args.traces, "godhs.toml")
        cmd = search_command(dict(r, strategy=strategy), args.godhs, args.houses, args.assets,
                             config, objective=args.objective) + ["--trace", out]
        done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            sys.exit(f"room-divergence: {' '.join(cmd)} failed: {done.stderr.strip()}")
    with open(out, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def first(events, pred):
    return next((e for e in events if pred(e)), None)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run")
    p.add_argument("houses")
    p.add_argument("--assets")
    p.add_argument("--godhs", default="target/release/godhs")
    p.add_argument("--traces")
    p.add_argument("--objective", choices=["units", "time"],
                   help="godhs-plus's objective for the traces (default: the record's)")
    args = p.parse_args()
    if not os.path.exists(args.godhs):
        sys.exit(f"room-divergence: {args.godhs} is missing; fix: cargo build --release -p godhs")
    if not os.path.exists(args.houses):
        sys.exit(f"room-divergence: {args.houses} is missing; fix: pass the run's houses file")
    beside = os.path.join(os.path.dirname(args.houses), "asset-database.json")
    if not args.assets and os.path.exists(beside):
        args.assets = beside
    args.traces = args.traces or tempfile.mkdtemp(prefix="room-divergence-")
    os.makedirs(args.traces, exist_ok=True)
    counts = collections.Counter()
    for key, by in sorted(records(args.run).items()):
        if "godhs" not in by or "godhs-plus" not in by:
            continue
        g_one = by["godhs"]["metrics"]["rooms"][0] == 1
        p_one = by["godhs-plus"]["metrics"]["rooms"][0] == 1
        if g_one == p_one:
            continue
        g, pl = trace(args, by["godhs"], "godhs"), trace(args, by["godhs-plus"], "godhs-plus")
        rooms = first(pl, lambda e: e["event"] == "decision" and e["query"] == "sort_rooms")
        entered = first(g, lambda e: e["event"] == "enter_room")
        classified = first(g, lambda e: e["event"] == "decision"
                           and e["query"] == "classify_carrier")
        belief = first(pl, lambda e: e["event"] == "belief")
        if not (rooms and entered and classified and belief):
            print(f"{key}: a trace lacks a step (skipped)")
            continue
        probs = list(zip(rooms["answer"], rooms.get("probabilities") or []))
        tie = len(probs) > 1 and abs(probs[0][1] - probs[1][1]) < TIE
        same_start = belief["carrier"] in classified["candidates"]
        k = ("tie" if tie else "no tie", "godhs wins" if g_one else "godhs-plus wins",
             "godhs-plus starts in godhs's room" if same_start else "godhs-plus starts elsewhere")
        counts[k] += 1
        p_room = dict(probs).get(entered["room"], 0.0)
        print(f"house {key[0]} episode {key[1]} {by['godhs']['target']}: godhs first room "
              f"{entered['room']} ({entered.get('room_type')}, {p_room:.3f}), godhs-plus first "
              f"carrier {belief['carrier']} (p {belief['p']:.3f}); top rooms "
              f"{[(r, round(x, 3)) for r, x in probs[:4]]}; {', '.join(k)}")
    print()
    for k in sorted(counts):
        print(f"{counts[k]:4d}  {' / '.join(k)}")


if __name__ == "__main__":
    main()

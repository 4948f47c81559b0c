#!/usr/bin/env python3
"""Writes crates/godhs-robot/robot/panda_capsules.json, the Panda's coarse collision capsules in
godhs's own format, from the numbers in ../shared/data/robots/panda_capsules.json (Franka's
self-collision volumes, with their source).

Each capsule becomes a segment between two points (metres, in the frame of its link as
panda.urdf defines it) and a radius; volumes given in a rotated frame (link7's, yaw +pi/4) are
rotated into the link's frame here, so the Rust side needs no special case.

Usage: scripts/build-capsules.py [SHARED_DIR]   (default ../shared)
"""
import json
import math
import sys
from pathlib import Path

root = Path(__file__).resolve().parent.parent
shared = Path(sys.argv[1]) if len(sys.argv) > 1 else root.parent / "shared"
src = json.loads((shared / "data/robots/panda_capsules.json").read_text())
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def yaw(v, angle):
    c, s = math.cos(angle), math.sin(angle)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


out = []
for cap in src["capsules"]:
    centre = tuple(cap["center_xyz"])
    axis = AXES[cap["axis"]]
    if "rotated by yaw +pi/4" in cap.get("frame", ""):
        centre, axis = yaw(centre, math.pi / 4), yaw(axis, math.pi / 4)
    half = cap["length"] / 2.0
    a = [round(centre[i] - half * axis[i], 6) for i in range(3)]
    b = [round(centre[i] + half * axis[i], 6) for i in range(3)]
    out.append({"link": cap["link"], "a": a, "b": b, "radius_m": cap["radius"]})

doc = {
    "format": "godhs-arm-capsules/1",
    "source": "Franka's coarse self-collision volumes of the Panda (franka_description, "
    "robots/common/franka_arm.xacro and end_effectors/common/franka_hand.xacro; Apache-2.0), "
    "as listed in shared/data/robots/panda_capsules.json; converted by scripts/build-capsules.py",
    "capsules": out,
}
dest = root / "crates/godhs-robot/robot/panda_capsules.json"
lines = ",\n".join("  " + json.dumps(c) for c in out)
head = json.dumps({k: v for k, v in doc.items() if k != "capsules"}, indent=1)[:-2]
dest.write_text(head + ',\n "capsules": [\n' + lines + "\n ]\n}\n")
print(f"wrote {dest} ({len(out)} capsules)")

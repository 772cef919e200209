#!/usr/bin/env python3
"""Independent check of the BVH export: bvhio (PyPI), not the project's reader, parses the exported file
and computes world joint positions; they must equal the library's (BodyKinematics) within 1e-6 m.

Usage: bvh_peer_positions.py DIR   with DIR/export.bvh and DIR/positions.csv (frame,joint,x,y,z in the
library's Z-up world, metres), as tests/apps/test_bvh_export.cpp writes them with IMUPOSE_BVH_PEER_DIR.
The exported file is Y-up (like the recordings): world (x, y, z) = file (x, -z, y).
bvhio computes in single precision (PyGLM), hence the tolerance of 1e-6 m rather than 1e-9.
"""
import csv
import sys
from pathlib import Path

import bvhio

TOLERANCE_M = 1e-6


def main() -> int:
    folder = Path(sys.argv[1])
    expected = {}
    with open(folder / "positions.csv", newline="") as f:
        for row in csv.DictReader(f):
            expected[(int(row["frame"]), row["joint"])] = (float(row["x"]), float(row["y"]), float(row["z"]))
    root = bvhio.readAsHierarchy(str(folder / "export.bvh"))
    joints = root.layout()
    frames = 1 + max(frame for frame, _ in expected)
    worst = 0.0
    compared = 0
    for frame in range(frames):
        root.loadPose(frame)
        for joint, _, _ in joints:
            p = joint.PositionWorld
            world = (p.x, -p.z, p.y)
            e = expected[(frame, joint.Name)]
            d = sum((a - b) ** 2 for a, b in zip(world, e)) ** 0.5
            worst = max(worst, d)
            compared += 1
    names = {name for _, name in expected}
    if compared != len(expected) or len(joints) != len(names):
        print(f"bvh_peer_positions: bvhio read {len(joints)} joints x {frames} frames, expected {len(names)} joints"
              f" ({len(expected)} positions)")
        return 1
    print(f"bvh_peer_positions: {compared} joint positions ({len(joints)} joints x {frames} frames), "
          f"largest difference {worst:.3g} m (tolerance {TOLERANCE_M:g} m)")
    return 0 if worst <= TOLERANCE_M else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The Python LCM example's joint positions (scripts/imupose_body.py) against the library's.

Usage: body_positions_check.py DIR --types <build>/lcmtypes/python   with DIR/session.lcmlog (skeleton_t,
pose_t) and DIR/positions.csv (seq,segment,x,y,z from imupose::BodyKinematics), as
tests/apps/test_poseexport.cpp writes them with IMUPOSE_PY_BODY_DIR. Reads the log with the pip `lcm`
package's EventLog; every position must agree within 1e-9 m.
"""
import argparse
import csv
import sys
from pathlib import Path

TOLERANCE_M = 1e-9


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--types", required=True)
    args = ap.parse_args()
    sys.path.insert(0, args.types)
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
    import lcm
    from imupose import pose_t, skeleton_t
    from imupose_body import Body

    folder = Path(args.dir)
    expected = {}
    with open(folder / "positions.csv", newline="") as f:
        for row in csv.DictReader(f):
            expected[(int(row["seq"]), row["segment"])] = (float(row["x"]), float(row["y"]), float(row["z"]))
    body = None
    worst = 0.0
    compared = 0
    for event in lcm.EventLog(str(folder / "session.lcmlog"), "r"):
        if event.channel == "IMUPOSE_SKELETON" and body is None:
            body = Body.from_skeleton(skeleton_t.decode(event.data))
        elif event.channel == "IMUPOSE_POSE":
            if body is None:
                print("body_positions_check: a pose before the first skeleton_t")
                return 1
            p = pose_t.decode(event.data)
            for name, got in zip(body.names, body.positions(p.joint_angles)):
                e = expected[(p.seq, name)]
                worst = max(worst, sum((a - b) ** 2 for a, b in zip(got, e)) ** 0.5)
                compared += 1
    if compared != len(expected):
        print(f"body_positions_check: compared {compared} positions, expected {len(expected)}")
        return 1
    print(f"body_positions_check: {compared} joint positions, largest difference {worst:.3g} m "
          f"(tolerance {TOLERANCE_M:g} m)")
    return 0 if worst <= TOLERANCE_M else 1


if __name__ == "__main__":
    sys.exit(main())

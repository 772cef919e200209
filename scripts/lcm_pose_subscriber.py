#!/usr/bin/env python3
"""Prints (or plots) live imupose poses from LCM: an example subscriber for users.

Needs the pip package `lcm` and the Python message types that the build generates into
<build>/lcmtypes/python (lcm-gen). Usage:
    PYTHONPATH=build-dir/lcmtypes/python python3 scripts/lcm_pose_subscriber.py [--count N] [--plot]
    (or pass --types build-dir/lcmtypes/python)
Inside this project's machines multicast must stay in a private network namespace: wrap both the
daemon and this script in scripts/netns-run (see README).
With --positions it also prints where the body's end points are (joint positions computed from the
skeleton_t tree and the angles, scripts/imupose_body.py: the same as the C++ library's BodyKinematics).
"""
import argparse
import math
import os
import select
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from imupose_body import Body  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="", help="LCM URL (default: LCM's default / LCM_DEFAULT_URL)")
    ap.add_argument("--channel", default="IMUPOSE_POSE", help="pose channel")
    ap.add_argument("--skeleton-channel", default="IMUPOSE_SKELETON")
    ap.add_argument("--types", default="", help="folder with the generated imupose Python types")
    ap.add_argument("--count", type=int, default=0, help="exit after N poses (0: until Ctrl-C)")
    ap.add_argument("--timeout", type=float, default=0.0, help="exit after this many seconds (0: none)")
    ap.add_argument("--joints", type=int, default=6, help="joints shown per line")
    ap.add_argument("--plot", action="store_true", help="live plot of the first joints (needs matplotlib)")
    ap.add_argument("--positions", action="store_true",
                    help="also print the positions (metres, Z up, pelvis at 0) of the body's end segments")
    args = ap.parse_args()
    if args.types:
        sys.path.insert(0, args.types)
    try:
        import lcm
        from imupose import pose_t, skeleton_t
    except ImportError as e:
        print(f"lcm_pose_subscriber: {e}: pip install lcm, and put <build>/lcmtypes/python on PYTHONPATH "
              "(or pass --types)", file=sys.stderr)
        return 2

    names = {"joints": [], "activities": [], "body": None}
    state = {"count": 0, "t": [], "y": []}

    def on_skeleton(_channel, data):
        m = skeleton_t.decode(data)
        if not names["joints"]:
            print(f"model {m.model_id}: {m.num_joints} joints, activities {list(m.activity_names)}, "
                  f"sites {list(m.site_names)}")
        names["joints"] = list(m.joint_names)
        names["activities"] = list(m.activity_names)
        names["body"] = Body.from_skeleton(m)

    def on_pose(_channel, data):
        p = pose_t.decode(data)
        state["count"] += 1
        acts = names["activities"]
        act = acts[p.window_class] if 0 <= p.window_class < len(acts) else str(p.window_class)
        flags = []
        if p.status & pose_t.STATUS_DEGRADED:
            flags.append(f"DEGRADED(sites={p.degraded_sites:#x})")
        if p.status & pose_t.STATUS_CALIBRATING:
            flags.append("CALIBRATING")
        # Older generated types (before the constant) still decode: the bit is 16 on the wire.
        if p.status & getattr(pose_t, "STATUS_LOW_CONFIDENCE", 16):
            flags.append("LOW_CONFIDENCE")
        shown = []
        for j in range(min(args.joints, p.num_joints)):
            n = names["joints"][j] if j < len(names["joints"]) else f"j{j}"
            # sigma of this joint: its own when the variance is per joint, else the shared one
            v = None
            if p.num_variance == p.num_joints:
                v = p.variance[j]
            elif p.num_variance >= 1:
                v = p.variance[0]
            sd = f"±{math.degrees(math.sqrt(max(v, 0.0))):.1f}" if v is not None else ""
            shown.append(f"{n}={math.degrees(p.joint_angles[j]):.1f}{sd}")
        print(f"seq {p.seq} activity {act} latency {p.latency_us} us {' '.join(flags)} | {' '.join(shown)}",
              flush=True)
        body = names["body"]
        if args.positions and body is not None and len(p.joint_angles) == len(body.dof_joint):
            pos = body.positions(p.joint_angles)
            leaves = [j for j in range(len(body.names)) if j not in body.parents]
            print("    " + " ".join(f"{body.names[j]}=({pos[j][0]:.2f},{pos[j][1]:.2f},{pos[j][2]:.2f})"
                                    for j in leaves), flush=True)
        if args.plot:
            state["t"].append(p.utime * 1e-6)
            state["y"].append([math.degrees(a) for a in p.joint_angles[: args.joints]])

    lc = lcm.LCM(args.url) if args.url else lcm.LCM()
    lc.subscribe(args.channel, on_pose)
    lc.subscribe(args.skeleton_channel, on_skeleton)

    plt = None
    if args.plot:
        import matplotlib.pyplot as plt  # noqa: F811
        plt.ion()
        fig, ax = plt.subplots()
    t0 = time.monotonic()
    last_draw = 0.0
    try:
        while True:
            if args.count and state["count"] >= args.count:
                break
            if args.timeout and time.monotonic() - t0 >= args.timeout:
                break
            r, _, _ = select.select([lc.fileno()], [], [], 0.05)
            if r:
                lc.handle()
            if plt is not None and time.monotonic() - last_draw > 0.2 and state["y"]:
                last_draw = time.monotonic()
                ax.clear()
                t = state["t"][-500:]
                ys = state["y"][-500:]
                for j in range(len(ys[0])):
                    label = names["joints"][j] if j < len(names["joints"]) else f"j{j}"
                    ax.plot(t, [y[j] for y in ys], label=label)
                ax.set_xlabel("utime [s]")
                ax.set_ylabel("angle [deg]")
                ax.legend(loc="upper left", fontsize="small")
                plt.pause(0.001)
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())

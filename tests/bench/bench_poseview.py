#!/usr/bin/env python3
"""Benchmark: poseview's CPU while it follows poseserver at 100 poses/s from 4 sensor sites at 100 Hz each,
with a page stream attached, and poseserver's pose_t.latency_us (newest sample read -> pose handed to LCM)
without and with the viewer, measured in one run (this shared VM varies run to run; compare within a run).

The input is the shipped demo recording (30 Hz) resampled to 100 Hz per site (angles unwrapped and
interpolated linearly), replayed through the demo model with frames on the master site: one pose per
master sample. Multicast stays in a private network namespace (the script re-executes itself through
scripts/netns-run).

Usage: tests/bench/bench_poseview.py [--build DIR] [--duration S] [--streams N] [--baseline DIR] [--rounds R]
  --build DIR     build tree with poseserver, poseview, posesub (default: build)
  --duration S    seconds per phase (default 60)
  --streams N     page streams (Server-Sent Events readers) attached to poseview (default 1)
  --baseline DIR  also run the poseview of this other build tree (e.g. of main), at the same time as
                  --build's against the same poseserver (port 8081, its own streams): both are
                  compared in the same seconds of a shared machine
  --rounds R      how often the two viewer phases are repeated (default 1; medians matter on a shared VM)
Phases: without poseview; per round: poseview with the streams, poseview without streams; without
poseview again (the spread of the two outer phases is the machine's drift). Prints per phase: poses
received, latency_us p50/p99, CPU of poseserver; per viewer its CPU (% of one core) and events/s per
stream; at the end each viewer's median CPU and the load average.
"""
import argparse
import http.client
import math
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import threading
import time

here = pathlib.Path(__file__).resolve().parent
root = here.parent.parent


def resample(src, dst, rate_hz=100.0):
    by_site = {}
    for line in src.read_text().splitlines():
        if not line or line.startswith("#") or line.startswith("utime"):
            continue
        t, site, *ypr = line.split(",")
        by_site.setdefault(site, []).append((int(t), [float(v) for v in ypr]))
    out = []
    for site, rows in by_site.items():
        # unwrap each angle so interpolation never crosses the +-pi seam the long way round
        for k in range(3):
            for i in range(1, len(rows)):
                d = rows[i][1][k] - rows[i - 1][1][k]
                rows[i][1][k] -= 2 * math.pi * round(d / (2 * math.pi))
        step = int(1e6 / rate_hz)
        j = 0
        for t in range(rows[0][0], rows[-1][0] + 1, step):
            while j + 1 < len(rows) - 1 and rows[j + 1][0] <= t:
                j += 1
            (t0, a), (t1, b) = rows[j], rows[min(j + 1, len(rows) - 1)]
            w = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
            v = [math.remainder(a[k] + w * (b[k] - a[k]), 2 * math.pi) for k in range(3)]
            out.append((t, site, v))
    out.sort(key=lambda r: r[0])
    with open(dst, "w") as f:
        f.write("utime,site,yaw_rad,pitch_rad,roll_rad\n")
        for t, site, v in out:
            f.write(f"{t},{site},{v[0]!r},{v[1]!r},{v[2]!r}\n")


def cpu_seconds(pid):
    f = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


class Poses:
    """posesub --csv in a thread: counts poses and keeps latency_us."""

    def __init__(self, build):
        self.p = subprocess.Popen([str(build / "apps/posesub/posesub"), "--csv"], stdout=subprocess.PIPE, text=True)
        self.lat, self.lock = [], threading.Lock()
        threading.Thread(target=self.read, daemon=True).start()

    def read(self):
        for line in self.p.stdout:
            if line.startswith("pose,"):
                with self.lock:
                    self.lat.append(int(line.split(",")[7]))

    def take(self):
        with self.lock:
            v, self.lat = self.lat, []
        return v

    def stop(self):
        self.p.terminate()
        self.p.wait()


class Stream:
    """One page stream: reads /api/events and counts events."""

    def __init__(self, port):
        self.events, self.stop_flag = 0, False
        self.t = threading.Thread(target=self.run, args=(port,), daemon=True)
        self.t.start()

    def run(self, port):
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        c.request("GET", "/api/events")
        r = c.getresponse()
        buf = b""
        while not self.stop_flag:
            chunk = r.read1(65536)
            if not chunk:
                break
            buf += chunk
            n = buf.count(b"\n\n")
            if n:
                self.events += n
                buf = buf[buf.rfind(b"\n\n") + 2:]
        c.close()


def percentile(v, q):
    s = sorted(v)
    return s[min(len(s) - 1, int(q * len(s)))] if s else float("nan")


def phase(name, duration, poses, server, viewers=()):
    """Measures one phase. `viewers`: (label, process, streams) running meanwhile; returns each one's CPU
    (% of one core) by label."""
    poses.take()
    c0 = cpu_seconds(server.pid)
    v0 = [cpu_seconds(v.pid) for _, v, _ in viewers]
    e0 = [[s.events for s in streams] for _, _, streams in viewers]
    t0 = time.monotonic()
    time.sleep(duration)
    dt = time.monotonic() - t0
    lat = poses.take()
    print(f"{name:<24} poses {len(lat):6d} ({len(lat) / dt:5.1f}/s)  latency_us p50 {percentile(lat, 0.5):5} "
          f"p99 {percentile(lat, 0.99):5}  poseserver CPU {100 * (cpu_seconds(server.pid) - c0) / dt:5.2f} %",
          flush=True)
    cpu = {}
    for (label, viewer, streams), c, e in zip(viewers, v0, e0):
        cpu[label] = 100 * (cpu_seconds(viewer.pid) - c) / dt
        line = f"  {label:<22} poseview CPU {cpu[label]:5.2f} %"
        if streams:
            line += "  events/s per stream " + " ".join(f"{(s.events - n) / dt:.1f}" for s, n in zip(streams, e))
        print(line, flush=True)
    return cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=str(root / "build"))
    ap.add_argument("--duration", type=float, default=60)
    ap.add_argument("--streams", type=int, default=1)
    ap.add_argument("--baseline", default=None)
    ap.add_argument("--rounds", type=int, default=1)
    a = ap.parse_args()
    if a.duration <= 0 or a.streams < 1 or a.rounds < 1:
        ap.error("--duration must be > 0, --streams >= 1 and --rounds >= 1")
    if a.baseline and not (pathlib.Path(a.baseline) / "apps/poseview/poseview").exists():
        ap.error(f"--baseline {a.baseline}: no apps/poseview/poseview in that build tree")
    if os.environ.get("IMUPOSE_BENCH_IN_NETNS") != "1":
        env = dict(os.environ, IMUPOSE_BENCH_IN_NETNS="1")
        os.execvpe(str(root / "scripts/netns-run"), [str(root / "scripts/netns-run"), sys.executable, __file__] +
                   sys.argv[1:], env)
    build = pathlib.Path(a.build)
    work = pathlib.Path(tempfile.mkdtemp(prefix="imupose-bench-poseview-"))
    log = work / "sensors_100hz.csv"
    resample(root / "models/demo/demo_sensors.csv", log)
    cfg = (root / "models/poseserver-demo.yaml").read_text()
    cfg = cfg.replace("model: demo/", f"model: {root}/models/demo/").replace("path: demo/demo_sensors.csv", f"path: {log}")
    (work / "server.yaml").write_text(cfg)
    server = subprocess.Popen([str(build / "apps/poseserver/poseserver"), "--config", str(work / "server.yaml")],
                              stderr=open(work / "server.log", "w"))
    poses = Poses(build)
    trees = [("this build", build)] + ([("baseline", pathlib.Path(a.baseline))] if a.baseline else [])
    cpu = {label: ([], []) for label, _ in trees}
    viewers = []
    try:
        time.sleep(3)  # warm-up: model loaded, poses flowing
        print(f"bench_poseview: 4 sites x 100 Hz (demo recording resampled), {a.duration:g} s per phase")
        phase("without poseview", a.duration, poses, server)
        # All viewers follow the same poseserver at the same time, each on its own port: compared in
        # the same seconds of this shared machine.
        for k, (label, tree) in enumerate(trees):
            viewers.append((label, subprocess.Popen(
                [str(tree / "apps/poseview/poseview"), "--listen", f"127.0.0.1:{8080 + k}"],
                stderr=open(work / f"view-{k}.log", "w")), 8080 + k))
        time.sleep(1.5)
        for r in range(a.rounds):
            streams = {label: [Stream(port) for _ in range(a.streams)] for label, _, port in viewers}
            time.sleep(1.5)
            got = phase(f"poseview + {a.streams} stream(s)", a.duration, poses, server,
                        [(label, v, streams[label]) for label, v, _ in viewers])
            for s in (s for ss in streams.values() for s in ss):
                s.stop_flag = True
            time.sleep(0.5)
            idle = phase("poseview, no stream", a.duration, poses, server, [(label, v, []) for label, v, _ in viewers])
            for label in cpu:
                cpu[label][0].append(got[label])
                cpu[label][1].append(idle[label])
        for _, v, _ in viewers:
            v.terminate()
            v.wait()
        viewers = []
        phase("without poseview again", a.duration, poses, server)  # the machine's drift over the run
        load = os.getloadavg()
        for label, (with_streams, without) in cpu.items():
            print(f"{label:<11} poseview CPU median over {a.rounds} round(s): {statistics.median(with_streams):.2f} % "
                  f"with {a.streams} stream(s), {statistics.median(without):.2f} % without", flush=True)
        print(f"load average at the end: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    finally:
        for p in [v for _, v, _ in viewers] + [server]:
            if p.poll() is None:
                p.terminate()
                p.wait()
        poses.stop()


if __name__ == "__main__":
    sys.exit(main())

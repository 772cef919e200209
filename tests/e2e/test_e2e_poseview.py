#!/usr/bin/env python3
"""End-to-end: headless Chromium opens poseview's page while poseview follows a poseserver replay of the
demo recording over UDP multicast. Must run inside a private network namespace (ctest wraps it in
scripts/netns-run); it refuses to run where multicast could leave the machine.

What it proves, from screenshots and the rendered DOM:
  - a figure is drawn: enough bright (bone/joint) pixels in the figure area;
  - it moves: two screenshots some poses apart differ in the figure area;
  - a sensor that stops (the replay's right_shin ends before the last pass of the recording) is shown
    degraded or missing;
  - a wrong token is refused, a right one admitted; a path outside the page's assets is refused;
    a non-loopback --listen without a token is a usage error.
Usage: test_e2e_poseview.py BUILD_DIR SOURCE_DIR
"""
import http.client
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "support"))
import png_pixels  # noqa: E402

build, source = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()
POSESERVER = build / "apps/poseserver/poseserver"
POSEVIEW = build / "apps/poseview/poseview"
DEMO = source / "models/demo"
WINDOW = (1000, 700)
# The page's fixed layout (poseview.css): header 40 px, panel 320 px on the right; the view buttons
# sit in the figure area's top 50 px and the legend in its bottom 40 px.
FIGURE_BOX = (0, 40 + 50, WINDOW[0] - 320, WINDOW[1] - 40)
BRIGHT = 150          # bones are #e8ecf2, joints saturated; grid, text and background stay below
MIN_FIGURE_PIXELS = 400
MIN_MOVED_PIXELS = 50
STOPPED_SITE = "right_shin"
PASSES = 4          # of the demo recording with every site
SILENT_PASSES = 3   # then without STOPPED_SITE
TOKEN = "e2e-token-0123456789abcdef"
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def multicast_stays_here():
    routes = subprocess.run(["ip", "route", "show", "table", "all"], capture_output=True, text=True).stdout
    links = subprocess.run(["ip", "-o", "link"], capture_output=True, text=True).stdout
    return "224.0.0.0/4 dev lo" in routes and all(": lo:" in l for l in links.splitlines() if l.strip())


def get(port, path, headers=None, host="127.0.0.1"):
    c = http.client.HTTPConnection(host, port, timeout=10)
    c.request("GET", path, headers=headers or {})
    r = c.getresponse()
    body = r.read()
    c.close()
    return r.status, body


def snapshot(port, query=""):
    """The viewer's snapshot, or None while it is not (yet) serving."""
    try:
        status, body = get(port, "/api/pose.json" + query)
    except OSError:
        return None
    return json.loads(body) if status == 200 else None


def wait_for(pred, limit_s=30.0):
    t0 = time.time()
    while time.time() - t0 < limit_s:
        v = pred()
        if v:
            return v
        time.sleep(0.05)
    return None


def chromium(url, *, screenshot=None, dump_dom=False):
    # --timeout, not --virtual-time-budget: the page's event stream never ends, virtual time would wait.
    args = ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
            f"--window-size={WINDOW[0]},{WINDOW[1]}", "--timeout=4000"]
    args += [f"--screenshot={screenshot}"] if screenshot else []
    args += ["--dump-dom"] if dump_dom else []
    r = subprocess.run(args + [url], capture_output=True, text=True, timeout=90)
    return r.stdout


def page_dom(url, rendered, tries=3):
    """The page's DOM once `rendered(dom)` holds, or the last try's: a busy machine can take longer than
    one --timeout to run the page's script."""
    for _ in range(tries):
        dom = chromium(url, dump_dom=True)
        if rendered(dom):
            break
    return dom


def write_replay_log(path):
    """The demo recording seven times back to back (about 45 s); right_shin is silent in the last three
    passes. So the screenshots of a moving figure have 26 s even on a slow machine, and the page is
    looked at long before the replay ends (at its end the input is closed and re-opened, from the start)."""
    lines = [l for l in (DEMO / "demo_sensors.csv").read_text().splitlines() if l and not l.startswith("#")]
    header, records = lines[0], [l.split(",") for l in lines[1:]]
    period = max(int(r[0]) for r in records) + 33333
    with open(path, "w") as out:
        out.write(header + "\n")
        for n in range(PASSES + SILENT_PASSES):
            for r in records:
                if n >= PASSES and r[1] == STOPPED_SITE:
                    continue
                out.write(",".join([str(int(r[0]) + n * period)] + r[1:]) + "\n")


def write_config(work, log):
    text = (source / "models/poseserver-demo.yaml").read_text()
    text = text.replace("model: demo/", f"model: {DEMO}/").replace("path: demo/demo_sensors.csv", f"path: {log}")
    text = text.replace("loop: 1", "loop: 0")
    cfg = work / "poseserver.yaml"
    cfg.write_text(text)
    return cfg


def main():
    if not multicast_stays_here():
        print("test_e2e_poseview: not inside a private network namespace (run through scripts/netns-run)")
        return 1
    if shutil.which("chromium") is None:
        print("test_e2e_poseview: chromium is not installed (scripts/setup-deps installs it)")
        return 1
    work = pathlib.Path(tempfile.mkdtemp(prefix="imupose-e2e-poseview-"))
    procs = []
    try:
        log = work / "sensors.csv"
        write_replay_log(log)
        cfg = write_config(work, log)
        server = subprocess.Popen([str(POSESERVER), "--config", str(cfg)], stderr=open(work / "server.log", "w"))
        procs.append(server)
        view = subprocess.Popen([str(POSEVIEW), "--listen", "127.0.0.1:8080"], stderr=open(work / "view.log", "w"))
        procs.append(view)
        def first_pose():
            if server.poll() is not None or view.poll() is not None:
                return "exited"
            s = snapshot(8080)
            return s if s and s["has_pose"] and s["points"] and s["seq"] > 5 else None
        first = wait_for(first_pose)
        if first == "exited":
            first = None
        check(first is not None, "poseview follows poseserver: a pose with positions arrives")
        if first is None:
            print((work / "view.log").read_text(), (work / "server.log").read_text()[-2000:])
            return 1
        check(all(len(p["p"]) == 3 for p in first["points"]) and len(first["points"]) >= 15,
              f"the snapshot has 3-D positions for every point ({len(first['points'])} points)")

        shot1, shot2 = work / "t1.png", work / "t2.png"
        chromium("http://127.0.0.1:8080/?view=front", screenshot=shot1)
        seq1 = snapshot(8080)["seq"]
        wait_for(lambda: snapshot(8080)["seq"] >= seq1 + 20)
        chromium("http://127.0.0.1:8080/?view=front", screenshot=shot2)
        _, _, rows1 = png_pixels.read_png(shot1)
        _, _, rows2 = png_pixels.read_png(shot2)
        bright = png_pixels.count_bright(rows1, FIGURE_BOX, BRIGHT)
        check(bright >= MIN_FIGURE_PIXELS, f"a figure is drawn: {bright} bright pixels >= {MIN_FIGURE_PIXELS}")
        moved = png_pixels.count_different(rows1, rows2, FIGURE_BOX, 60)
        check(moved >= MIN_MOVED_PIXELS, f"the figure moves between two instants: {moved} pixels changed")

        # The last passes of the recording have no right_shin: degraded after 50 ms, missing after 500 ms.
        # (a replay on a busy machine can flag a site degraded for a frame now and then: wait for missing)
        def stopped_site():
            s = snapshot(8080)
            return s if s and any(x["name"] == STOPPED_SITE and x["state"] == "missing" for x in s["sites"]) else None
        stopped = wait_for(stopped_site, 60)
        # poseserver's status says so (status_t.site_state) as the poses stop: the pose stream has stopped,
        # and the site stays missing while it does
        time.sleep(0.3)
        a = snapshot(8080)
        time.sleep(0.5)
        b = snapshot(8080)
        check(stopped is not None and a is not None and b is not None and a["seq"] == b["seq"] and
              all(any(x["name"] == STOPPED_SITE and x["state"] == "missing" for x in s["sites"]) for s in (a, b)),
              f"the snapshot reports {STOPPED_SITE} missing once it stops, and the poses stopped")
        dom = page_dom("http://127.0.0.1:8080/",
                       lambda d: 'data-state="' in d and f'id="site-{STOPPED_SITE}" data-state="ok"' not in d)
        (work / "stopped.html").write_text(dom)
        shown = [s for s in ("missing", "degraded") if f'id="site-{STOPPED_SITE}" data-state="{s}"' in dom]
        check(bool(shown), f"the page shows {STOPPED_SITE} as {' / '.join(shown) or 'ok (wrong)'}")
        others_ok = all(f'id="site-{s}" data-state="ok"' in dom for s in ("left_wrist", "right_wrist", "left_shin"))
        check(others_ok, "the other three sites are still shown ok")

        # Paths outside the assets
        for path in ("/../CMakeLists.txt", "/%2e%2e/%2e%2e/etc/passwd", "/etc/passwd", "/src/viewer/web/index.html"):
            status, _ = get(8080, path)
            check(status == 404, f"GET {path} refused with 404 (got {status})")

        # A token-protected instance (loopback too, but the token is enforced whenever given)
        token_file = work / "token"
        token_file.write_text(TOKEN + "\n")
        guarded = subprocess.Popen([str(POSEVIEW), "--listen", "127.0.0.1:8081", "--token-file", str(token_file)],
                                   stderr=open(work / "guarded.log", "w"))
        procs.append(guarded)
        # Up, and holding the model's name (from skeleton_t, sent once a second): what the page must show.
        def guarded_named():
            if guarded.poll() is not None:
                return "exited"
            s = snapshot(8081, "?token=" + TOKEN)
            return s if s and s.get("model_id", "").startswith("demo.imp") else None
        check(wait_for(guarded_named, 30) not in (None, "exited"), "the token-protected viewer names the model")
        check(get(8081, "/api/pose.json")[0] == 401, "no token: 401")
        check(get(8081, "/api/pose.json?token=" + TOKEN[:-1] + "x")[0] == 403, "wrong token: 403")
        wrong = chromium(f"http://127.0.0.1:8081/?token=wrong-{TOKEN}", dump_dom=True)
        check("data-seq" not in wrong, "the browser with a wrong token gets no page")
        right = page_dom(f"http://127.0.0.1:8081/?token={TOKEN}",
                         lambda d: '<span id="model" class="dim">model demo.imp' in d)
        (work / "token.html").write_text(right)
        # (the poses have stopped by now: the page proves its snapshot request by the model it names,
        # which only an admitted request returns; the cookie set with the page carries the token)
        check('<span id="model" class="dim">model demo.imp' in right and "refused" not in right,
              "the browser with the right token gets the page and its snapshot (the cookie carries the token)")

        usage = subprocess.run([str(POSEVIEW), "--listen", "0.0.0.0:8082"], capture_output=True, text=True, timeout=10)
        check(usage.returncode == 2 and "token" in usage.stderr,
              f"--listen 0.0.0.0 without a token: exit {usage.returncode}, '{usage.stderr.strip()}'")
    finally:
        for p in procs:
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                rc = p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                rc = p.wait()
            if p.args[0] == str(POSEVIEW) and rc != 0:
                failures.append(f"poseview exit {rc} on SIGTERM")
        if not failures:
            shutil.rmtree(work, ignore_errors=True)
        else:
            print(f"kept {work} for inspection")
    print(f"test_e2e_poseview: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

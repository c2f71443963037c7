#!/usr/bin/env python3
"""view.html in a real browser: headless Chromium with software WebGL (SwiftShader).

Runs `hitask run` on a scenario, opens the page at two times (#t=0 and #t=3), and asserts:
the page finished drawing (data-ready), no error reached its window.onerror / console.error
hooks or Chromium's log, the canvas drew the robot (robot-coloured pixels in the robot's
on-screen box, which the page reports), and the robot moved between the two times.
Exit code 77 (ctest SKIP_RETURN_CODE) when no chromium is installed. Flags: docs/view.md.
"""
import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

SKIP = 77
WINDOW = (1280, 800)

# Headless Chromium on a machine without GPU and without network:
# - software WebGL: --use-angle=swiftshader with --enable-unsafe-swiftshader (Chromium >= 130
#   no longer falls back to SwiftShader silently; --use-gl=swiftshader gives no WebGL at all);
# - nothing that phones home, or Chromium waits on refused connections;
# - a fresh profile per run.
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-quic", "--disable-extensions", "--hide-scrollbars",
    "--window-size=%d,%d" % WINDOW,
    "--virtual-time-budget=10000",  # ms of page time: parse three.js, draw, run the hash
]


def chromium_binary():
    for name in (os.environ.get("HITASK_CHROMIUM"), "chromium", "chromium-browser"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def chromium(binary, url, extra, work):
    profile = tempfile.mkdtemp(prefix="profile-", dir=work)
    command = [binary] + FLAGS + ["--user-data-dir=" + profile, "--enable-logging=stderr",
                                  "--v=0"] + extra + [url]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120)
    shutil.rmtree(profile, ignore_errors=True)
    if result.returncode != 0:
        sys.exit("chromium failed (%d): %s\n%s" % (result.returncode, " ".join(command),
                                                   result.stderr[-2000:]))
    return result


def open_page(binary, page, t, work):
    """The page's status (attributes of #status), its error box and a screenshot at time t."""
    url = "%s#t=%g" % (pathlib.Path(page).as_uri(), t)
    dom = chromium(binary, url, ["--dump-dom"], work)
    status = re.search(r'<div id="status"([^>]*)>', dom.stdout)
    if not status:
        sys.exit("no #status in the page's DOM at t=%g" % t)
    attributes = dict(re.findall(r'([\w-]+)="([^"]*)"', status.group(1)))
    errors = re.search(r'<pre id="errors"[^>]*>(.*?)</pre>', dom.stdout, re.S)
    messages = [errors.group(1).strip()] if errors and errors.group(1).strip() else []
    messages += [line for line in dom.stderr.splitlines()
                 if "CONSOLE" in line and "Uncaught" in line]
    if 'data-errors="' in dom.stdout:
        messages.append("data-errors=" + re.search(r'data-errors="(\d+)"', dom.stdout).group(1))
    png = os.path.join(work, "view_t%g.png" % t)
    if os.path.exists(png):
        os.remove(png)
    chromium(binary, url, ["--screenshot=" + png], work)
    if not os.path.exists(png):
        sys.exit("chromium wrote no screenshot " + png)
    return attributes, messages, png


def robot_mask(png, box, margin=25):
    """Pixels of the robot's orange (#e8741c, shaded) inside its on-screen box plus a margin."""
    import matplotlib.image
    import numpy
    image = matplotlib.image.imread(png)[:, :, :3]
    r, g, b = image[:, :, 0], image[:, :, 1], image[:, :, 2]
    orange = (r > 0.3) & (r > g + 0.12) & (g > b + 0.06)
    region = numpy.zeros(orange.shape, dtype=bool)
    x0, y0, x1, y1 = box
    h, w = orange.shape
    region[max(0, y0 - margin):min(h, y1 + margin), max(0, x0 - margin):min(w, x1 + margin)] = True
    return orange & region, image.shape


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--hitask", required=True)
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--work", required=True, help="scratch folder (emptied)")
    parser.add_argument("--duration", default="4", help="simulated seconds (shorter than the file's)")
    args = parser.parse_args()

    binary = chromium_binary()
    if binary is None:
        print("SKIP: chromium is not installed (apt-get install chromium); set HITASK_CHROMIUM")
        return SKIP
    try:
        import matplotlib.image  # noqa: F401
        import numpy  # noqa: F401
    except ImportError as e:
        print("SKIP: python3-numpy and python3-matplotlib are needed to read the screenshots: %s" % e)
        return SKIP

    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    out = os.path.join(args.work, "out")
    run = subprocess.run([args.hitask, "run", args.scenario, "--duration", args.duration,
                          "--out", out], capture_output=True, text=True, timeout=120)
    if run.returncode != 0:
        sys.exit("hitask run failed:\n" + run.stdout[-2000:] + run.stderr[-2000:])
    page = os.path.abspath(os.path.join(out, "view.html"))
    if page not in run.stdout:
        sys.exit("hitask run did not name view.html in its output:\n" + run.stdout[-500:])

    shots = {}
    for t in (0.0, 3.0):
        attributes, messages, png = open_page(binary, page, t, args.work)
        if attributes.get("data-ready") != "1":
            sys.exit("the page did not finish drawing at t=%g: %s" % (t, attributes))
        if messages:
            sys.exit("errors in the page at t=%g:\n%s" % (t, "\n".join(messages)))
        if abs(float(attributes["data-t"]) - t) > 0.021:
            sys.exit("the page shows t=%s, asked for t=%g" % (attributes["data-t"], t))
        box = [int(v) for v in attributes["data-robot-box"].split(",")]
        mask, shape = robot_mask(png, box)
        if shape[1] != WINDOW[0]:
            print("note: screenshot is %dx%d" % (shape[1], shape[0]))
        pixels = int(mask.sum())
        print("t=%g: robot box %s, %d robot-coloured pixels, %s" % (t, box, pixels, png))
        if pixels < 2000:
            sys.exit("the canvas did not draw the robot at t=%g: %d robot pixels in %s"
                     % (t, pixels, box))
        shots[t] = (box, mask)

    (box0, m0), (box3, m3) = shots[0.0], shots[3.0]
    changed = int((m0 ^ m3).sum())
    union = int((m0 | m3).sum())
    print("robot pixels that changed between t=0 and t=3: %d of %d" % (changed, union))
    if changed < 0.15 * union:
        sys.exit("the robot did not move between t=0 and t=3 s (%d of %d pixels changed)"
                 % (changed, union))
    if box0 == box3:
        sys.exit("the robot's on-screen box did not change between t=0 and t=3 s")
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""relMSE against bake wall time for the flat and the hierarchical bake of one scene.

Bakes the scene with the flat method at several patch counts and with the hierarchical method at
several --error settings, renders each bake with `--integrator whitted --gi baked`, compares it
with a path-traced reference (`radbake compare --json`), prints a Markdown table and writes a
log-log plot through `radbake plot` (under xvfb-run when there is no display).

    scripts/bench-hierarchical.py --reference ref.exr            # the Cornell box
    scripts/bench-hierarchical.py --scene floor/scene.json --reference floor-ref.exr \\
        --width 128 --height 96 --plot floor.png
    scripts/bench-hierarchical.py --triangles 10000,100000,300000,1000000 \\
        --reference floor-ref.exr --width 128 --height 96 --plot scaling.png

With --triangles, the multi-room floor is written by scripts/make-floor.py at each input
triangle count and baked with the hierarchical method at its defaults; the table gives time and
peak memory per count with their log-log slopes (least squares), and the plot time against
triangles. The reference is then the floor's, made from the untessellated scene.

The reference must have the render's size; make one with
`radbake render SCENE --spp 16384 --width W --height H -o ref.exr`. Wall times are those of
`radbake bake` as a whole (/usr/bin/time), so run it on an idle machine.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def timed(cmd, log):
    """Runs cmd under /usr/bin/time; returns (wall seconds, peak RSS in MB)."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as t:
        full = ["/usr/bin/time", "-f", "%e %M", "-o", t.name] + cmd
        r = subprocess.run(full, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            sys.exit(f"bench-hierarchical: {' '.join(cmd)} failed:\n{r.stderr}")
        wall, kb = t.read().split()[-2:]
    log.write(" ".join(cmd) + "\n")
    return float(wall), int(kb) / 1024.0


def render_and_compare(a, scene, bake, image):
    """Renders a bake with the Whitted renderer and returns its relMSE against the reference."""
    subprocess.run([a.radbake, "render", scene, "--bake", str(bake), "--integrator", "whitted",
                    "--gi", "baked", "--spp", str(a.spp), "--width", str(a.width), "--height",
                    str(a.height), "-o", str(image), "--quiet"], check=True)
    out = subprocess.run([a.radbake, "compare", str(image), a.reference, "--json"], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)["relmse"]


def write_plot(a, work, plot):
    plot_file = work / "plot.json"
    plot_file.write_text(json.dumps(plot, indent=1))
    cmd = [a.radbake, "plot", str(plot_file), a.plot, "--log-x", "--log-y", "--quiet"]
    if not os.environ.get("DISPLAY") and shutil.which("xvfb-run"):
        cmd = ["xvfb-run", "-a"] + cmd
    subprocess.run(cmd, check=True)
    print(f"\nplot: {a.plot}; bakes and renders in {work}", file=sys.stderr)


def slope(xs, ys):
    """Least-squares slope of log y against log x."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sum((x - mx) ** 2 for x in lx)


def scaling(a, work):
    """Hierarchical bakes of the floor at several input triangle counts."""
    rows = []
    with open(work / "commands.txt", "w") as log:
        for n in a.triangles.split(","):
            folder = work / f"floor-{n}"
            made = subprocess.run([sys.executable, str(ROOT / "scripts" / "make-floor.py"),
                                   "--target-triangles", n, str(folder)], check=True,
                                  capture_output=True, text=True).stdout
            count = int(re.search(r"(\d+) triangles", made).group(1))
            scene = str(folder / "scene.json")
            bake = work / f"bake-{n}"
            wall, mb = timed([a.radbake, "bake", scene, "-o", str(bake), "--quiet", "--method",
                              "hierarchical"], log)
            stats = json.loads((bake / "bake.json").read_text())
            relmse = render_and_compare(a, scene, bake, work / f"render-{n}.exr")
            rows.append((count, stats["hierarchy"]["input_faces"], wall, mb, relmse))
            print(f"{n} triangles: {wall:.2f} s, {mb:.0f} MB, relMSE {relmse:.3g}",
                  file=sys.stderr)
    print("| input triangles | roots | bake wall | peak memory | relMSE |")
    print("|---|---|---|---|---|")
    for n, roots, wall, mb, relmse in rows:
        print(f"| {n:,} | {roots:,} | {wall:.2f} s | {mb:.0f} MB | {relmse:.3g} |")
    ns = [r[0] for r in rows]
    print(f"\nlog-log slope over {ns[0]:,} to {ns[-1]:,} triangles: time "
          f"{slope(ns, [r[2] for r in rows]):.3f}, peak memory {slope(ns, [r[3] for r in rows]):.3f}")
    write_plot(a, work, {"title": "multi-room floor: hierarchical bake against input triangles",
                         "x_label": "input triangles", "y_label": "bake wall time, s",
                         "series": [{"label": "hierarchical", "x": ns, "y": [r[2] for r in rows]}]})


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--radbake", default=str(ROOT / "build" / "radbake"))
    ap.add_argument("--scene", default=str(ROOT / "data" / "cornell-box" / "scene.json"))
    ap.add_argument("--reference", required=True, help="path-traced reference (OpenEXR)")
    ap.add_argument("--width", type=int, default=256)
    ap.add_argument("--height", type=int, default=256)
    ap.add_argument("--spp", type=int, default=16,
                    help="samples per pixel of the Whitted renders (default 16; more takes the "
                         "renders' own antialiasing noise out of the comparison)")
    ap.add_argument("--patches", default="2500,5000,10000,20000",
                    help="flat bakes: patch counts (default 2500,5000,10000,20000)")
    ap.add_argument("--errors", default="0.8,0.4,0.2,0.1",
                    help="hierarchical bakes: --error settings (default 0.8,0.4,0.2,0.1)")
    ap.add_argument("--triangles",
                    help="instead: the multi-room floor at these input triangle counts")
    ap.add_argument("--plot", default="hierarchical-vs-flat.png", help="PNG to write")
    ap.add_argument("--work", help="folder for the bakes and renders (default: a temporary one)")
    a = ap.parse_args()

    work = Path(a.work) if a.work else Path(tempfile.mkdtemp(prefix="bench-hierarchical-"))
    work.mkdir(parents=True, exist_ok=True)
    if a.triangles:
        scaling(a, work)
        return
    runs = [("flat", f"--patches {p}", ["--patches", p]) for p in a.patches.split(",")]
    runs += [("hierarchical", f"--error {e}", ["--method", "hierarchical", "--error", e])
             for e in a.errors.split(",")]
    rows = []
    with open(work / "commands.txt", "w") as log:
        for i, (method, label, options) in enumerate(runs):
            bake = work / f"bake-{i}"
            wall, mb = timed([a.radbake, "bake", a.scene, "-o", str(bake), "--quiet"] + options,
                             log)
            relmse = render_and_compare(a, a.scene, bake, work / f"render-{i}.exr")
            stats = json.loads((bake / "bake.json").read_text())
            count = stats["hierarchy"]["leaves"] if method == "hierarchical" else stats["patches"]
            if isinstance(count, dict):
                count = count.get("count", 0)
            rows.append((method, label, count, wall, mb, relmse))
            print(f"{method} {label}: {wall:.2f} s, {mb:.0f} MB, relMSE {relmse:.3g}",
                  file=sys.stderr)

    print("| method | setting | leaves / patches | bake wall | peak memory | relMSE |")
    print("|---|---|---|---|---|---|")
    for method, label, count, wall, mb, relmse in rows:
        print(f"| {method} | `{label}` | {count:,} | {wall:.2f} s | {mb:.0f} MB | {relmse:.3g} |")

    series = []
    for method in ("flat", "hierarchical"):
        pts = sorted((r[3], r[5]) for r in rows if r[0] == method)
        series.append({"label": method, "x": [p[0] for p in pts], "y": [p[1] for p in pts]})
    write_plot(a, work, {"title": f"{Path(a.scene).parent.name}: --gi baked relMSE against bake time",
                         "x_label": "bake wall time, s", "y_label": "relMSE", "series": series})


if __name__ == "__main__":
    main()

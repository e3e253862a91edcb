#!/usr/bin/env python3
"""Time radbake's reference path tracer against Mitsuba 3 on the bundled Cornell box.

Builds the same scene for Mitsuba 3.9.1 (llvm_ad_rgb variant) from data/cornell-box/scene.json,
renders it with Mitsuba's independent, stratified, multijitter and orthogonal samplers and with
radbake's default Sobol' sampler, measures each image's relMSE against a reference with
`radbake compare` and prints a Markdown table of time, relMSE, efficiency 1/(relMSE x time) and
samples/s (docs/benchmarks.md, "Against Mitsuba 3"). Not part of the test suite; needs

    pip install mitsuba==3.9.1          # brings drjit
    apt-get install -y libllvm19        # Mitsuba's LLVM variant crashes with LLVM 14/15
    export DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1

Without --reference it first renders the reference itself (16384 spp, seed 1000, ~8 min on 2
cores); with --mitsuba-reference-spp N Mitsuba renders it instead (independent sampler, N spp in
passes of --reference-pass-spp, pass i with seed 1000 + i). Run it on an idle machine: every
figure is a wall-clock time.

Scene conversion: pinhole, thin-lens and orthographic cameras (Mitsuba's perspective, thinlens
and orthographic sensors, docs/scene-format.md "camera"), diffuse materials with one-sided
emission, and a sky (docs/sky.md: a texture sky becomes an envmap emitter turned about +y by
rotate_y, a radiance sky a constant emitter). --width/--height override the camera's image size
for both renderers.

--repeat N renders in N rounds, each renderer once per round (Mitsuba's scenes loaded and warmed
up before the first), and reports each renderer's fastest time with its slowest beside it, and
radbake's ratios to multijitter round by round: the host's speed can drift by a third within
minutes, and a single render's time with it.

--relmse-only skips the timing: each sampler (and radbake, unless --no-radbake) renders once per
seed of --seeds without a warm-up, and the script prints each relMSE and their mean per renderer.
"""

import argparse
import contextlib
import json
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SCENE = ROOT / "data" / "cornell-box" / "scene.json"
DEFAULT_RADBAKE = ROOT / "build" / "radbake"
LLVM19 = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
MITSUBA_SAMPLERS = ["independent", "stratified", "multijitter", "orthogonal"]
REFERENCE_SPP = 16384
REFERENCE_SEED = 1000

INSTALL_HELP = f"""\
bench-mitsuba.py: cannot import mitsuba ({{err}}). Install it with
    pip install mitsuba==3.9.1
    apt-get install -y libllvm19
    export DRJIT_LIBLLVM_PATH={LLVM19}
(the llvm_ad_rgb variant crashes with LLVM 14 or 15)."""


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--spp", type=int, default=256, help="samples per pixel of every test render (default 256)")
    p.add_argument("--reference", type=Path, help="reference EXR; rendered by radbake (16384 spp, seed 1000) when absent")
    p.add_argument("--threads", type=int, default=0, help="worker threads for both renderers (0: all cores)")
    p.add_argument("--out", type=Path, default=Path("bench-mitsuba"), help="folder for the EXRs (default ./bench-mitsuba)")
    p.add_argument("--scene", type=Path, default=DEFAULT_SCENE, help="radbake scene JSON (default the Cornell box)")
    p.add_argument("--radbake", type=Path, default=DEFAULT_RADBAKE, help="radbake binary (default build/radbake)")
    p.add_argument("--seed", type=int, default=0, help="seed of the test renders (default 0)")
    p.add_argument("--samplers", default=",".join(MITSUBA_SAMPLERS),
                   help="comma-separated Mitsuba samplers (default all four)")
    p.add_argument("--width", type=int, help="image width for both renderers (default the scene camera's)")
    p.add_argument("--height", type=int, help="image height for both renderers (default the scene camera's)")
    p.add_argument("--mitsuba-reference-spp", type=int, metavar="N",
                   help="without --reference: render the reference with Mitsuba (independent sampler, "
                        f"N spp, seed {REFERENCE_SEED} + pass) instead of radbake")
    p.add_argument("--reference-pass-spp", type=int, default=1024,
                   help="spp of each pass of a Mitsuba reference (default 1024; bounds its memory)")
    p.add_argument("--repeat", type=int, default=1, metavar="N",
                   help="timed renders per renderer; the table gives the fastest (default 1)")
    p.add_argument("--relmse-only", action="store_true",
                   help="no warm-up and no timing: render once per seed of --seeds and print relMSE")
    p.add_argument("--seeds", help="comma-separated seeds for --relmse-only (default --seed)")
    p.add_argument("--no-radbake", action="store_true", help="with --relmse-only: Mitsuba renders only")
    args = p.parse_args()
    for name in ("width", "height", "mitsuba_reference_spp", "reference_pass_spp"):
        value = getattr(args, name)
        if value is not None and value <= 0:
            p.error(f"--{name.replace('_', '-')} must be positive")
    if args.no_radbake and not args.relmse_only:
        p.error("--no-radbake needs --relmse-only (the timing table compares against radbake)")
    return args


def import_mitsuba():
    if "DRJIT_LIBLLVM_PATH" not in os.environ and Path(LLVM19).exists():
        os.environ["DRJIT_LIBLLVM_PATH"] = LLVM19
    try:
        import drjit as dr
        import mitsuba as mi
        mi.set_variant("llvm_ad_rgb")
    except (ImportError, AttributeError, RuntimeError) as err:
        print(INSTALL_HELP.format(err=err), file=sys.stderr)
        sys.exit(2)
    return mi, dr


def image_size(cam, width=None, height=None):
    """The film size: the scene camera's (radbake's default 256) unless overridden."""
    return (int(width if width is not None else cam.get("width", 256)),
            int(height if height is not None else cam.get("height", 256)))


def mitsuba_sensor(mi, cam, width, height, sampler, spp):
    """The radbake camera as a Mitsuba sensor (docs/scene-format.md, "camera")."""
    kind = cam.get("type", "pinhole")
    # Mitsuba's look_at puts camera +x (world +x here) on the film's left, as radbake does:
    # no mirroring needed (checked: the red wall, x = 556, is on the left in both).
    to_world = mi.ScalarTransform4f().look_at(
        origin=cam["position"], target=cam["look_at"], up=cam.get("up", [0, 1, 0]))
    if kind == "pinhole":
        sensor = {"type": "perspective", "fov": float(cam["fov_y"]), "fov_axis": "y"}
    elif kind == "thin-lens":
        # Both focus on the plane at focus_distance along forward and sample the lens disc with
        # the concentric map; Mitsuba's disc x is radbake's -right, which the symmetric disc hides.
        sensor = {"type": "thinlens", "fov": float(cam["fov_y"]), "fov_axis": "y",
                  "aperture_radius": float(cam["aperture_radius"]),
                  "focus_distance": float(cam["focus_distance"])}
    elif kind == "orthographic":
        # Mitsuba's film spans camera x in [-1, 1] and y in [-1/aspect, 1/aspect]
        # (orthographic_projection in mitsuba/render/sensor.h); radbake's spans view_height x
        # aspect by view_height: scale x and y by view_height x aspect / 2 (view_height / 2 for a
        # square film), not z, so the clip planes stay in world units.
        s = float(cam["view_height"]) * width / height / 2.0
        to_world = to_world @ mi.ScalarTransform4f().scale([s, s, 1.0])
        sensor = {"type": "orthographic"}
    else:
        sys.exit(f"bench-mitsuba.py: camera type {kind} is not supported")
    sensor.update({
        "to_world": to_world,
        "film": {
            "type": "hdrfilm",
            "width": width,
            "height": height,
            "pixel_format": "rgb",
            "component_format": "float32",
            "rfilter": {"type": "box"},
        },
        "sampler": {"type": sampler, "sample_count": spp},
    })
    return sensor


def mitsuba_sky(mi, sky, folder):
    """The radbake sky as a Mitsuba emitter (docs/sky.md)."""
    if "radiance" in sky:
        return {"type": "constant",
                "radiance": {"type": "rgb", "value": [float(c) for c in sky["radiance"]]}}
    # radbake looks world direction w up at d = R_y(-rotate_y) w with Mitsuba's envmap mapping,
    # and Mitsuba's envmap at to_world^-1 w: to_world is the right-handed R_y(rotate_y).
    # (Mitsuba interpolates the map bilinearly, radbake takes the nearest pixel.)
    return {"type": "envmap",
            "filename": str(folder / sky["texture"]),
            "scale": float(sky.get("scale", 1.0)),
            "to_world": mi.ScalarTransform4f().rotate(axis=[0, 1, 0], angle=float(sky.get("rotate_y", 0.0)))}


def mitsuba_scene_dict(mi, scene_path, sampler, spp, width=None, height=None):
    """The radbake scene as a Mitsuba scene dict with the given sampler."""
    desc = json.loads(scene_path.read_text())
    folder = scene_path.parent
    cam = desc["camera"]
    width, height = image_size(cam, width, height)
    scene = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": -1},  # rr_depth: Mitsuba's default 5
        "sensor": mitsuba_sensor(mi, cam, width, height, sampler, spp),
    }
    if "sky" in desc:
        scene["sky"] = mitsuba_sky(mi, desc["sky"], folder)
    for i, obj in enumerate(desc["objects"]):
        mat = desc["materials"][obj["material"]]
        if mat.get("type", "diffuse") != "diffuse":
            sys.exit(f"bench-mitsuba.py: material {obj['material']} is not diffuse")
        shape = {
            "type": "obj",
            "filename": str(folder / obj["mesh"]),
            "face_normals": True,  # the meshes have no normals: flat, like radbake
            "bsdf": {"type": "diffuse",
                     "reflectance": {"type": "rgb", "value": [float(c) for c in mat["reflectance"]]}},
        }
        if "emission" in mat:
            # One-sided, on the side of the face normal (counter-clockwise order), like radbake's
            # front side: the lamp's quad faces down into the box as it is.
            shape["emitter"] = {"type": "area",
                                "radiance": {"type": "rgb", "value": [float(c) for c in mat["emission"]]}}
        scene[f"shape_{i}_{Path(obj['mesh']).stem}"] = shape
    return scene


@contextlib.contextmanager
def exr_io_threads(dr):
    """At least two Dr.Jit worker threads for OpenEXR I/O: Mitsuba 3.9.1's EXR reader and writer
    wait on Dr.Jit's thread pool and never return when dr.set_thread_count(1) left one worker
    (measured with --threads 1: Bitmap.write and loading the sky's envmap hung, no CPU used).
    Renders keep the count --threads asked for."""
    threads = dr.thread_count()
    if threads < 2:
        dr.set_thread_count(2)
    try:
        yield
    finally:
        if threads < 2:
            dr.set_thread_count(threads)


def load_scene(mi, dr, scene_dict):
    with exr_io_threads(dr):  # an envmap sky reads its EXR here
        return mi.load_dict(scene_dict)


def write_exr(mi, dr, img, out_exr):
    """Write float32 RGB, channels R G B, as radbake compare reads them."""
    with exr_io_threads(dr):
        mi.Bitmap(img, mi.Bitmap.PixelFormat.RGB).write(str(out_exr))


class MitsubaRender:
    """One Mitsuba scene and sampler, loaded (and warmed up) once, then timed render by render."""

    def __init__(self, mi, dr, scene_path, sampler, spp, seed, width=None, height=None,
                 warm_up=True):
        self.mi, self.dr, self.seed = mi, dr, seed
        self.scene = load_scene(mi, dr, mitsuba_scene_dict(mi, scene_path, sampler, spp, width,
                                                           height))
        self.spp = self.scene.sensors()[0].sampler().sample_count()
        self.img = None
        if warm_up:
            # The first render of these settings traces and compiles the kernels.
            self.time()

    def time(self):
        """Render once; return the seconds until the pixels are there."""
        t0 = time.perf_counter()
        self.img = self.mi.render(self.scene, spp=self.spp, seed=self.seed)
        self.dr.eval(self.img)
        self.dr.sync_thread()  # waits for the result
        return time.perf_counter() - t0

    def write(self, out_exr):
        write_exr(self.mi, self.dr, self.img, out_exr)


def render_mitsuba(mi, dr, scene_path, sampler, spp, seed, out_exr, width=None, height=None):
    """One render without a warm-up, written to out_exr; returns its spp."""
    render = MitsubaRender(mi, dr, scene_path, sampler, spp, seed, width, height, warm_up=False)
    render.time()
    render.write(out_exr)
    return render.spp


def render_mitsuba_reference(mi, dr, scene_path, spp, pass_spp, out_exr, width=None, height=None):
    """Mitsuba's independent sampler, spp in passes of at most pass_spp (pass i: seed
    REFERENCE_SEED + i), averaged in double precision."""
    passes = []
    left = spp
    while left > 0:
        passes.append(min(pass_spp, left))
        left -= passes[-1]
    scene = load_scene(mi, dr, mitsuba_scene_dict(mi, scene_path, "independent", passes[0], width,
                                                  height))
    total = None
    for i, n in enumerate(passes):
        img = mi.render(scene, spp=n, seed=REFERENCE_SEED + i)
        part = mi.TensorXf64(img) * n
        total = part if total is None else total + part
        dr.eval(total)
        print(f"  reference pass {i + 1}/{len(passes)} ({n} spp, seed {REFERENCE_SEED + i})",
              file=sys.stderr)
    write_exr(mi, dr, mi.TensorXf(total / spp), out_exr)


def radbake_render(radbake, threads, scene_path, spp, seed, out_exr, width=None, height=None):
    """Render with radbake; return (render time it prints, process wall time)."""
    cmd = [str(radbake), "--threads", str(threads), "render", str(scene_path),
           "--integrator", "path", "--spp", str(spp), "--seed", str(seed), "-o", str(out_exr)]
    if width is not None:
        cmd += ["--width", str(width)]
    if height is not None:
        cmd += ["--height", str(height)]
    t0 = time.perf_counter()
    run = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if run.returncode != 0:
        sys.exit(f"bench-mitsuba.py: {' '.join(cmd)} failed:\n{run.stderr}{run.stdout}")
    m = re.search(r"at \d+ spp in ([0-9.]+) s", run.stdout + run.stderr)
    if not m:
        sys.exit(f"bench-mitsuba.py: no render time in radbake's output:\n{run.stdout}{run.stderr}")
    return float(m.group(1)), wall


def compare(radbake, test, ref):
    run = subprocess.run([str(radbake), "compare", "--json", str(test), str(ref)],
                         capture_output=True, text=True)
    if run.returncode not in (0, 1):
        sys.exit(f"bench-mitsuba.py: radbake compare {test} {ref} failed:\n{run.stderr}")
    return json.loads(run.stdout)


def fmt(x, digits=3):
    return f"{x:.{digits}g}"


def relmse_only(args, mi, dr, samplers, ref, width, height):
    """Render each sampler (and radbake) once per seed, without warm-up or timing; print relMSE."""
    seeds = [int(s) for s in (args.seeds or str(args.seed)).split(",") if s]
    rows = []  # (name, spp, [compare metrics per seed])
    for s in samplers:
        values = []
        for seed in seeds:
            exr = args.out / f"mitsuba-{s}-seed{seed}.exr"
            print(f"Mitsuba {s}, {args.spp} spp, seed {seed} ...", file=sys.stderr)
            spp = render_mitsuba(mi, dr, args.scene, s, args.spp, seed, exr, args.width,
                                 args.height)
            values.append(compare(args.radbake, exr, ref))
        rows.append((f"Mitsuba {mi.__version__}, {s}", spp, values))
    if not args.no_radbake:
        values = []
        for seed in seeds:
            exr = args.out / f"radbake-sobol-seed{seed}.exr"
            print(f"radbake Sobol', {args.spp} spp, seed {seed} ...", file=sys.stderr)
            radbake_render(args.radbake, args.threads, args.scene, args.spp, seed, exr,
                           args.width, args.height)
            values.append(compare(args.radbake, exr, ref))
        rows.append(("radbake, Sobol' (default)", args.spp, values))

    print(f"{args.scene} {width}x{height}, {args.spp} spp requested, seeds "
          f"{', '.join(map(str, seeds))}; reference {ref}")
    print()
    print("| renderer | spp | relMSE per seed | mean relMSE | mean R G B (first seed) |")
    print("|---|---|---|---|---|")
    for name, spp, values in rows:
        per_seed = " ".join(f"{m['relmse']:.3e}" for m in values)
        mean = sum(m["relmse"] for m in values) / len(values)
        means = " ".join(f"{c:.4f}" for c in values[0]["test_mean"])
        print(f"| {name} | {spp} | {per_seed} | {mean:.3e} | {means} |")
    ref_means = " ".join(f"{c:.4f}" for c in rows[0][2][0]["reference_mean"])
    print(f"| reference | | | | {ref_means} |")


def main():
    args = parse_args()
    if args.repeat < 1:
        sys.exit("bench-mitsuba.py: --repeat must be at least 1")
    samplers = [s for s in args.samplers.split(",") if s]
    for s in samplers:
        if s not in MITSUBA_SAMPLERS:
            sys.exit(f"bench-mitsuba.py: unknown sampler {s}")
    mi, dr = import_mitsuba()

    if args.threads > 0:
        dr.set_thread_count(args.threads)
    args.out.mkdir(parents=True, exist_ok=True)
    cam = json.loads(args.scene.read_text())["camera"]
    width, height = image_size(cam, args.width, args.height)
    pixels = width * height

    ref = args.reference
    if ref is None and args.mitsuba_reference_spp:
        ref = args.out / f"mitsuba-ref{args.mitsuba_reference_spp}.exr"
        print(f"rendering the reference: Mitsuba independent, {args.mitsuba_reference_spp} spp, "
              f"seed {REFERENCE_SEED} + pass -> {ref}", file=sys.stderr)
        render_mitsuba_reference(mi, dr, args.scene, args.mitsuba_reference_spp,
                                 args.reference_pass_spp, ref, args.width, args.height)
    elif ref is None:
        ref = args.out / f"ref{REFERENCE_SPP}.exr"
        print(f"rendering the reference: radbake {REFERENCE_SPP} spp, seed {REFERENCE_SEED} -> {ref}",
              file=sys.stderr)
        radbake_render(args.radbake, args.threads, args.scene, REFERENCE_SPP, REFERENCE_SEED, ref,
                       args.width, args.height)

    if args.relmse_only:
        relmse_only(args, mi, dr, samplers, ref, width, height)
        return

    # Every renderer once per round, so that the host's drift reaches all of them alike.
    mitsuba = []
    for s in samplers:
        print(f"Mitsuba {s}, {args.spp} spp: loading and a warm-up render ...", file=sys.stderr)
        mitsuba.append((s, MitsubaRender(mi, dr, args.scene, s, args.spp, args.seed, args.width,
                                         args.height)))
    times = {s: [] for s in samplers}
    times["radbake"] = []
    radbake_exr = args.out / "radbake-sobol.exr"
    for r in range(args.repeat):
        print(f"round {r + 1} of {args.repeat} ...", file=sys.stderr)
        for s, render in mitsuba:
            times[s].append(render.time())
        seconds, wall = radbake_render(args.radbake, args.threads, args.scene, args.spp,
                                       args.seed, radbake_exr, args.width, args.height)
        times["radbake"].append(seconds)
    rows = []  # (name, spp, metrics, times of the rounds)
    for s, render in mitsuba:
        exr = args.out / f"mitsuba-{s}.exr"
        render.write(exr)
        rows.append((f"Mitsuba {mi.__version__}, {s}", render.spp,
                     compare(args.radbake, exr, ref), times[s]))
    rows.append(("radbake, Sobol' (default)", args.spp, compare(args.radbake, radbake_exr, ref),
                 times["radbake"]))

    print(f"Cornell box {width}x{height}, {args.spp} spp requested, seed {args.seed}, "
          f"threads {args.threads or 'all'}; reference {ref}")
    print(f"Mitsuba {mi.__version__} {mi.variant()}: path, max_depth -1, Russian roulette from depth 5 "
          f"(its default); radbake: roulette from bounce 3. Time: Mitsuba mi.render + the wait for "
          f"the pixels, after one warm-up render; radbake the render time it prints (process wall "
          f"time {wall:.2f} s, with scene load)."
          + (f" Each time is the fastest of {args.repeat} rounds, in each of which every renderer "
             f"rendered once; the slowest is in brackets." if args.repeat > 1 else ""))
    print()
    print("| renderer | spp | time (s) | relMSE | efficiency (s^-1) | samples/s | mean R G B |")
    print("|---|---|---|---|---|---|---|")
    eff = {}
    sps = {}
    for name, spp, m, round_times in rows:
        seconds, slowest = min(round_times), max(round_times)
        e = 1.0 / (m["relmse"] * seconds) if m["relmse"] > 0 else float("inf")
        eff[name] = e
        sps[name] = pixels * spp / seconds
        means = " ".join(f"{c:.4f}" for c in m["test_mean"])
        time_text = f"{seconds:.2f}" + (f" ({slowest:.2f})" if args.repeat > 1 else "")
        print(f"| {name} | {spp} | {time_text} | {m['relmse']:.3e} | {fmt(e)} | "
              f"{sps[name] / 1e6:.2f} M | {means} |")
    ref_means = " ".join(f"{c:.4f}" for c in rows[0][2]["reference_mean"])
    print(f"| reference | | | | | | {ref_means} |")
    print()
    rb = rows[-1][0]
    mits = [r[0] for r in rows[:-1]]
    if mits:
        best = max(mits, key=lambda n: eff[n])
        print(f"radbake efficiency / Mitsuba's best ({best.split(', ')[-1]}): {eff[rb] / eff[best]:.2f}")
        mj = next((n for n in mits if n.endswith("multijitter")), None)
        if mj:
            print(f"radbake efficiency / Mitsuba multijitter: {eff[rb] / eff[mj]:.2f}")
            print(f"radbake samples/s / Mitsuba multijitter samples/s: {sps[rb] / sps[mj]:.2f}")
            if args.repeat > 1:
                # Round by round: the two renders of a round met the same host.
                _, rb_spp, rb_m, rb_times = rows[-1]
                _, mj_spp, mj_m, mj_times = next(r for r in rows if r[0] == mj)
                speed = sorted((rb_spp / t_rb) / (mj_spp / t_mj)
                               for t_mj, t_rb in zip(mj_times, rb_times))
                ratio = mj_m["relmse"] / rb_m["relmse"]
                median = statistics.median(speed)
                print(f"per round, radbake / multijitter: samples/s "
                      f"{' '.join(f'{x:.2f}' for x in speed)} (median {median:.2f}); "
                      f"efficiency median {median * ratio:.2f}")
    odd = [(r[0], r[1]) for r in rows if r[1] != args.spp]
    for name, spp in odd:
        print(f"note: {name} rounds {args.spp} spp to {spp} (its sample count must be a prime squared)")


if __name__ == "__main__":
    main()

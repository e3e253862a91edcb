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
cores). Run it on an idle machine: every figure is a wall-clock time.
"""

import argparse
import json
import os
import re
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
    return p.parse_args()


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


def mitsuba_scene_dict(mi, scene_path, sampler, spp):
    """The radbake scene as a Mitsuba scene dict with the given sampler."""
    desc = json.loads(scene_path.read_text())
    folder = scene_path.parent
    cam = desc["camera"]
    scene = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": -1},  # rr_depth: Mitsuba's default 5
        "sensor": {
            "type": "perspective",
            "fov": float(cam["fov_y"]),
            "fov_axis": "y",
            # Mitsuba's look_at puts camera +x (world +x here) on the film's left, as radbake does:
            # no mirroring needed (checked: the red wall, x = 556, is on the left in both).
            "to_world": mi.ScalarTransform4f().look_at(
                origin=cam["position"], target=cam["look_at"], up=cam["up"]),
            "film": {
                "type": "hdrfilm",
                "width": int(cam["width"]),
                "height": int(cam["height"]),
                "pixel_format": "rgb",
                "component_format": "float32",
                "rfilter": {"type": "box"},
            },
            "sampler": {"type": sampler, "sample_count": spp},
        },
    }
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


def render_mitsuba(mi, dr, scene_path, sampler, spp, seed, out_exr):
    scene = mi.load_dict(mitsuba_scene_dict(mi, scene_path, sampler, spp))
    actual_spp = scene.sensors()[0].sampler().sample_count()
    # Warm-up: the first render of these settings traces and compiles the kernels.
    img = mi.render(scene, spp=actual_spp, seed=seed)
    dr.eval(img)
    dr.sync_thread()
    t0 = time.perf_counter()
    img = mi.render(scene, spp=actual_spp, seed=seed)
    dr.eval(img)
    dr.sync_thread()  # waits for the result
    seconds = time.perf_counter() - t0
    # float32 RGB, channels R G B, as radbake compare reads them
    mi.Bitmap(img, mi.Bitmap.PixelFormat.RGB).write(str(out_exr))
    return seconds, actual_spp


def radbake_render(radbake, threads, scene_path, spp, seed, out_exr):
    """Render with radbake; return (render time it prints, process wall time)."""
    cmd = [str(radbake), "--threads", str(threads), "render", str(scene_path),
           "--integrator", "path", "--spp", str(spp), "--seed", str(seed), "-o", str(out_exr)]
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


def main():
    args = parse_args()
    samplers = [s for s in args.samplers.split(",") if s]
    for s in samplers:
        if s not in MITSUBA_SAMPLERS:
            sys.exit(f"bench-mitsuba.py: unknown sampler {s}")
    mi, dr = import_mitsuba()

    if args.threads > 0:
        dr.set_thread_count(args.threads)
    args.out.mkdir(parents=True, exist_ok=True)
    cam = json.loads(args.scene.read_text())["camera"]
    pixels = int(cam["width"]) * int(cam["height"])

    ref = args.reference
    if ref is None:
        ref = args.out / f"ref{REFERENCE_SPP}.exr"
        print(f"rendering the reference: radbake {REFERENCE_SPP} spp, seed {REFERENCE_SEED} -> {ref}",
              file=sys.stderr)
        radbake_render(args.radbake, args.threads, args.scene, REFERENCE_SPP, REFERENCE_SEED, ref)

    rows = []  # (name, spp, seconds, metrics)
    for s in samplers:
        exr = args.out / f"mitsuba-{s}.exr"
        print(f"Mitsuba {s}, {args.spp} spp (after a warm-up render) ...", file=sys.stderr)
        seconds, spp = render_mitsuba(mi, dr, args.scene, s, args.spp, args.seed, exr)
        rows.append((f"Mitsuba {mi.__version__}, {s}", spp, seconds, compare(args.radbake, exr, ref)))
    exr = args.out / "radbake-sobol.exr"
    print(f"radbake Sobol', {args.spp} spp ...", file=sys.stderr)
    seconds, wall = radbake_render(args.radbake, args.threads, args.scene, args.spp, args.seed, exr)
    rows.append(("radbake, Sobol' (default)", args.spp, seconds, compare(args.radbake, exr, ref)))

    print(f"Cornell box {cam['width']}x{cam['height']}, {args.spp} spp requested, seed {args.seed}, "
          f"threads {args.threads or 'all'}; reference {ref}")
    print(f"Mitsuba {mi.__version__} {mi.variant()}: path, max_depth -1, Russian roulette from depth 5 "
          f"(its default); radbake: roulette from bounce 3. Time: Mitsuba mi.render + the wait for "
          f"the pixels, after one warm-up render; radbake the render time it prints (process wall "
          f"time {wall:.2f} s, with scene load).")
    print()
    print("| renderer | spp | time (s) | relMSE | efficiency (s^-1) | samples/s | mean R G B |")
    print("|---|---|---|---|---|---|---|")
    eff = {}
    sps = {}
    for name, spp, seconds, m in rows:
        e = 1.0 / (m["relmse"] * seconds) if m["relmse"] > 0 else float("inf")
        eff[name] = e
        sps[name] = pixels * spp / seconds
        means = " ".join(f"{c:.4f}" for c in m["test_mean"])
        print(f"| {name} | {spp} | {seconds:.2f} | {m['relmse']:.3e} | {fmt(e)} | "
              f"{sps[name] / 1e6:.2f} M | {means} |")
    ref_means = " ".join(f"{c:.4f}" for c in rows[0][3]["reference_mean"])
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
    odd = [(r[0], r[1]) for r in rows if r[1] != args.spp]
    for name, spp in odd:
        print(f"note: {name} rounds {args.spp} spp to {spp} (its sample count must be a prime squared)")


if __name__ == "__main__":
    main()

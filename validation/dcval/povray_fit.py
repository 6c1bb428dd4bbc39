"""Extinction fitted to renders: the staircase scene (povray_cases.staircase)
shows, column by column, one absorbing medium through 16 known thicknesses
L_k in front of a constant background. Each pixel is an observation
(L_k, value); dcfit fits value = A exp(-sigma_t L) per channel (A and sigma_t
free) by nonlinear least squares (Ceres), once on POV-Ray's 16-bit PNG and
once on dcrender's float EXR, and both sigma_t must match the medium's.

The tolerance is the fit's first-order worst case given a bound on every
observation's error, sum_i |(J^+)_{sigma,i}| e_i with J^+ = (J^T J)^-1 J^T:
  POV-Ray:  e_i = 0.5/65535 (16-bit rounding) + n 2^-24 v_i (float32 sums of n samples)
  dcrender: e_i = n 2^-24 v_i + (sigma_t v_i) 8 2^-24 t_far,i (float32 sums and ray geometry)
(the linearisation error is of the order of the bound squared, ~1e-10).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np

from . import images, povray_cases, reference, render
from .checks import Tally
from .povray_compare import EPS32, float32_geometry_budget, our_terms
from .scene import to_dcrender, to_pov


def observations(scene, image, w, h):
    """(thickness, values (n, 3)) of every pixel whose ray crosses a slab."""
    o, d = reference.camera_rays(scene, w, h)
    thick = np.zeros((h, w))
    for box in scene.boxes:
        t0, t1 = reference.box_interval(o, d, box)
        thick = np.where(t1 > t0, t1 - t0, thick)
    sel = thick > 0
    return thick[sel], image[sel], sel


def run_fit(dcfit, name, x, y, bounds, scale, work):
    """Fit every channel with dcfit; returns its parsed output."""
    doc = {"degree": 1, "fit_scale": True,
           "channels": [{"x": x.tolist(), "y": y[:, c].tolist(), "scale": float(scale[c]),
                         "error_bound": bounds[:, c].tolist()} for c in range(3)]}
    src = os.path.join(work, f"{name}_observations.json")
    dst = os.path.join(work, f"{name}_fit.json")
    with open(src, "w") as f:
        json.dump(doc, f)
    run = subprocess.run([dcfit, "table", src, dst], capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(f"dcfit table {src} failed: {run.stderr.strip()}")
    print("\n".join("         " + line for line in run.stdout.strip().splitlines()))
    with open(dst) as f:
        return json.load(f)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="sigma_t fitted to POV-Ray and dcrender staircase renders")
    ap.add_argument("--size", type=int, default=32)
    ap.add_argument("--out", required=True)
    ap.add_argument("--dcrender", default="build/bin/dcrender")
    ap.add_argument("--dcfit", default="build/bin/dcfit")
    ap.add_argument("--exr-to-npy", default="build/validation/exr_to_npy")
    ap.add_argument("--plugins", default="build/plugins")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--result")
    args = ap.parse_args(argv)

    tally = Tally("validation-povfit")
    scene = povray_cases.staircase()
    w = h = args.size
    os.makedirs(args.out, exist_ok=True)
    summary = {"size": w, "fits": []}
    try:
        render.require_povray()
        for tool, what in ((args.dcrender, "dcrender"), (args.dcfit, "dcfit"), (args.exr_to_npy, "exr_to_npy")):
            render.require_file(tool, what)
        margin = reference.entry_margin(scene, w, h)
        tally.check(margin > 1e-3, f"staircase: every pixel ray enters its slab {margin:.3g} away from a slab "
                                   f"edge (> 1e-3: no pixel is ambiguous between two slabs)")
        pov_path = os.path.join(args.out, "staircase.pov")
        json_path = os.path.join(args.out, "staircase.json")
        with open(pov_path, "w") as f:
            f.write(to_pov(scene, w, h))
        with open(json_path, "w") as f:
            f.write(to_dcrender(scene, w, h, seed=1))
        png = os.path.join(args.out, "povray.png")
        exr = os.path.join(args.out, "ours.exr")
        t_pov = render.run_povray(pov_path, png, w, h, args.threads)
        t_ours = render.run_dcrender(args.dcrender, json_path, exr, args.plugins, 1, args.threads)
        truth = np.asarray(scene.boxes[0].medium.sigma_a) + np.asarray(scene.boxes[0].medium.sigma_s)
        bg = np.asarray(scene.background)

        x, y_pov, sel = observations(scene, images.read_png16(png), w, h)
        _, y_ours, _ = observations(scene, images.read_exr(exr, args.exr_to_npy), w, h)
        t_far = reference.exit_distance(scene, w, h)[sel][:, None]
        pov_terms = scene.pov.samples
        bound_pov = images.PNG16_HALF_CODE + pov_terms * EPS32 * np.abs(y_pov)
        bound_ours = our_terms(scene) * EPS32 * np.abs(y_ours) + float32_geometry_budget(scene, y_ours, t_far)

        for name, y, bounds, seconds in (("povray", y_pov, bound_pov, t_pov), ("ours", y_ours, bound_ours, t_ours)):
            fit = run_fit(args.dcfit, name, x, y, bounds, bg, args.out)
            for c, ch in enumerate(fit["channels"]):
                sigma, scale = ch["estimate"]
                b_sigma, b_scale = ch["error_bound"]
                err = sigma - truth[c]
                tally.check(abs(err) <= b_sigma,
                            f"{name:7s} ch {c}: sigma_t = {sigma:.8f} (true {truth[c]:g}), error {err:+.2e}, "
                            f"tolerance {b_sigma:.2e} (first-order bound from the observation errors); "
                            f"std error {ch['std_error'][0]:.1e}")
                tally.check(abs(scale - bg[c]) <= b_scale,
                            f"{name:7s} ch {c}: background A = {scale:.8f} (true {bg[c]:g}), error "
                            f"{scale - bg[c]:+.2e}, tolerance {b_scale:.2e}")
                summary["fits"].append({"renderer": name, "channel": c, "truth": float(truth[c]),
                                        "background": float(bg[c]), "seconds": seconds, **ch})
    except (render.ToolMissing, RuntimeError, ValueError, OSError) as e:
        tally.error(str(e))
    with open(os.path.join(args.out, "povfit.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(tally.summary())
    tally.write_result(args.result)
    return 0 if tally.failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

"""POV-Ray versus dcrender, case by case (povray_cases.py), each also against
the independent reference (reference.py).

Every pixel of every case must satisfy three budgets built from stated error
sources, never tuned to the measured differences:

  POV-Ray vs reference:   q + d_pov + f32(POV)
  ours vs reference:      d_ours + f32(ours) + noise
  ours vs POV-Ray:        q + d_pov + f32(POV) + d_ours + f32(ours) + noise

  q       half a code of a 16-bit PNG, 0.5/65535 = 7.6e-6 (POV-Ray's output)
  d_pov   |POV method-2 emulation - reference| at that pixel: POV-Ray's
          discretisation (midpoint samples, interval compositing, point-light
          fade 1/(r^2 + D0^2))
  f32     float32 arithmetic, the worst case of recursive summation
          n 2^-24 |value| for n summed terms (POV-Ray's colours are float32
          and it sums intervals x samples terms; the library sums its light
          samples and steps in float32, dcrender averages pixel samples in
          double), plus for our float32 ray geometry an error of 8 2^-24 t
          in the distances (t the exit distance from the camera), which moves
          the value by at most (sigma_t,max |value| + V) times that, V the
          per-pixel total variation of the source along the ray plus its
          values where the ray enters and leaves each box (an error delta in
          every sample distance and in the ends changes the integral by at
          most delta times V, to first order; reference.source_variation).
          A scene-wide bound S_max on the source was used before; V is
          far smaller away from a point light just outside the medium, and
          up to 2 S_max where the source is as large at both ends of a ray
  d_ours  our discretisation: 0 for homogeneous media (one segment is exact);
          for the linear density the midpoint piecewise-constant bound
          h^2 (|b_t| / 8 + (slope / offset) kappa / (12 L)) relative, with h the
          step length, b_t the extinction gradient and kappa the largest
          log-derivative of T x light along the ray (see ramp_bias_bound)
  noise   5 standard deviations of the Monte Carlo noise of the averaged
          image, estimated from n renders with different seeds (n = 2 unless
          the case says otherwise): the larger of a uniform model (RMS over
          the pixels of the standard error of the mean, (A - B)/2 for n = 2)
          and a relative one (RMS of it over ref) x ref. Where a point light
          sits close to the medium the noise gathers near it (measured up to
          5x the image RMS in the top rows of the phase cases), which no
          image-wide model covers; such cases use n = 16 renders and also
          the per-pixel bound t s / sqrt(n), s the pixel's sample standard
          deviation and t the Student-t quantile of n - 1 degrees of freedom
          with the two-sided probability of 5 normal sigmas (t = 8.27 for
          n = 16)

A case's contrasts (wrong models: another phase function, a conversion
left out, shadows that should not be there) must each be told apart: the
reference of the wrong model has to lie outside the ours-vs-POV-Ray budget
in at least CONTRAST_MIN_FRACTION of the pixels where it differs from the
right one by more than q (a renderer that computed the wrong model would
fail there). Before the cases, the reference's phase functions are
integrated over the sphere: 1 within 1e-9, and the mean cosines the cases
quote.

Run: /usr/bin/python3 -m dcval.povray_compare --size 32 --out DIR ...
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time

import numpy as np

from . import images, povray_cases, reference, render
from .checks import Tally
from .scene import Scene, to_dcrender, to_pov

EPS32 = 2.0 ** -24
NOISE_SIGMAS = 5.0
# Two-sided tail probability of NOISE_SIGMAS normal sigmas: the per-pixel
# Student-t bound of cases with more than two renders uses the same level.
NOISE_TAIL = math.erfc(NOISE_SIGMAS / math.sqrt(2.0))
REL_FLOOR = 0.02  # relative differences are reported over values >= this (POV-Ray notes)
# The ramp shader's step rule (plugins/ramp/ramp.c): at step rate 1, N =
# ceil(|change of the largest-channel extinction| * length / (2 * 0.01)).
RAMP_TAU_TOLERANCE = 0.01
# A contrast (wrong model) must fall outside the budget in at least this
# fraction of the pixels it changes: most of them, not a few.
CONTRAST_MIN_FRACTION = 0.5


def float32_sum_budget(value, terms: float):
    """Worst case of summing `terms` float32 values whose total is value."""
    return max(terms, 1.0) * EPS32 * np.abs(value)


def float32_geometry_budget(scene: Scene, value, t_far, variation=None):
    """A float32 distance error of 8 ulp of t_far, propagated to the value:
    through the extinction (sigma_t,max |value|) and through the source,
    bounded per pixel by reference.source_variation (its total variation
    along the ray plus its end values) when given, else by the scene-wide
    source bound."""
    source = reference.source_bound(scene) if variation is None else variation
    return (reference.max_extinction(scene) * np.abs(value) + source) * 8.0 * EPS32 * t_far


def ramp_steps(scene: Scene, box) -> int:
    """Steps our march takes along z through the ramp box at the case's rate."""
    m = box.medium
    kt = np.asarray(m.sigma_s) + np.asarray(m.sigma_a)
    length = box.upper[2] - box.lower[2]
    change = abs(m.density.slope) * float(kt.max())
    n = max(1, math.ceil(change * length / (2.0 * RAMP_TAU_TOLERANCE)))
    return max(1, math.ceil(n * scene.ours.step_rate - 1e-4))


def ramp_bias_bound(scene: Scene, box) -> np.ndarray:
    """Relative bound (per channel) on the bias of midpoint piecewise-constant
    marching along z through a density a + b s: within a step of length h the
    optical depth is off by at most |b_t| h^2 / 8 (exact at step ends), and the
    piecewise-constant source term's first moment costs at most
    (b / (a L)) h^2 kappa / 12 relative, kappa bounding |d ln(T L_light)/dt| by
    the largest extinction plus the extinction gradient times the box diagonal
    (the longest shadow path)."""
    m = box.medium
    d = m.density
    length = box.upper[2] - box.lower[2]
    kt = np.asarray(m.sigma_s) + np.asarray(m.sigma_a)
    h = length / ramp_steps(scene, box)
    bt = kt * abs(d.slope) / length
    diag = math.dist(box.lower, box.upper)
    kappa = kt * max(d.offset, d.offset + d.slope) + bt * diag
    source_ratio = abs(d.slope) / (d.offset * length) if d.offset > 0 else math.inf
    return h * h * (bt / 8.0 + source_ratio * kappa / 12.0)


def our_terms(scene: Scene) -> float:
    """Float32 terms the library sums for one camera ray: light samples and steps."""
    steps = max((ramp_steps(scene, b) for b in scene.boxes if b.medium.density is not None), default=1)
    return scene.ours.light_samples + steps


def diff_stats(a, b, ref):
    d = np.abs(a - b)
    sel = np.abs(ref) >= REL_FLOOR
    rel = d[sel] / np.abs(ref[sel]) if np.any(sel) else np.zeros(1)
    return {"max_abs": float(d.max()), "mean_abs": float(d.mean()), "max_rel": float(rel.max()),
            "mean_rel": float(rel.mean())}


def thresholds(tol, ref):
    sel = np.abs(ref) >= REL_FLOOR
    return {"abs": float(tol.max()), "rel": float((tol[sel] / np.abs(ref[sel])).max()) if np.any(sel) else 0.0}


def run_case(scene: Scene, size: int, out: str, tools: dict, tally: Tally) -> dict:
    w = h = size
    case_dir = os.path.join(out, scene.name)
    os.makedirs(case_dir, exist_ok=True)
    pov_path = os.path.join(case_dir, f"{scene.name}.pov")
    json_path = os.path.join(case_dir, f"{scene.name}.json")
    with open(pov_path, "w") as f:
        f.write(to_pov(scene, w, h))
    with open(json_path, "w") as f:
        f.write(to_dcrender(scene, w, h, seed=1))

    png_path = os.path.join(case_dir, "povray.png")
    t_pov = render.run_povray(pov_path, png_path, w, h, tools["threads"])
    t_ours = []
    ours_runs = []
    renders = scene.ours.renders
    for seed in range(1, renders + 1):
        exr = os.path.join(case_dir, f"ours_seed{seed}.exr")
        t_ours.append(render.run_dcrender(tools["dcrender"], json_path, exr, tools["plugins"], seed,
                                          tools["threads"]))
        ours_runs.append(images.read_exr(exr, tools["exr_to_npy"]))
    pov = images.read_png16(png_path)
    runs = np.stack(ours_runs)
    ours = runs.mean(axis=0)

    exact = reference.exact_image(scene, w, h)
    emu = reference.pov_emulated_image(scene, w, h)
    mask = reference.hit_mask(scene, w, h)

    q = images.PNG16_HALF_CODE
    pov_terms = max(reference.pov_intervals(scene, b) for b in scene.boxes) * scene.pov.samples
    d_pov = np.abs(emu - exact)
    f32_pov = float32_sum_budget(exact, pov_terms)
    d_ours = np.zeros_like(exact)
    for box in scene.boxes:
        if box.medium.density is not None:
            d_ours = np.maximum(d_ours, ramp_bias_bound(scene, box) * np.abs(exact))
    t_far = reference.exit_distance(scene, w, h)[..., None]
    variation = reference.source_variation(scene, w, h)[..., None]
    f32_ours = float32_sum_budget(exact, our_terms(scene)) + float32_geometry_budget(scene, exact, t_far, variation)
    # Standard error of the mean image, per pixel; (A - B)/2 in size for n = 2.
    sem = runs.std(axis=0, ddof=1) / math.sqrt(renders)
    sigma_abs = np.sqrt(np.mean(sem[mask] ** 2, axis=0)) if np.any(mask) else np.zeros(3)
    with np.errstate(divide="ignore", invalid="ignore"):
        relh = np.where(np.abs(exact) > 1e-6, sem / np.abs(exact), 0.0)
    sigma_rel = np.sqrt(np.mean(relh[mask] ** 2, axis=0)) if np.any(mask) else np.zeros(3)
    noise = NOISE_SIGMAS * np.maximum(sigma_abs, sigma_rel * np.abs(exact))
    t_pixel = 0.0
    if renders > 2:
        from scipy import stats
        t_pixel = float(stats.t.isf(NOISE_TAIL / 2.0, renders - 1))
        noise = np.maximum(noise, t_pixel * sem)

    tol_pov = q + d_pov + f32_pov
    tol_ours = d_ours + f32_ours + noise
    tol_both = tol_pov + tol_ours

    result = {
        "name": scene.name, "title": scene.title, "closed_form": scene.closed_form, "size": size,
        "povray": {"intervals": max(reference.pov_intervals(scene, b) for b in scene.boxes),
                   "samples": scene.pov.samples, "seconds": t_pov},
        "ours": {"spp": scene.ours.spp, "renders": renders, "light_samples": scene.ours.light_samples,
                 "step_rate": scene.ours.step_rate, "jitter": scene.ours.jitter, "seconds": t_ours},
        "pov_vs_reference": diff_stats(pov, exact, exact), "ours_vs_reference": diff_stats(ours, exact, exact),
        "ours_vs_pov": diff_stats(ours, pov, exact), "pov_vs_emulation": diff_stats(pov, emu, exact),
        "threshold_pov": thresholds(tol_pov, exact), "threshold_ours": thresholds(tol_ours, exact),
        "threshold_both": thresholds(tol_both, exact),
        "budget": {"quantisation": q, "pov_discretisation_max": float(d_pov.max()),
                   "ours_discretisation_max": float(d_ours.max()), "noise_sigma_abs": sigma_abs.tolist(),
                   "noise_sigma_rel": sigma_rel.tolist(), "noise_max": float(noise.max()),
                   "noise_t_per_pixel": t_pixel},
    }
    np.savez_compressed(os.path.join(case_dir, "images.npz"), povray=pov, ours=ours, ours_a=ours_runs[0],
                        ours_b=ours_runs[1], reference=exact, emulation=emu, tolerance=tol_both, mask=mask)

    def check(name, a, b, tol, stats, thr):
        bad = int(np.count_nonzero(np.abs(a - b) > tol))
        tally.check(bad == 0, f"{scene.name:13s} {name:20s} max abs {stats['max_abs']:.2e} (threshold "
                              f"{thr['abs']:.2e}), max rel {stats['max_rel']:.2e} (threshold {thr['rel']:.2e})"
                              + (f", {bad} values over their budget" if bad else ""))

    check("POV-Ray vs reference", pov, exact, tol_pov, result["pov_vs_reference"], result["threshold_pov"])
    check("ours vs reference", ours, exact, tol_ours, result["ours_vs_reference"], result["threshold_ours"])
    check("ours vs POV-Ray", ours, pov, tol_both, result["ours_vs_pov"], result["threshold_both"])

    result["contrasts"] = []
    for label, wrong in scene.contrasts:
        # The wrong models are far outside the budget: a looser quadrature will do.
        alt = reference.exact_image(wrong, w, h, tol=1e-6)
        dev = np.abs(alt - exact)
        changed = int(np.count_nonzero(np.any(dev > q, axis=-1) & mask))
        over = int(np.count_nonzero(np.any(dev > tol_both, axis=-1) & mask))
        stats = diff_stats(alt, exact, exact)
        result["contrasts"].append({"label": label, "vs_reference": stats, "pixels_over_budget": over,
                                    "pixels_changed": changed})
        tally.check(changed > 0 and over >= CONTRAST_MIN_FRACTION * changed,
                    f"{scene.name:13s} can tell '{label}': it is max abs {stats['max_abs']:.2e}, max rel "
                    f"{stats['max_rel']:.2e} (mean rel {stats['mean_rel']:.2e}) from the reference, outside the "
                    f"ours-vs-POV-Ray budget in {over} of the {changed} pixels it changes")
    ours_seconds = " + ".join(f"{t:.2f}" for t in t_ours) if renders <= 2 else f"{sum(t_ours):.2f} (total)"
    print(f"         {scene.name}: POV-Ray {t_pov:.2f} s, dcrender {ours_seconds} s "
          f"({renders} seeds x {scene.ours.spp} spp), noise sigma {sigma_abs.max():.1e} abs / {sigma_rel.max():.1e} rel"
          + (f", per-pixel bound {t_pixel:.2f} x standard error" if t_pixel else ""))
    return result


def check_phase_functions(tally: Tally) -> None:
    """reference.phase integrates to 1 over the sphere for every phase function
    the cases use, with the mean cosines the cases quote."""
    from .scene import Medium
    expected = {("hg", 0.6): 0.6, ("hg", -0.6): -0.6, ("hg", 0.8): 0.8, ("hg", -0.8): -0.8,
                ("isotropic", 0.0): 0.0, ("rayleigh", 0.0): 0.0,
                ("mie_hazy", 0.0): povray_cases.MIE_HAZY_MEAN_COSINE,
                ("mie_murky", 0.0): povray_cases.MIE_MURKY_MEAN_COSINE}
    worst_norm = worst_cos = 0.0
    for (kind, g), mean_cos in expected.items():
        norm, cos = reference.phase_moments(Medium(phase=kind, g=g))
        worst_norm = max(worst_norm, abs(norm - 1.0))
        worst_cos = max(worst_cos, abs(cos - mean_cos))
    tally.check(worst_norm < 1e-9 and worst_cos < 1e-9,
                f"reference phase functions ({', '.join(sorted({k for k, _ in expected}))}): integral over the "
                f"sphere 1 within {worst_norm:.1e}, mean cosines within {worst_cos:.1e} of the stated ones")


def tool_paths(args) -> dict:
    return {"dcrender": args.dcrender, "exr_to_npy": args.exr_to_npy, "plugins": args.plugins,
            "threads": args.threads}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=32, help="image width = height in pixels")
    ap.add_argument("--out", required=True, help="folder for scenes, renders and results")
    ap.add_argument("--cases", default="", help="comma-separated case names (default: all)")
    ap.add_argument("--dcrender", default="build/bin/dcrender")
    ap.add_argument("--exr-to-npy", default="build/validation/exr_to_npy")
    ap.add_argument("--plugins", default="build/plugins")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--quality", type=int, default=1,
                    help="multiply every case's samples per pixel by this (less noise, tighter budgets)")
    ap.add_argument("--result", help="write the result line for make check here")
    args = ap.parse_args(argv)

    tally = Tally("validation-povray")
    names = [n for n in args.cases.split(",") if n] or [c.name for c in povray_cases.CASES]
    results = []
    try:
        render.require_povray()
        render.require_file(args.dcrender, "dcrender")
        render.require_file(args.exr_to_npy, "exr_to_npy")
        check_phase_functions(tally)
        for name in names:
            scene = povray_cases.by_name(name)
            if args.quality > 1:
                scene = dataclasses.replace(
                    scene, ours=dataclasses.replace(scene.ours, spp=scene.ours.spp * args.quality))
            try:
                results.append(run_case(scene, args.size, args.out, tool_paths(args), tally))
            except (RuntimeError, ValueError, OSError) as e:
                tally.error(f"{name}: {e}")
    except (render.ToolMissing, KeyError) as e:
        tally.error(str(e))
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "povray.json"), "w") as f:
        json.dump({"size": args.size, "cases": results, "generated": time.strftime("%Y-%m-%d %H:%M:%S")}, f,
                  indent=1)
    print(tally.summary())
    tally.write_result(args.result)
    return 0 if tally.failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

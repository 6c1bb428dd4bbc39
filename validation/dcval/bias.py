"""Bias of decoupled ray marching against ground truth.

1. Closed forms first (no step bias possible): on a grey homogeneous medium
   the decoupled estimator with its one segment equals the closed form to
   float32 precision, pixel by pixel, with no noise beyond rounding; the
   reference estimator agrees with the closed form and with the quadrature
   of a linear density within its own noise, which validates the ground
   truth itself.
2. Clouds (the procedural noise cloud and the WDAS cloud through vdb.so):
   decoupled images at step rates x0.5 .. x8 against the unbiased reference
   estimator (ratio tracking, tentative collisions at the majorant):
   - the error against the reference, mean over pixels with signal of D
     relative to that of R, with its standard error;
   - the bias below the reference's noise, from common random numbers: the
     same seeds at rates r and 2r give X_r - X_2r almost without noise, for
     the default per-step jitter (image mean) and for midpoint steps
     (per-pixel RMS, whose slope shows the midpoint rule's order);
   - asserted: the midpoint slope, the per-step change shrinking, x8 agreeing
     with the reference (convergence to the truth), the default rate within
     1 % (upper 3-sigma bound) and the reference's noise at most a quarter of
     that 1 %.

Noise is measured, never assumed: every configuration is rendered with two
seeds, and (A - B)/2 estimates the error of the mean image (A + B)/2.

Run: /usr/bin/python3 -m dcval.bias --size 16 --out DIR --data DC_DATA ...
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import os
import shutil
import sys
import time

import numpy as np

from . import images, povray_cases, reference, render
from .checks import Tally
from .scene import to_dcrender

RATES = (0.5, 1.0, 2.0, 4.0, 8.0)
DEFAULT_RATE = 1.0
SIGNAL_FRACTION = 0.01   # pixels with signal: reference above 1 % of its maximum
DEFAULT_RATE_LIMIT = 0.01
NOISE_SIGMAS = 5.0


def cloud_scenes(data_dir: str):
    """The two clouds as dcrender documents (film and integrator filled in later)."""
    light = {"type": "distant", "direction": [-0.45, -0.85, 0.3], "irradiance": 3.0}
    noise = {
        "camera": {"type": "orthographic", "position": [0, 0, -5], "look_at": [0, 0, 0], "up": [0, 1, 0],
                   "width": 3.2, "height": 3.2},
        "background": [0.05, 0.05, 0.05],
        "lights": [light],
        "volumes": [{"name": "noise_cloud", "plugin": "noise", "shader": "noise",
                     "params": {"radius": 1.0, "density": 5.0, "albedo": [0.95, 0.95, 0.95], "g": 0.3,
                                "frequency": 1.6, "octaves": 4, "coverage": 0.4, "falloff": 0.35, "seed": 7},
                     "transform": {"scale": [1.5, 1.0, 1.2]}}],
    }
    # The WDAS cloud's voxels span [-220, 197] x [-70, 213] x [-300, 210] in
    # file units: scaled by 1/250 and centred it fits a 2-unit view.
    wdas = {
        "camera": {"type": "orthographic", "position": [0, 0, -5], "look_at": [0, 0, 0], "up": [0, 1, 0],
                   "width": 1.8, "height": 1.8},
        "background": [0.05, 0.05, 0.05],
        "lights": [light],
        "volumes": [{"name": "wdas_cloud", "plugin": "vdb", "shader": "vdb",
                     "params": {"filename": os.path.abspath(os.path.join(data_dir, "vdb",
                                                                         "wdas_cloud_sixteenth.vdb")),
                                "density_scale": 10.0, "albedo": [0.95, 0.95, 0.95], "g": 0.3},
                     "transform": {"scale": 0.004, "translate": [0.047, -0.287, 0.18]}}],
    }
    return {"noise_cloud": noise, "wdas_cloud": wdas}


# Distance samples per camera ray of the decoupled renders: at equal cost
# they lower the noise far more than camera samples do (one march, L
# shadow rays).
LIGHT_SAMPLES = 16


def with_settings(doc: dict, size: int, spp: int, estimator: str, rate: float) -> dict:
    d = json.loads(json.dumps(doc))
    # One ray through each pixel centre: the study is about the volume
    # estimators, not about integrating the pixel footprint (whose noise at
    # 16 voxels a pixel would dominate).
    d["film"] = {"width": size, "height": size, "samples": spp, "pixel_center": True, "seed": 1}
    d["integrator"] = {"estimator": estimator, "step_rate": rate, "shadow_step_rate": rate,
                       "light_samples": LIGHT_SAMPLES if estimator == "decoupled" else 1,
                       "jitter": "per_step", "max_bounces": 0}
    return d


class Renderer:
    """dcrender runs with two seeds each, cached by content: the scene text,
    the seed and the bytes of dcrender and of the plugins."""

    def __init__(self, args, work: str):
        self.args = args
        self.work = work
        self.cache = args.cache
        h = hashlib.sha256()
        for path in [args.dcrender] + sorted(
                os.path.join(args.plugins, f) for f in os.listdir(args.plugins) if f.endswith(".so")):
            with open(path, "rb") as f:
                h.update(f.read())
        self.tools_hash = h.hexdigest()
        self.seconds = {}

    def pair(self, name: str, doc: dict):
        """Mean image and per-pixel half-difference of two seeds, and seconds per render."""
        text = json.dumps(doc, sort_keys=True)
        scene_path = os.path.join(self.work, f"{name}.json")
        with open(scene_path, "w") as f:
            f.write(text)
        exrs, jobs, secs = [], [], [float("nan"), float("nan")]
        for i, seed in enumerate((1, 2)):
            key = hashlib.sha256((self.tools_hash + text + str(seed)).encode()).hexdigest()[:20]
            exr = os.path.join(self.work, f"{name}_seed{seed}.exr")
            cached = os.path.join(self.cache, key + ".exr") if self.cache else None
            exrs.append((exr, cached))
            if cached and os.path.exists(cached):
                shutil.copyfile(cached, exr)
            else:
                jobs.append((i, exr, seed))
        if jobs:
            times = render.run_dcrender_many(self.args.dcrender, [(scene_path, exr, seed) for _, exr, seed in jobs],
                                             self.args.plugins, self.args.threads)
            for (i, _, _), t in zip(jobs, times):
                secs[i] = t
        imgs = []
        for exr, cached in exrs:
            if cached and not os.path.exists(cached):
                os.makedirs(self.cache, exist_ok=True)
                shutil.copyfile(exr, cached)
            imgs.append(images.read_exr(exr, self.args.exr_to_npy))
        self.seconds[name] = secs
        shown = " + ".join("cached" if math.isnan(x) else f"{x:.1f}" for x in secs)
        print(f"         rendered {name}: {shown} s", flush=True)
        return 0.5 * (imgs[0] + imgs[1]), 0.5 * (imgs[0] - imgs[1]), secs


def _signal_means(x, signal):
    return x.mean(axis=-1)[signal]


def vs_reference(d, dh, r, rh, signal):
    """Errors of image d against reference r over signal pixels (channel mean).
    dh, rh are the half-differences of the two seeds (noise of the means)."""
    dm, rm = _signal_means(d, signal), _signal_means(r, signal)
    dv, rv = _signal_means(dh, signal) ** 2, _signal_means(rh, signal) ** 2
    diff = dm - rm
    n = diff.size
    bias2 = diff ** 2 - dv - rv             # unbiased estimate of the squared bias, per pixel
    norm = float(np.sum(rm ** 2))
    total = float(rm.sum())
    # The mean over signal pixels of D relative to that of R: a ratio of sums,
    # so the reference's noise does not enter a denominator pixel by pixel.
    return {
        "mean_rel": float(diff.sum()) / total,
        "mean_rel_se": math.sqrt(float(np.sum(dv + rv))) / total,
        "mean_rel_se_reference": math.sqrt(float(np.sum(rv))) / total,
        "mean_abs_rel": float(np.mean(np.abs(diff) / rm)),
        "pixels": n,
        "rms_bias": math.sqrt(max(float(bias2.sum()), 0.0) / norm),
        "rms_noise_ours": math.sqrt(float(np.sum(dv)) / norm),
        "rms_noise_reference": math.sqrt(float(np.sum(rv)) / norm),
    }


def successive(x_r, xh_r, x_2r, xh_2r, r, signal):
    """X_r - X_2r with common random numbers (same seeds): its image mean and
    per-pixel RMS relative to the reference-free mean image, each with the
    noise taken out (from the seeds' half-differences)."""
    dm = _signal_means(x_r, signal) - _signal_means(x_2r, signal)
    dv = (_signal_means(xh_r, signal) - _signal_means(xh_2r, signal)) ** 2
    base = _signal_means(x_2r, signal)
    n = dm.size
    rms2 = float(np.sum(dm ** 2 - dv))
    rms_se = float(np.sqrt(np.sum((dm ** 2 - dv - rms2 / n) ** 2)))
    norm = float(np.sum(base ** 2))
    rms = math.sqrt(max(rms2, 0.0) / norm)
    total = float(base.sum())
    return {"mean_rel": float(dm.sum()) / total, "mean_rel_se": math.sqrt(float(np.sum(dv))) / total,
            "rms_rel": rms, "rms_rel_se": rms_se / (2.0 * math.sqrt(max(rms2, rms_se) * norm))}


def loglog_slope(x, y):
    lx, ly = np.log(np.asarray(x, float)), np.log(np.abs(np.asarray(y, float)))
    return float(np.polyfit(lx, ly, 1)[0])


def resolved_slope(rates, values, errors, min_points=3):
    """Slope over the points resolved above 3 standard errors (nan if fewer
    than min_points)."""
    pts = [(r, v) for r, v, e in zip(rates, values, errors) if abs(v) > 3.0 * e]
    if len(pts) < min_points:
        return float("nan"), len(pts)
    return loglog_slope([p[0] for p in pts], [p[1] for p in pts]), len(pts)


def run_cloud(name, doc, args, rend: Renderer, tally: Tally, out_dir: str) -> dict:
    ref, ref_h, ref_s = rend.pair(f"{name}_reference", with_settings(doc, args.size, args.spp_reference,
                                                                     "reference", 1.0))
    # Pixels with signal: where the cloud changes what the background alone
    # would give by more than 1 % of the largest such change.
    change = np.abs(ref.mean(axis=-1) - float(np.mean(doc["background"])))
    signal = change > SIGNAL_FRACTION * change.max()
    arrays = {"reference": ref, "reference_half": ref_h, "signal": signal}
    series = {}
    for jitter in ("per_step", "midpoint"):
        series[jitter] = []
        for rate in RATES:
            d = with_settings(doc, args.size, args.spp, "decoupled", rate)
            d["integrator"]["jitter"] = jitter
            img, half, secs = rend.pair(f"{name}_{jitter}_x{rate:g}", d)
            series[jitter].append((rate, img, half, secs))
            arrays[f"{jitter}_x{rate:g}"] = img
    np.savez_compressed(os.path.join(out_dir, f"{name}.npz"), **arrays)

    rows = []
    for rate, img, half, secs in series["per_step"]:
        m = vs_reference(img, half, ref, ref_h, signal)
        m.update({"step_rate": rate, "seconds": secs})
        rows.append(m)
    conv = {}
    for jitter, runs in series.items():
        conv[jitter] = []
        for (r, a, ah, _), (_, b, bh, _) in zip(runs[:-1], runs[1:]):
            c = successive(a, ah, b, bh, r, signal)
            c["step_rate"] = r
            conv[jitter].append(c)
    for row in rows:
        print(f"         {name} per_step x{row['step_rate']:<4g} vs reference: mean(D-R)/mean(R) "
              f"{row['mean_rel']:+.2e} +- {row['mean_rel_se']:.1e}, mean |D-R|/R {row['mean_abs_rel']:.2e}, "
              f"RMS bias {row['rms_bias']:.1e} (noise ours {row['rms_noise_ours']:.1e}, "
              f"reference {row['rms_noise_reference']:.1e})")
    for jitter, cs in conv.items():
        for c in cs:
            print(f"         {name} {jitter:8s} x{c['step_rate']:g} - x{2 * c['step_rate']:g}: image mean "
                  f"{c['mean_rel']:+.2e} +- {c['mean_rel_se']:.1e}, per-pixel RMS {c['rms_rel']:.2e} "
                  f"+- {c['rms_rel_se']:.1e}")

    rates = [c["step_rate"] for c in conv["midpoint"]]
    slope_mid, n_mid = resolved_slope(rates, [c["rms_rel"] for c in conv["midpoint"]],
                                      [c["rms_rel_se"] for c in conv["midpoint"]])
    slope_ps, n_ps = resolved_slope(rates, [c["mean_rel"] for c in conv["per_step"]],
                                    [c["mean_rel_se"] for c in conv["per_step"]])
    slope_ref, n_ref = resolved_slope([r["step_rate"] for r in rows], [r["mean_rel"] for r in rows],
                                      [r["mean_rel_se"] for r in rows], min_points=2)
    print(f"         {name}: error against the reference falls as rate^{slope_ref:.2f} over the {n_ref} rates "
          f"resolved above 3 standard errors (nan: fewer than 2 resolved at this sample count)")
    tally.check(n_mid >= 3 and slope_mid < -1.0,
                f"{name}: midpoint steps: per-pixel RMS of X_r - X_2r falls as rate^{slope_mid:.2f} "
                f"({n_mid} of {len(rates)} differences resolved; the midpoint rule predicts -2; must be < -1)")
    ps = conv["per_step"]
    tally.check(abs(ps[-1]["mean_rel"]) < abs(ps[0]["mean_rel"]) / 4.0 or
                abs(ps[-1]["mean_rel"]) <= 3.0 * ps[-1]["mean_rel_se"] < abs(ps[0]["mean_rel"]) / 4.0,
                f"{name}: per-step jitter (default): image-mean change X_r - X_2r {ps[0]['mean_rel']:+.1e} at x0.5 "
                f"-> {ps[-1]['mean_rel']:+.1e} +- {ps[-1]['mean_rel_se']:.0e} at x4 (must fall by more than 4x); "
                f"slope {slope_ps:.2f} over {n_ps} resolved")
    # The converged limit is the reference: D_8 against R within 3 standard
    # errors plus what refining once more would still change (X_4 - X_8).
    fine = rows[-1]
    tail = abs(ps[-1]["mean_rel"])
    tally.check(abs(fine["mean_rel"]) <= 3.0 * fine["mean_rel_se"] + tail,
                f"{name}: x8 converges to the unbiased reference: mean(D-R)/mean(R) {fine['mean_rel']:+.2e} "
                f"(limit 3 x {fine['mean_rel_se']:.1e} standard error + {tail:.1e} left to converge)")
    default = next(r for r in rows if r["step_rate"] == DEFAULT_RATE)
    upper = abs(default["mean_rel"]) + 3.0 * default["mean_rel_se"]
    tally.check(upper <= DEFAULT_RATE_LIMIT,
                f"{name}: default step rate x1: mean over {int(signal.sum())} pixels with signal, (D - R)/R = "
                f"{default['mean_rel']:+.2e} +- {default['mean_rel_se']:.1e}; upper 3-sigma bound {upper:.2e} "
                f"(limit {DEFAULT_RATE_LIMIT:g})")
    tally.check(default["mean_rel_se_reference"] <= 0.25 * DEFAULT_RATE_LIMIT,
                f"{name}: the reference's own noise adds {default['mean_rel_se_reference']:.1e} standard error "
                f"to that mean (at most a quarter of the {DEFAULT_RATE_LIMIT:g} it certifies); per-pixel RMS "
                f"noise {default['rms_noise_reference']:.1e}")
    return {"name": name, "size": args.size, "spp": args.spp, "spp_reference": args.spp_reference,
            "signal_pixels": int(signal.sum()), "vs_reference": rows, "successive": conv,
            "slope_midpoint_rms": slope_mid, "slope_per_step_mean": slope_ps, "slope_vs_reference": slope_ref,
            "resolved_vs_reference": n_ref, "reference_seconds": ref_s}


def run_closed_forms(args, rend: Renderer, tally: Tally, out_dir: str) -> list:
    """Decoupled on a grey homogeneous medium (exact, noiseless) and the
    reference estimator on a homogeneous and a linear-density medium, against
    reference.exact_image."""
    results = []
    size = args.size
    # Grey: sigma_t and sigma_s equal in every channel, so the distance pdf is
    # proportional to sigma_s T and the weight is constant; the shadow length
    # to the +x face is constant along each orthographic ray.
    grey = dataclasses.replace(
        povray_cases.by_name("iso_parallel"), name="grey_homogeneous",
        boxes=(dataclasses.replace(povray_cases.by_name("iso_parallel").boxes[0],
                                   medium=povray_cases.Medium(sigma_s=(0.8, 0.8, 0.8), sigma_a=(0.4, 0.4, 0.4))),))
    cases = (
        (grey, "decoupled", 1, 1),
        (grey, "reference", args.spp_reference, 1),
        (povray_cases.by_name("iso_parallel"), "reference", args.spp_reference, 1),
        (povray_cases.by_name("ramp_scatter"), "reference", args.spp_reference, 1),
    )
    for scene, estimator, spp, rate in cases:
        doc = json.loads(to_dcrender(scene, size, size, seed=1))
        doc["film"]["samples"] = spp
        doc["integrator"].update({"estimator": estimator, "step_rate": rate, "shadow_step_rate": rate,
                                  "jitter": "per_step", "light_samples": 1})
        label = f"{scene.name}_{estimator}"
        img, half, secs = rend.pair(label, doc)
        exact = reference.exact_image(scene, size, size)
        mask = reference.hit_mask(scene, size, size)
        err = img - exact
        if estimator == "decoupled":
            # Float32: the library's sums and ray geometry (see povray_compare).
            from .povray_compare import float32_geometry_budget, float32_sum_budget
            t_far = reference.exit_distance(scene, size, size)[..., None]
            tol = float32_sum_budget(exact, 2) + float32_geometry_budget(scene, exact, t_far)
            bad = int(np.count_nonzero(np.abs(err) > tol))
            noisy = int(np.count_nonzero(np.abs(half) > tol))
            tally.check(bad == 0 and noisy == 0,
                        f"{label}: one segment, every pixel equals the closed form: max abs error "
                        f"{np.abs(err).max():.2e}, seeds differ by {np.abs(half).max():.1e} (float32 budget "
                        f"{tol.max():.2e}: no noise beyond rounding)")
        else:
            sigma = np.sqrt(np.mean(half[mask] ** 2, axis=0))
            z = err[mask] / np.maximum(np.abs(half[mask]), 1e-30)
            # Pixel-wise: within 5 sigma (sigma from the RMS of the half-differences).
            bad = int(np.count_nonzero(np.abs(err[mask]) > NOISE_SIGMAS * sigma))
            # Image mean: the sum of errors against its own standard error.
            zmean = err[mask].sum(axis=0) / np.sqrt(np.sum(half[mask] ** 2, axis=0))
            tally.check(bad == 0 and np.all(np.abs(zmean) < 4.0),
                        f"{label}: unbiased against the closed form: RMS error "
                        f"{np.sqrt(np.mean(err[mask] ** 2)):.2e} vs noise {sigma.max():.2e}; image-mean error "
                        f"{', '.join(f'{v:+.2f}' for v in zmean)} standard errors (limit 4); "
                        f"{bad} pixels beyond 5 sigma")
            del z
        results.append({"name": label, "spp": spp, "max_abs_error": float(np.abs(err[mask]).max()),
                        "rms_error": float(np.sqrt(np.mean(err[mask] ** 2))),
                        "noise_rms": float(np.sqrt(np.mean(half[mask] ** 2))), "seconds": secs})
    return results


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="bias of decoupled marching against ground truth")
    ap.add_argument("--size", type=int, default=24)
    ap.add_argument("--spp", type=int, default=8, help="samples per pixel of the decoupled renders (x2 seeds)")
    ap.add_argument("--spp-reference", type=int, default=1024, help="samples per pixel of the reference (x2 seeds)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--cache", default="", help="folder caching renders by content (e.g. out/validation/cache)")
    ap.add_argument("--data", required=True, help="the DC_DATA folder (holds vdb/wdas_cloud_sixteenth.vdb)")
    ap.add_argument("--clouds", default="noise_cloud,wdas_cloud")
    ap.add_argument("--dcrender", default="build/bin/dcrender")
    ap.add_argument("--exr-to-npy", default="build/validation/exr_to_npy")
    ap.add_argument("--plugins", default="build/plugins")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--result")
    args = ap.parse_args(argv)

    tally = Tally("validation-bias")
    os.makedirs(args.out, exist_ok=True)
    summary = {"size": args.size, "clouds": [], "closed_forms": [],
               "generated": time.strftime("%Y-%m-%d %H:%M:%S")}
    try:
        render.require_file(args.dcrender, "dcrender")
        render.require_file(args.exr_to_npy, "exr_to_npy")
        vdb_file = os.path.join(args.data, "vdb", "wdas_cloud_sixteenth.vdb")
        if "wdas_cloud" in args.clouds and not os.path.exists(vdb_file):
            raise render.ToolMissing(f"the WDAS cloud '{vdb_file}' is missing (set DC_DATA to the data folder)")
        rend = Renderer(args, args.out)
        summary["closed_forms"] = run_closed_forms(args, rend, tally, args.out)
        scenes = cloud_scenes(args.data)
        for name in [c for c in args.clouds.split(",") if c]:
            if name not in scenes:
                raise KeyError(f"no cloud named '{name}' (clouds: {', '.join(scenes)})")
            summary["clouds"].append(run_cloud(name, scenes[name], args, rend, tally, args.out))
    except (render.ToolMissing, RuntimeError, ValueError, OSError, KeyError) as e:
        tally.error(str(e))
    with open(os.path.join(args.out, "bias.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(tally.summary())
    tally.write_result(args.result)
    return 0 if tally.failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

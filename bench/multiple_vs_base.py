#!/usr/bin/env python3
"""multiple_vs_base.py - all-order multiple scattering on the WDAS cloud,
rendered by dcrender as it is and by dcrender at the base commit (built by
bench/bench.mk from git), at equal error.

Both render the same cloud (albedo 0.9, g 0.6, one distant light, 128 x 96)
with every order of scattering each can: the base has no path roulette, so
it follows a hard 16 bounces (within 0.1% of all orders on this cloud); the
current renderer ends paths by Russian roulette (from bounce 8, cap 64), and
takes its 16 paths per pixel as 16, 4 or 2 camera samples of 1, 4 or 8 paths
split from each camera ray's record (indirect_samples): the fastest counts. Each
configuration is rendered twice with different seeds; its noise is the RMS
of the difference over sqrt(2) (one render's pixel standard deviation: no
reference image needed, as both estimate the same image), relative to the
image's mean. The CPU time (user + system of the render) to a relative
RMSE e follows as t (noise / e)^2, since the noise falls as 1/sqrt(time).

    multiple_vs_base.py --base-dcrender B --base-plugins DIR --dcrender C
                        --plugins DIR --data DATA --exr-to-npy X --out DIR

Then both render the cloud's single scattering alone (16 samples), for the
two libraries' absolute times in one run. Prints one line of figures
(ms_base_cpu_to_3pct, ms_dcrender_cpu_to_3pct, ms_speedup_vs_base,
ms_mean_ratio, ss_speedup_vs_base, ss_mean_ratio) and writes them to
OUT/base.csv.
"""
import argparse
import csv
import json
import os
import resource
import subprocess
import sys

import numpy as np

LEVEL = 0.03

SCENE = {
    "camera": {"type": "perspective", "position": [60.0, 40.0, 640.0],
               "look_at": [-10.0, 70.0, -45.0], "up": [0.0, 1.0, 0.0], "fov": 36},
    "film": {"width": 128, "height": 96, "samples": 16, "seed": 1, "pixel_center": True},
    "background": [0.06, 0.1, 0.2],
    "integrator": {"estimator": "decoupled", "step_rate": 1.0, "light_samples": 2,
                   "jitter": "per_step", "max_bounces": 16},
    "lights": [{"type": "distant", "direction": [-0.8, -0.45, -0.4],
                "color": [1.0, 0.95, 0.88], "irradiance": 4.0}],
    "volumes": [{"name": "wdas_cloud", "shader": "vdb",
                 "params": {"filename": "", "density_scale": 0.1,
                            "albedo": [0.9, 0.9, 0.9], "g": 0.6}}],
}

# What each renderer is given: the base its only way to all orders (16
# camera samples of one path each); the current one its path defaults and,
# as the fastest to the level counts, each of three splittings of 16 paths
# per pixel (indirect_samples: paths continued from each camera ray's record).
BASE = {"samples": 16, "integrator": {"max_bounces": 16}}
# Single scattering of the same cloud, for the absolute times of both
# libraries in one run (the equal-error regimes run only the current one).
SINGLE = {"samples": 16, "integrator": {"max_bounces": 0}}
CURRENT = [{"samples": 16 // k, "integrator": {"max_bounces": 64, "indirect_samples": k}}
           for k in (1, 4, 8)]
# Coarser data for deep vertices (vdb.so's levels, integrator.lod_bounce):
# opt-in, so reported beside the others and not counted in the figure
# (their bias against the same render at level 0 is in ms_lod_mean_ratio).
LOD = [{"samples": 2, "integrator": {"max_bounces": 64, "indirect_samples": 8, "lod_bounce": table},
        "volume": {"levels": 2}, "name": name}
       for name, table in (("level 1 from bounce 2", [0, 1]), ("level 1 from 2, 2 from 4", [0, 1, 1, 2]),
                           ("level 2 from bounce 2", [0, 2]))]


def write_scene(path, data_dir, config):
    scene = json.loads(json.dumps(SCENE))
    scene["volumes"][0]["params"]["filename"] = os.path.join(
        os.path.abspath(data_dir), "vdb", "wdas_cloud_sixteenth.vdb")
    scene["film"]["samples"] = config["samples"]
    scene["integrator"].update(config["integrator"])
    scene["volumes"][0]["params"].update(config.get("volume", {}))
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)


def render(dcrender, plugins, scene, exr, seed, exr_to_npy):
    """Render; return (image, CPU seconds of the child)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    cmd = [dcrender, scene, "-o", exr, "-t", "2", "--seed", str(seed), "-q",
           "--plugin-path", plugins]
    done = subprocess.run(cmd, stderr=subprocess.PIPE, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit("multiple_vs_base: %s failed (exit %d): %s" % (" ".join(cmd), done.returncode,
                                                              done.stderr.strip()))
    seconds = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    npy = exr[:-4] + ".npy"
    subprocess.run([exr_to_npy, exr, npy], check=True)
    return np.load(npy)[..., :3].astype(np.float64), seconds


def measure(name, config, dcrender, plugins, args):
    scene = os.path.join(args.out, "base_%s.json" % name)
    write_scene(scene, args.data, config)
    images, seconds = [], []
    for seed in (1, 2):
        img, sec = render(dcrender, plugins, scene, os.path.join(args.out, "base_%s_%d.exr" % (name, seed)),
                          seed, args.exr_to_npy)
        images.append(img)
        seconds.append(sec)
    a, b = images
    mean = 0.5 * (a.mean() + b.mean())
    noise = np.sqrt(np.mean((a - b) ** 2) / 2.0) / mean
    cpu = float(np.mean(seconds))
    return {"cpu_s": cpu, "mean": mean, "relative_noise": noise,
            "ms_to_3pct": 1000.0 * cpu * (noise / LEVEL) ** 2}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--base-dcrender", required=True)
    p.add_argument("--base-plugins", required=True)
    p.add_argument("--dcrender", required=True)
    p.add_argument("--plugins", required=True)
    p.add_argument("--data", required=True)
    p.add_argument("--exr-to-npy", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--no-lod", action="store_true", help="skip the levels-of-detail rows")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    base = measure("base", BASE, args.base_dcrender, args.base_plugins, args)
    rows = [("base (e244607), 16 x 1", base)]
    for config in CURRENT:
        k = config["integrator"]["indirect_samples"]
        rows.append(("dcrender, %d x %d" % (16 // k, k),
                     measure("dcrender_%d" % k, config, args.dcrender, args.plugins, args)))
    for name, m in rows:
        print("multiple scattering, %-22s %6.2f s CPU per render, mean %.5f, relative noise %.4f: "
              "%.0f ms CPU to %.0f%%" % (name, m["cpu_s"], m["mean"], m["relative_noise"], m["ms_to_3pct"],
                                        100 * LEVEL))
    cur = min((m for _, m in rows[1:]), key=lambda m: m["ms_to_3pct"])
    lod_rows = []
    if not args.no_lod:
        for i, config in enumerate(LOD):
            lod_rows.append((config["name"], measure("dcrender_lod_%d" % i, config, args.dcrender, args.plugins, args)))
        for name, m in lod_rows:
            print("multiple scattering, 2 x 8, %-25s %6.2f s CPU per render, mean %.5f (%+.2f%% against 2 x 8 at "
                  "level 0), relative noise %.4f: %.0f ms CPU to %.0f%%"
                  % (name, m["cpu_s"], m["mean"], 100 * (m["mean"] / rows[3][1]["mean"] - 1), m["relative_noise"],
                     m["ms_to_3pct"], 100 * LEVEL))
    speedup = base["ms_to_3pct"] / cur["ms_to_3pct"]
    ratio = cur["mean"] / base["mean"]
    single_base = measure("single_base", SINGLE, args.base_dcrender, args.base_plugins, args)
    single_cur = measure("single_dcrender", SINGLE, args.dcrender, args.plugins, args)
    for name, m in (("base (e244607)", single_base), ("dcrender", single_cur)):
        print("single scattering,   %-22s %6.2f s CPU per render, mean %.5f, relative noise %.4f: "
              "%.0f ms CPU to %.0f%%" % (name, m["cpu_s"], m["mean"], m["relative_noise"], m["ms_to_3pct"],
                                        100 * LEVEL))
    figures = {"ms_base_cpu_to_3pct": base["ms_to_3pct"], "ms_dcrender_cpu_to_3pct": cur["ms_to_3pct"],
               "ms_speedup_vs_base": speedup, "ms_mean_ratio": ratio,
               "ss_speedup_vs_base": single_base["ms_to_3pct"] / single_cur["ms_to_3pct"],
               "ss_mean_ratio": single_cur["mean"] / single_base["mean"]}
    if lod_rows:
        best = min(lod_rows, key=lambda r: r[1]["ms_to_3pct"])[1]
        figures["ms_lod_speedup_vs_base"] = base["ms_to_3pct"] / best["ms_to_3pct"]
        figures["ms_lod_mean_ratio"] = best["mean"] / rows[3][1]["mean"]
    with open(os.path.join(args.out, "base.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["metric", "value"])
        for k, v in figures.items():
            w.writerow([k, "%.6g" % v])
    # The two must estimate the same image, or the ratio of times means nothing.
    same = abs(ratio - 1.0) < 0.01 and abs(figures["ss_mean_ratio"] - 1.0) < 0.01
    note = "" if same else " (means differ by more than 1%: not the same estimand)"
    print("bench-base: " + " ".join("%s=%.3g" % kv for kv in figures.items()) + note)


if __name__ == "__main__":
    main()

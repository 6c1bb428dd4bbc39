"""The Python half of the benchmark's mitsuba section (section_mitsuba.c):
the WDAS cloud over the ground (hosts/mitsuba/mitsuba_scenes.py, scene 2)
rendered by the integrator ``decoupled`` and by Mitsuba's volpath on the
same medium, both in llvm_ad_rgb on --threads threads, at equal error.

For single scattering (max_depth 2) and all orders (max_depth -1): a long
volpath render is the reference (cached in --out, with its two halves,
whose difference measures the reference's own noise, which is taken off
every RMSE); each renderer renders at doubling sample counts, timed in CPU
seconds of this process (the JIT's threads and the library's included),
until its RMSE against the reference is below the lowest target. The CPU
time at which each reaches an RMSE target comes from its fit
RMSE^2 = k / CPU over the renders whose RMSE is within 4x of that target,
and the speed-up is volpath's time over ours.

The same is measured over the cloud's pixels alone (those whose camera ray
through the pixel centre the cloud attenuates by more than 10% and that
meets no surface behind it: their light is the volume's alone), to an
RMSE of 3e-3 in single scattering (those pixels are darker than the
ground) and 1e-2 with all orders (they are not, and deep orders are
noisy in both renderers): the
image's RMSE is mostly the ground's, whose estimator (Mitsuba's emitter
and BSDF samples) is the same in both renderers.

Prints key=value lines for section_mitsuba.c to read.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

import decoupled.mitsuba as dcm

TARGETS = (3e-2, 1e-2)
CLOUD_TARGETS = {"ss": 3e-3, "ms": 1e-2}


def render(mi: Any, scene: Any, spp: int, seed: int) -> tuple[npt.NDArray[np.float64], float]:
    """The image (RGB) and the CPU seconds of the render."""
    start = time.process_time()
    img = np.asarray(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)[..., :3]
    return img, time.process_time() - start


def reference(mi: Any, scene: Any, spp: int,
              path: Path) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The reference image and the variance of each pixel's noise, per
    channel (cached)."""
    if path.is_file():
        cached = np.load(path)
        return cached["image"], cached["noise"]
    halves = [render(mi, scene, spp // 2, seed)[0] for seed in (1000, 1001)]
    image = (halves[0] + halves[1]) / 2
    noise = (halves[0] - halves[1]) ** 2 / 4
    np.savez(path, image=image, noise=noise)
    return image, noise


def cloud_mask(mi: Any, scene: Any) -> npt.NDArray[np.bool_]:
    """The pixels whose camera ray through the pixel centre the volumes of
    the integrator decoupled of scene attenuate by more than 10% and that
    hits no surface: their radiance is the volumes' alone."""
    sensor = scene.sensors()[0]
    w, h = (int(x) for x in sensor.film().crop_size())
    y, x = np.mgrid[0:h, 0:w]
    pos = np.stack([(x.ravel() + 0.5) / w, (y.ravel() + 0.5) / h]).astype(np.float32)
    n = w * h
    half = np.full(n, 0.5, np.float32)
    ray, _ = sensor.sample_ray(mi.Float(np.zeros(n, np.float32)), mi.Float(half),
                               mi.Point2f(pos), mi.Point2f(np.stack([half, half])))
    org = np.ascontiguousarray(np.asarray(ray.o, dtype=np.float32).reshape(3, -1).T)
    d = np.asarray(ray.d, dtype=np.float32).reshape(3, -1).T
    d = np.ascontiguousarray(np.broadcast_to(d, (n, 3)))
    ctx = scene.integrator().renderer.ctx
    T = ctx.transmittance(org=org, dir=d, tmin=0.0, tmax=np.inf, time=0.0,
                          seed=np.arange(n, dtype=np.uint64))
    hit = np.asarray(scene.ray_intersect(ray).is_valid(), dtype=bool).reshape(-1)
    hit = np.broadcast_to(hit, (n,))
    mask: npt.NDArray[np.bool_] = ((T.mean(axis=1) < 0.9) & ~hit).reshape(h, w)
    return mask


def time_to(points: list[tuple[float, float]], target: float) -> float:
    """CPU seconds to RMSE target, from the fit RMSE^2 CPU = k over the
    points (cpu, rmse) within 4x of the target (all points if none)."""
    near = [(c, e) for c, e in points if target / 4 <= e <= target * 4 and e > 0] or \
        [(c, e) for c, e in points if e > 0]
    k = float(np.exp(np.mean([np.log(c * e * e) for c, e in near])))
    return k / (target * target)


def rmse(img: npt.NDArray[np.float64], ref: npt.NDArray[np.float64],
         noise: npt.NDArray[np.float64], where: npt.NDArray[np.bool_] | None = None) -> float:
    """The RMSE of img against ref over the pixels where (all: None), the
    reference's own noise taken off."""
    err = (img - ref) ** 2 - noise
    return float(np.sqrt(max(float(np.mean(err if where is None else err[where])), 1e-12)))


def sweep(mi: Any, scene: Any, ref: npt.NDArray[np.float64], noise: npt.NDArray[np.float64],
          cloud: npt.NDArray[np.bool_], cloud_target: float, first: int, limit: int,
          name: str) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """(cpu, rmse) of the image and of its cloud's pixels at doubling
    sample counts until both are below their lowest targets."""
    render(mi, scene, first, 7)  # warm: kernels compiled, buffers grown
    image, clouds = [], []
    spp = first
    while spp <= limit:
        img, cpu = render(mi, scene, spp, 11 + spp)
        e, ec = rmse(img, ref, noise), rmse(img, ref, noise, cloud)
        image.append((cpu, e))
        clouds.append((cpu, ec))
        print(f"# {name}: {spp} spp, {cpu:.2f} s CPU, RMSE {e:.5f}, over the cloud {ec:.5f}",
              flush=True)
        if e < min(TARGETS) / 1.5 and ec < cloud_target / 1.5:
            break
        spp *= 2
    return image, clouds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, required=True, help="the shared data folder")
    ap.add_argument("--out", type=Path, required=True, help="folder for the cached references")
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--height", type=int, default=48)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--reference-spp", type=int, default=4096)
    ap.add_argument("--quick", action="store_true", help="a fast pass (a short reference)")
    args = ap.parse_args()
    dcm.use_llvm19()
    import mitsuba as _mi  # type: ignore[import-not-found, import-untyped, unused-ignore]
    import drjit as _dr  # type: ignore[import-not-found, import-untyped, unused-ignore]
    mi: Any = _mi
    dr: Any = _dr
    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(args.threads)
    dcm.register()
    import mitsuba_scenes as scenes

    ref_spp = 256 if args.quick else args.reference_spp
    s = scenes.cloud(args.width, args.height, data=args.data)
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"width={args.width}")
    print(f"height={args.height}")
    cloud = cloud_mask(mi, s.ours(max_depth=2, threads=args.threads))
    print(f"cloud_pixels={int(cloud.sum())}")
    for label, depth in (("ss", 2), ("ms", -1)):
        cache = args.out / f"mitsuba_ref3_{label}_{args.width}x{args.height}_{ref_spp}.npz"
        ref, noise = reference(mi, s.volpath(max_depth=depth), ref_spp, cache)
        print(f"{label}_reference_mean={ref.mean():.6f}")
        print(f"{label}_reference_noise_rmse={np.sqrt(noise.mean()):.6f}")
        ours, ours_cloud = sweep(mi, s.ours(max_depth=depth, threads=args.threads), ref, noise,
                                 cloud, CLOUD_TARGETS[label], 2, 64 if args.quick else 1024, f"{label} decoupled")
        theirs, theirs_cloud = sweep(mi, s.volpath(max_depth=depth), ref, noise, cloud,
                                     CLOUD_TARGETS[label], 4, 256 if args.quick else 8192, f"{label} volpath")
        for target, a_pts, b_pts, what in [(t, ours, theirs, "") for t in TARGETS] + \
                [(CLOUD_TARGETS[label], ours_cloud, theirs_cloud, "cloud_")]:
            a, b = time_to(a_pts, target), time_to(b_pts, target)
            tag = f"{what}{target:.0e}".replace("-0", "-")
            print(f"{label}_ours_cpu_{tag}={a:.4f}")
            print(f"{label}_volpath_cpu_{tag}={b:.4f}")
            print(f"{label}_speedup_{tag}={b / a:.4f}")


if __name__ == "__main__":
    main()

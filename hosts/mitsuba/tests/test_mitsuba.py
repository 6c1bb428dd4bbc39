"""The Mitsuba 3 integrator against Mitsuba's own volume path tracer on
the same media (hosts/mitsuba/mitsuba_scenes.py), region by region, with
z-tests of the difference of the means over their combined standard
error; the homogeneous box against its closed form; spectral and scalar
variants refused. Renders are small (32x24); llvm_ad_rgb on the
machine's threads."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

import mitsuba as _mi  # type: ignore[import-not-found, import-untyped, unused-ignore]

mi: Any = _mi  # (its stubs type the variant's arrays, which vary)

mi.set_variant("llvm_ad_rgb")

import decoupled.mitsuba as dcm  # noqa: E402  (after the variant)
import mitsuba_scenes as scenes  # noqa: E402

dcm.register()

#: The largest |z| a region may have: with a few dozen regions per suite,
#: a correct renderer passes with probability above 0.999.
Z_MAX = 4.0
REGIONS = (3, 4)  # rows, columns of 8x8 pixels in a 32x24 image


def renders(scene: Any, spp: int, k: int) -> npt.NDArray[np.float64]:
    """k independent renders (seeds 0..k-1) as a (k, H, W) array of the
    channel mean."""
    out = []
    for seed in range(k):
        img = np.asarray(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)
        out.append(img[..., :3].mean(axis=-1))
    return np.stack(out)


def region_stats(imgs: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64],
                                                         npt.NDArray[np.float64]]:
    """Per-region means of k renders and their standard errors from the
    pixels' variance across the renders (k - 1 degrees of freedom per
    pixel, pooled over the region's pixels)."""
    k, h, w = imgs.shape
    r, c = REGIONS
    mean_px = imgs.mean(axis=0)
    var_px = imgs.var(axis=0, ddof=1) / k
    means = mean_px.reshape(r, h // r, c, w // c).mean(axis=(1, 3))
    npx = (h // r) * (w // c)
    se = np.sqrt(var_px.reshape(r, h // r, c, w // c).sum(axis=(1, 3))) / npx
    return means, se


def compare(name: str, ours: npt.NDArray[np.float64],
            ref: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The z-score of every region (printed), ours against volpath's."""
    m1, s1 = region_stats(ours)
    m2, s2 = region_stats(ref)
    z: npt.NDArray[np.float64] = (m1 - m2) / np.sqrt(s1 ** 2 + s2 ** 2 + 1e-30)
    print(f"\n{name}: region means (ours | volpath) and z-scores")
    for i in range(z.shape[0]):
        print("  " + "  ".join(f"{a:8.5f}|{b:8.5f} z={zz:+5.2f}"
                               for a, b, zz in zip(m1[i], m2[i], z[i])))
    print(f"  max |z| = {np.abs(z).max():.2f}, mean z^2 = {np.mean(z ** 2):.2f}, "
          f"relative difference of the image means "
          f"{(m1.mean() - m2.mean()) / m2.mean():+.4f}")
    return z


def test_box_single_scattering() -> None:
    s = scenes.box()
    z = compare("box, single scattering (max_depth 2)",
                renders(s.ours(max_depth=2, light_samples=2), 16, 4),
                renders(s.volpath(max_depth=2), 64, 4))
    assert np.abs(z).max() < Z_MAX


def test_box_all_orders() -> None:
    s = scenes.box()
    z = compare("box, all orders",
                renders(s.ours(max_depth=-1, light_samples=2), 16, 4),
                renders(s.volpath(max_depth=-1), 64, 4))
    assert np.abs(z).max() < Z_MAX


def test_cloud_single_scattering() -> None:
    s = scenes.cloud()
    z = compare("WDAS cloud over the ground, single scattering",
                renders(s.ours(max_depth=2, light_samples=2, shadow_step_rate=1.0), 16, 4),
                renders(s.volpath(max_depth=2), 64, 4))
    assert np.abs(z).max() < Z_MAX


def test_cloud_all_orders() -> None:
    s = scenes.cloud()
    z = compare("WDAS cloud over the ground, all orders",
                renders(s.ours(max_depth=-1, light_samples=2), 16, 4),
                renders(s.volpath(max_depth=-1), 64, 4))
    assert np.abs(z).max() < Z_MAX


def test_room_all_orders() -> None:
    s = scenes.room()
    z = compare("noise cloud in a room corner, all orders",
                renders(s.ours(max_depth=-1, light_samples=2), 16, 4),
                renders(s.volpath(max_depth=-1), 64, 4))
    assert np.abs(z).max() < Z_MAX


def test_box_closed_form() -> None:
    """An absorbing box seen from above by an orthographic camera: over a
    diffuse plane under a sun straight above, the plane's radiance is
    rho / pi E exp(-2 sigma_a h) through the box (the camera ray and the
    shadow ray cross its height h) and rho / pi E beside it; over a
    rectangle emitter of radiance Le (the scene's only emitter), Le
    exp(-sigma_a h) through it and Le beside it. Exact for the decoupled
    estimator in a homogeneous medium: no noise."""
    T = mi.ScalarTransform4f
    sigma_a, h, rho, E, Le = 0.7, 1.0, 0.5, 2.0, 3.0
    vol = dcm.Volume("homogeneous", {"sigma_s": [0.0] * 3, "sigma_a": [sigma_a] * 3,
                                     "lower": [-1.0, 1.0, -1.0], "upper": [1.0, 1.0 + h, 1.0]})
    ground = T().rotate([1, 0, 0], -90).scale(3.0)
    sensor = {"type": "orthographic",
              "to_world": T().look_at(origin=[0, 5, 0], target=[0, 0, 0], up=[0, 0, -1])
              @ T().scale([2.0, 2.0, 1.0]),
              "film": {"type": "hdrfilm", "width": 32, "height": 32, "rfilter": {"type": "box"}}}
    lit = {"type": "scene", "sensor": sensor,
           "plane": {"type": "rectangle", "to_world": ground,
                     "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": rho}}},
           "sun": {"type": "directional", "direction": [0, -1, 0],
                   "irradiance": {"type": "rgb", "value": E}},
           "integrator": dcm.integrator([vol], max_depth=2)}
    glow = {"type": "scene", "sensor": sensor,
            "glow": {"type": "rectangle", "to_world": ground,
                     "emitter": {"type": "area", "radiance": {"type": "rgb", "value": Le}}},
            "integrator": dcm.integrator([vol], max_depth=2)}
    c = (np.arange(32) + 0.5) / 32 * 4 - 2  # pixel centres, -2 to 2 on both axes
    x, z = np.meshgrid(c, c)
    inside = (np.abs(x) < 0.9) & (np.abs(z) < 0.9)
    beside = (np.abs(x) > 1.1) | (np.abs(z) > 1.1)
    print()
    for name, scene, through, clear in (
            ("plane under the sun", lit, rho / np.pi * E * np.exp(-2 * sigma_a * h),
             rho / np.pi * E),
            ("emitter", glow, Le * np.exp(-sigma_a * h), Le)):
        img = np.asarray(mi.render(mi.load_dict(scene), spp=4),
                         dtype=np.float64)[..., :3].mean(axis=-1)
        for where, exact, what in ((inside, through, "through the box"),
                                   (beside, clear, "beside it")):
            got = img[where]
            print(f"  {name}, {what}: {got.mean():.6f} (min {got.min():.6f}, max "
                  f"{got.max():.6f}), closed form {exact:.6f}")
            assert np.allclose(got, exact, rtol=2e-4), f"{name}, {what}"


@pytest.mark.parametrize("variant", ["scalar_spectral", "llvm_ad_spectral", "llvm_ad_mono",
                                     "scalar_rgb"])
def test_variants_refused(variant: str) -> None:
    """Spectral, monochrome and scalar variants are refused with a message
    that says why and names the variant to use."""
    with pytest.raises(dcm.UnsupportedError) as e:
        dcm.check_variant(variant)
    message = str(e.value)
    print(f"\n  {variant}: {message}")
    assert variant in message and "llvm_ad_rgb" in message
    if "spectral" in variant:
        assert "wavelengths" in message


def test_spectral_scene_refused() -> None:
    """Registering in a spectral variant fails with the message; the RGB
    variant goes on working."""
    mi.set_variant("llvm_ad_spectral")
    try:
        with pytest.raises(dcm.UnsupportedError, match="no wavelengths yet"):
            dcm.register()
    finally:
        mi.set_variant("llvm_ad_rgb")


def test_unsupported_emitter_refused() -> None:
    """A mesh emitter is not one of the library's lights: refused with a
    message naming it."""
    scene = mi.load_dict({"type": "scene",
                          "blob": {"type": "cube", "emitter": {"type": "area"}},
                          "sensor": {"type": "perspective",
                                     "film": {"type": "hdrfilm", "width": 4, "height": 4}},
                          "integrator": dcm.integrator([])})
    with pytest.raises(Exception) as e:
        mi.render(scene, spp=1)
    cause: BaseException | None = e.value  # Mitsuba's render wraps it
    while cause is not None and not isinstance(cause, dcm.UnsupportedError):
        cause = cause.__cause__
    assert cause is not None and "blob" in str(cause), str(e.value)
    print(f"\n  {cause}")

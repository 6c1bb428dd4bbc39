"""The host's batched occlusion from Python (Context.estimate's
``occluded``, cffi's extern "Python" dc_occluded_batch_fn), the
continuation outputs (``continuation=True``) and decoupled.bake's shader
sampler."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

import decoupled as dc
from decoupled.bake import ShaderSampler, lattice


def fog() -> tuple[dc.Context, dc.LightSet, npt.NDArray[np.void]]:
    ctx = dc.Context(threads=2)
    ctx.volume("homogeneous", sigma_s=(0.6, 0.6, 0.6), sigma_a=(0.1, 0.1, 0.1), g=0.3,
               lower=(-1, -1, -1), upper=(1, 1, 1))
    ctx.commit()
    lights = ctx.lights([dc.PointLight((0.0, 3.0, 0.0), color=(5.0, 5.0, 5.0)),
                         dc.SphereLight((2.0, 2.0, 0.0), radius=0.5, color=(2.0, 2.0, 2.0))])
    n = 1000
    rng = np.random.default_rng(3)
    rays = dc.make_rays(np.tile([0.0, 0.0, -4.0], (n, 1)), rng.normal([0, 0, 1], 0.15, (n, 3)),
                        seed_base=11)
    return ctx, lights, rays


def test_clear_occlusion_is_bit_for_bit_the_plain_estimate() -> None:
    ctx, lights, rays = fog()
    with ctx:
        opt = dc.EstimateOptions(lights=lights, light_samples=3)
        plain = ctx.estimate(rays, opt)
        calls: list[int] = []

        def clear(o: npt.NDArray[np.float32], d: npt.NDArray[np.float32],
                  dist: npt.NDArray[np.float32], t: npt.NDArray[np.float32]) -> npt.ArrayLike:
            assert o.shape == d.shape == (dist.size, 3) and t.shape == dist.shape
            assert np.allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-5)
            calls.append(dist.size)
            return np.zeros(dist.size, dtype=bool)

        deferred = ctx.estimate(rays, opt, occluded=clear)
        assert deferred.radiance.tobytes() == plain.radiance.tobytes()
        assert deferred.transmittance.tobytes() == plain.transmittance.tobytes()
        # One call per chunk of 64 rays, every light sample of the chunk in it.
        assert len(calls) == (rays.size + 63) // 64
        assert sum(calls) >= rays.size


def test_blocked_occlusion_leaves_no_light() -> None:
    ctx, lights, rays = fog()
    with ctx:
        res = ctx.estimate(rays, dc.EstimateOptions(lights=lights),
                           occluded=lambda o, d, dist, t: np.ones(dist.size, dtype=np.uint8))
        assert np.all(res.radiance == 0.0)
        # Half-blocked: between none and all of the light.
        half = ctx.estimate(rays, dc.EstimateOptions(lights=lights),
                            occluded=lambda o, d, dist, t: o[:, 0] > 0.0)
        full = ctx.estimate(rays, dc.EstimateOptions(lights=lights))
        assert 0.0 < half.radiance.sum() < full.radiance.sum()


def test_occlusion_exception_is_raised() -> None:
    ctx, lights, rays = fog()
    with ctx:
        def broken(o: npt.NDArray[np.float32], d: npt.NDArray[np.float32],
                   dist: npt.NDArray[np.float32], t: npt.NDArray[np.float32]) -> npt.ArrayLike:
            raise KeyError("the host's scene is gone")

        with pytest.raises(KeyError, match="scene is gone"):
            ctx.estimate(rays, dc.EstimateOptions(lights=lights), occluded=broken)
        with pytest.raises(ValueError, match="answered"):
            ctx.estimate(rays, dc.EstimateOptions(lights=lights),
                         occluded=lambda o, d, dist, t: np.zeros(1, dtype=bool))


def test_continuations() -> None:
    ctx, lights, rays = fog()
    with ctx:
        opt = dc.EstimateOptions(lights=lights)
        res = ctx.estimate(rays, opt, continuation=True)
        plain = ctx.estimate(rays, opt)
        assert res.radiance.tobytes() == plain.radiance.tobytes()
        assert res.next_scattered is not None and res.next_dir is not None
        assert res.next_weight is not None and res.next_seed is not None
        assert res.next_org is not None
        went = res.next_scattered == 1
        assert 0.3 < went.mean() <= 1.0
        assert np.allclose(np.linalg.norm(res.next_dir[went], axis=1), 1.0, atol=1e-5)
        assert np.all(np.abs(res.next_org[went]) <= 1.0 + 1e-4)  # inside the fog box
        assert np.all(res.next_weight[went] > 0.0)
        assert np.unique(res.next_seed[went]).size == went.sum()
        # The same bits again: continuations come from the rays' seeds.
        again = ctx.estimate(rays, opt, continuation=True, threads=1)
        assert again.next_dir is not None
        assert again.next_dir.tobytes() == res.next_dir.tobytes()


def test_shader_sampler() -> None:
    with ShaderSampler("homogeneous", sigma_s=(0.5, 0.25, 0.125), sigma_a=(0.1, 0.1, 0.1),
                       g=0.4, lower=(0, 0, 0), upper=(1, 2, 3)) as s:
        lo, hi = s.bounds()
        assert lo.tolist() == [0, 0, 0] and hi.tolist() == [1, 2, 3]
        pts = lattice(lo, hi, (2, 3, 4))
        assert pts.shape == (4, 3, 2, 3)
        assert np.allclose(pts[0, 0, 0], [0.25, 1 / 3, 0.375])
        c = s.sample(pts.reshape(-1, 3))
        assert np.allclose(c.sigma_s, [0.5, 0.25, 0.125]) and np.allclose(c.g, 0.4)
        assert np.allclose(c.sigma_a, 0.1) and np.all(c.emission == 0.0)
    with pytest.raises(dc.Error, match="no parameter 'densty'"):
        ShaderSampler("homogeneous", densty=1.0)

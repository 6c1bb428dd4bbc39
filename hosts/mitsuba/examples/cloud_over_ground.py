"""The WDAS cloud over a diffuse ground, lit by a sun and a sphere light:
a Mitsuba 3 scene whose cloud is a decoupled volume (the vdb plugin),
rendered by the integrator ``decoupled`` in llvm_ad_rgb, written as EXR
and PNG. With --compare, Mitsuba's own volpath renders the same scene
with the cloud as a Mitsuba medium (gridvolumes sampled from the shader)
and the difference is written too.

From a fresh clone (docs/HOSTS.md, "Mitsuba 3")::

    make deps && make -j2 && make python
    PYTHONPATH=python:hosts/mitsuba DC_DATA=../shared/data \\
        build/venv/bin/python hosts/mitsuba/examples/cloud_over_ground.py -o out/cloud
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

import decoupled.mitsuba as dcm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--out", default="cloud_over_ground",
                    help="output prefix: PREFIX.exr and PREFIX.png (default %(default)s)")
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--height", type=int, default=240)
    ap.add_argument("--spp", type=int, default=16, help="samples per pixel (default 16)")
    ap.add_argument("--max-depth", type=int, default=-1,
                    help="Mitsuba's max_depth: -1 all orders (default), 2 single scattering")
    ap.add_argument("--data", type=Path, default=None,
                    help="the shared data folder (default $DC_DATA, else ../shared/data)")
    ap.add_argument("--compare", action="store_true",
                    help="also render Mitsuba's volpath: PREFIX_volpath.* and PREFIX_diff.png")
    ap.add_argument("--volpath-spp", type=int, default=256)
    args = ap.parse_args()

    dcm.use_llvm19()
    import mitsuba as _mi  # type: ignore[import-not-found, import-untyped, unused-ignore]
    mi: Any = _mi
    mi.set_variant("llvm_ad_rgb")
    dcm.register()
    import mitsuba_scenes as scenes  # (hosts/mitsuba on PYTHONPATH)

    scene = scenes.cloud(args.width, args.height, data=args.data)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    ours = np.asarray(mi.render(scene.ours(max_depth=args.max_depth), spp=args.spp))
    print(f"decoupled: {args.width}x{args.height}, {args.spp} spp, "
          f"{time.perf_counter() - start:.1f} s")
    mi.util.write_bitmap(f"{out}.exr", ours)
    mi.util.write_bitmap(f"{out}.png", ours)
    print(f"wrote {out}.exr and {out}.png")
    if args.compare:
        start = time.perf_counter()
        ref = np.asarray(mi.render(scene.volpath(max_depth=args.max_depth),
                                   spp=args.volpath_spp))
        print(f"volpath: {args.volpath_spp} spp, {time.perf_counter() - start:.1f} s")
        mi.util.write_bitmap(f"{out}_volpath.exr", ref)
        mi.util.write_bitmap(f"{out}_volpath.png", ref)
        diff = ours[..., :3] - ref[..., :3]
        # Signed difference x4 around grey: brighter where ours is brighter.
        vis = np.clip(0.5 + 4.0 * diff.mean(axis=-1, keepdims=True), 0.0, 1.0)
        mi.util.write_bitmap(f"{out}_diff.png", np.repeat(vis, 3, axis=-1).astype(np.float32),
                             write_async=False)
        rmse = float(np.sqrt(np.mean(diff ** 2)))
        print(f"mean ours {ours[..., :3].mean():.5f}, volpath {ref[..., :3].mean():.5f}, "
              f"RMSE {rmse:.5f}; wrote {out}_volpath.exr, {out}_volpath.png, {out}_diff.png")


if __name__ == "__main__":
    main()

"""The scenes of the Mitsuba integration's tests, example and bench
(docs/HOSTS.md, "Mitsuba 3"): each as a Mitsuba scene dict without its
media, the decoupled volumes that fill it, and the same scene for
Mitsuba's own volpath, whose media are those volumes as Mitsuba media
(decoupled.mitsuba.reference_media: a homogeneous medium, or gridvolumes
sampled from the shader at the voxel centres, same albedo and HG g).

1. ``box``: a homogeneous box of medium over a diffuse plane under a point
   light and a rectangle area light.
2. ``cloud``: the WDAS cloud (shared data, through the vdb plugin) over a
   diffuse ground, lit by a sun and a sphere area light.
3. ``room``: a noise cloud in a room corner (two walls and a floor), so
   that light bounces between the cloud and the walls.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mitsuba as _mi  # type: ignore[import-not-found, import-untyped, unused-ignore]

import decoupled.mitsuba as dcm

mi: Any = _mi  # (its stubs type the variant's arrays, which vary)


@dataclass
class TestScene:
    """A scene dict without media or integrator, its decoupled volumes,
    and the Mitsuba shapes holding the same media for volpath."""

    name: str
    base: dict[str, Any]
    volumes: list[dcm.Volume]
    media: dict[str, Any]

    def ours(self, **settings: Any) -> Any:
        """The scene with the integrator decoupled (mitsuba.load_dict)."""
        d = dict(self.base)
        d["integrator"] = dcm.integrator(self.volumes, **settings)
        return mi.load_dict(d)

    def volpath(self, max_depth: int = -1, rr_depth: int = 5) -> Any:
        """The scene with its media, for Mitsuba's volpath."""
        d = dict(self.base)
        d.update(self.media)
        d["integrator"] = {"type": "volpath", "max_depth": max_depth, "rr_depth": rr_depth}
        return mi.load_dict(d)


def _sensor(origin: list[float], target: list[float], fov: float, width: int,
            height: int) -> dict[str, Any]:
    T = mi.ScalarTransform4f
    return {"type": "perspective", "fov": fov,
            "to_world": T().look_at(origin=origin, target=target, up=[0, 1, 0]),
            "film": {"type": "hdrfilm", "width": width, "height": height,
                     "rfilter": {"type": "box"}}}


def _diffuse(value: float | list[float]) -> dict[str, Any]:
    return {"type": "diffuse", "reflectance": {"type": "rgb", "value": value}}


def box(width: int = 32, height: int = 24) -> TestScene:
    """Scene 1: a homogeneous box over a plane, a point and an area light."""
    T = mi.ScalarTransform4f
    vol = dcm.Volume("homogeneous", {"sigma_s": [0.6, 0.6, 0.6], "sigma_a": [0.1, 0.1, 0.1],
                                     "g": 0.3, "lower": [-1.0, 0.2, -1.0],
                                     "upper": [1.0, 1.4, 1.0]}, name="box")
    base = {"type": "scene",
            "sensor": _sensor([0, 2.5, 5], [0, 0.5, 0], 40, width, height),
            "plane": {"type": "rectangle", "to_world": T().rotate([1, 0, 0], -90).scale(4),
                      "bsdf": _diffuse(0.5)},
            "lamp": {"type": "point", "position": [0.5, 4.0, 0.5],
                     "intensity": {"type": "rgb", "value": 20.0}},
            "panel": {"type": "rectangle",
                      "to_world": T().translate([-2.0, 3.0, 0.0]).rotate([1, 0, 0], 90)
                      .scale(0.5),
                      "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 10.0}}}}
    return TestScene("box", base, [vol], {"box_medium": dcm.reference_media(vol)})


def data_dir() -> Path:
    """The shared data folder ($DC_DATA, else ../shared/data beside the
    checkout)."""
    env = os.environ.get("DC_DATA") or os.environ.get("DECOUPLED_TEST_DATA")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2].parent / "shared" / "data"


CLOUD_VDB = "vdb/wdas_cloud_sixteenth.vdb"


def cloud(width: int = 32, height: int = 24, resolution: int = 154,
          data: Path | None = None) -> TestScene:
    """Scene 2: the WDAS cloud over a diffuse ground, a sun and a sphere
    light (``resolution``: voxels along the longest side of volpath's
    grid)."""
    T = mi.ScalarTransform4f
    path = (data if data is not None else data_dir()) / CLOUD_VDB
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: the WDAS cloud is in the shared data "
                                "(set DC_DATA to its folder)")
    vol = dcm.Volume("vdb", {"filename": str(path), "density_scale": 0.05,
                             "albedo": [0.95, 0.95, 0.95], "g": 0.5}, name="wdas_cloud")
    base = {"type": "scene",
            "sensor": _sensor([150, 20, 420], [-5, 15, 0], 45, width, height),
            "ground": {"type": "rectangle",
                       "to_world": T().translate([0, -25, 0]).rotate([1, 0, 0], -90).scale(600),
                       "bsdf": _diffuse([0.45, 0.42, 0.38])},
            "sun": {"type": "directional", "direction": [-0.5, -0.8, -0.35],
                    "irradiance": {"type": "rgb", "value": [3.0, 2.85, 2.6]}},
            "lamp": {"type": "sphere", "center": [60.0, 150.0, 250.0], "radius": 20.0,
                     "emitter": {"type": "area",
                                 "radiance": {"type": "rgb", "value": [30.0, 40.0, 60.0]}}}}
    return TestScene("cloud", base, [vol],
                     {"cloud_medium": dcm.reference_media(vol, resolution=resolution)})


def room(width: int = 32, height: int = 24, resolution: int = 48) -> TestScene:
    """Scene 3: a noise cloud in a room corner (two walls, a floor), a
    point light and an area light."""
    T = mi.ScalarTransform4f
    vol = dcm.Volume("noise", {"density": 5.0, "octaves": 3, "coverage": 0.35, "radius": 1.0,
                               "albedo": [0.9, 0.9, 0.9], "g": 0.2, "seed": 3},
                     transform=[0.8, 0, 0, -0.9, 0, 0.8, 0, 1.0, 0, 0, 0.8, -0.9, 0, 0, 0, 1],
                     name="noise_cloud")
    wall = _diffuse([0.7, 0.6, 0.5])
    base = {"type": "scene",
            "sensor": _sensor([2.6, 1.6, 2.6], [-1.0, 0.8, -1.0], 50, width, height),
            "floor": {"type": "rectangle",
                      "to_world": T().translate([0, 0, 0]).rotate([1, 0, 0], -90).scale(2.0),
                      "bsdf": _diffuse(0.6)},
            "back": {"type": "rectangle",
                     "to_world": T().translate([0, 2.0, -2.0]).scale(2.0), "bsdf": wall},
            "left": {"type": "rectangle",
                     "to_world": T().translate([-2.0, 2.0, 0]).rotate([0, 1, 0], 90).scale(2.0),
                     "bsdf": wall},
            "lamp": {"type": "point", "position": [0.8, 3.0, 0.6],
                     "intensity": {"type": "rgb", "value": 6.0}},
            "panel": {"type": "rectangle",
                      "to_world": T().translate([1.2, 1.2, -1.99]).scale(0.3),
                      "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 12.0}}}}
    return TestScene("room", base, [vol],
                     {"room_medium": dcm.reference_media(vol, resolution=resolution)})

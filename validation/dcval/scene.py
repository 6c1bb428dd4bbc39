"""One description of a validation scene, written out both as a POV-Ray 3.7
scene and as a dcrender JSON scene, so that the two can never drift apart.

Everything here is in physical units, as the library sees them:
coefficients per world unit, emission as radiance added per unit length, a
normalised Henyey-Greenstein phase function, parallel lights by their
irradiance E and point lights by their intensity I (radiance = I / r^2).
The POV-Ray writer converts (see the POV-Ray media notes in docs/VALIDATION.md):

* POV's isotropic and HG phase factors have no 1/(4 pi), so a parallel
  light of colour C gives the in-scattering of E = 4 pi C: C = E / (4 pi).
* A POV point light has no 1/r^2 fall-off unless faded; with
  ``fade_power 2 fade_distance D0`` its colour c gives 2 c / (1 + (r/D0)^2),
  so c = (I / 4 pi) / (2 D0^2) gives I / (4 pi (r^2 + D0^2)).
* Sampling is POV's method 2 with jitter 0 and ``samples N,N`` (no adaptive
  random samples), which is deterministic and has a known discretisation
  (emulated in reference.py).

Geometry conventions shared by both writers: the camera looks along +z with
+y up and +x to the right of the image (POV's left-handed frame; dcrender's
camera gets ``"handedness": "left"``). Pixel (i, j) is sampled once at its
centre by POV-Ray (-A, no anti-aliasing) and by dcrender (``pixel_center``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

RGB = Tuple[float, float, float]
Vec = Tuple[float, float, float]

# Fade distance of the POV point-light trick; 1/(r^2 + D0^2) differs from
# 1/r^2 by at most D0^2 / r^2 = 1e-6 relative at r >= 1.
POV_FADE_DISTANCE = 1e-3


def rgb(v) -> RGB:
    """A colour from one number (grey) or three."""
    if isinstance(v, (int, float)):
        return (float(v), float(v), float(v))
    r = tuple(float(x) for x in v)
    if len(r) != 3:
        raise ValueError(f"a colour needs 1 or 3 numbers, got {v!r}")
    return r  # type: ignore[return-value]


@dataclass(frozen=True)
class LinearDensity:
    """rho = offset + slope * s along z, s = (z - lower_z) / (upper_z - lower_z)
    over the medium's box: POV's ``gradient z`` with a two-entry colour map,
    and the ramp shader (axis 2)."""

    offset: float
    slope: float

    def at(self, s):
        return self.offset + self.slope * s


@dataclass(frozen=True)
class Medium:
    sigma_s: RGB = (0.0, 0.0, 0.0)
    sigma_a: RGB = (0.0, 0.0, 0.0)
    emission: RGB = (0.0, 0.0, 0.0)
    g: float = 0.0
    density: Optional[LinearDensity] = None  # None: constant density 1


@dataclass(frozen=True)
class Box:
    lower: Vec
    upper: Vec
    medium: Medium


@dataclass(frozen=True)
class ParallelLight:
    direction: Vec   # unit direction the light travels
    irradiance: RGB  # E, normal to the direction


@dataclass(frozen=True)
class PointLight:
    position: Vec
    intensity: RGB   # I: radiance I / r^2 at distance r


@dataclass(frozen=True)
class Camera:
    kind: str                      # "orthographic" or "perspective"
    position: Vec = (0.0, 0.0, -5.0)
    view_width: float = 4.0        # orthographic: the view in world units
    view_height: float = 4.0
    fov_degrees: float = 0.0       # perspective: full vertical field of view


@dataclass(frozen=True)
class PovSettings:
    """POV-Ray media sampling: method 2, jitter 0, intervals M, samples N,N."""

    intervals: int = 100
    samples: int = 10


@dataclass(frozen=True)
class OurSettings:
    """dcrender's integrator for the comparison."""

    spp: int = 4
    light_samples: int = 64
    step_rate: float = 1.0
    jitter: str = "midpoint"


@dataclass(frozen=True)
class Scene:
    name: str
    title: str
    camera: Camera
    background: RGB
    boxes: Tuple[Box, ...]
    lights: Tuple[object, ...] = ()
    pov: PovSettings = PovSettings()
    ours: OurSettings = OurSettings()
    closed_form: str = ""  # the formula the reference integrates, for the report


def normalize(v: Vec) -> Vec:
    n = math.sqrt(sum(x * x for x in v))
    return (v[0] / n, v[1] / n, v[2] / n)


# ---- POV-Ray ---------------------------------------------------------------

def _pov_vec(v) -> str:
    return "<" + ", ".join(repr(float(x)) for x in v) + ">"


def _pov_media(m: Medium, box: Box, pov: PovSettings) -> str:
    parts = [f"method 2 jitter 0 intervals {pov.intervals} samples {pov.samples},{pov.samples}"]
    if any(m.sigma_a):
        parts.append(f"absorption rgb {_pov_vec(m.sigma_a)}")
    if any(m.emission):
        parts.append(f"emission rgb {_pov_vec(m.emission)}")
    if any(m.sigma_s):
        if m.g == 0.0:
            parts.append(f"scattering {{ 1, rgb {_pov_vec(m.sigma_s)} }}")
        else:
            parts.append(f"scattering {{ 5, rgb {_pov_vec(m.sigma_s)} eccentricity {m.g!r} }}")
    if m.density is not None:
        d = m.density
        z0, z1 = box.lower[2], box.upper[2]
        # gradient z runs 0..1 over z in [0, 1); scale and move it onto the box.
        parts.append(
            "density { gradient z color_map { "
            f"[0 rgb {d.offset!r}] [1 rgb {d.offset + d.slope!r}] }} "
            f"scale <1, 1, {z1 - z0!r}> translate <0, 0, {z0!r}> }}")
    return "media { " + " ".join(parts) + " }"


def to_pov(scene: Scene, width: int, height: int) -> str:
    """The scene as a POV-Ray 3.7 file (render with -A +FN16 File_Gamma=1.0)."""
    cam = scene.camera
    out = [
        f"// {scene.name}: {scene.title}",
        "// Generated by validation/dcval/scene.py; the dcrender scene is generated from",
        "// the same description.",
        "#version 3.7;",
        "global_settings { assumed_gamma 1.0 max_trace_level 10 adc_bailout 0 }",
    ]
    if cam.kind == "orthographic":
        out.append(f"camera {{ orthographic location {_pov_vec(cam.position)} direction z "
                   f"right {cam.view_width!r}*x up {cam.view_height!r}*y }}")
    else:
        up = 2.0 * math.tan(math.radians(cam.fov_degrees) / 2.0)
        right = up * width / height
        out.append(f"camera {{ perspective location {_pov_vec(cam.position)} direction z "
                   f"right {right!r}*x up {up!r}*y }}")
    out.append(f"background {{ rgb {_pov_vec(scene.background)} }}")
    for light in scene.lights:
        if isinstance(light, ParallelLight):
            c = tuple(e / (4.0 * math.pi) for e in light.irradiance)
            d = normalize(light.direction)
            src = tuple(-100.0 * x for x in d)
            out.append(f"light_source {{ {_pov_vec(src)} color rgb {_pov_vec(c)} parallel "
                       f"point_at <0, 0, 0> }}")
        elif isinstance(light, PointLight):
            d0 = POV_FADE_DISTANCE
            c = tuple(i / (4.0 * math.pi) / (2.0 * d0 * d0) for i in light.intensity)
            out.append(f"light_source {{ {_pov_vec(light.position)} color rgb {_pov_vec(c)} "
                       f"fade_power 2 fade_distance {d0!r} }}")
        else:
            raise TypeError(f"unknown light {light!r}")
    for box in scene.boxes:
        out.append(f"box {{ {_pov_vec(box.lower)}, {_pov_vec(box.upper)} hollow")
        out.append("  texture { pigment { rgbt 1 } finish { ambient 0 diffuse 0 } }")
        out.append(f"  interior {{ {_pov_media(box.medium, box, scene.pov)} }}")
        out.append("}")
    return "\n".join(out) + "\n"


# ---- dcrender ----------------------------------------------------------------

def _volume(box: Box, index: int) -> dict:
    m = box.medium
    if m.density is None:
        return {"name": f"box{index}", "shader": "homogeneous",
                "params": {"sigma_s": list(m.sigma_s), "sigma_a": list(m.sigma_a),
                           "emission": list(m.emission), "g": m.g,
                           "lower": list(box.lower), "upper": list(box.upper)}}
    return {"name": f"box{index}", "plugin": "ramp", "shader": "ramp",
            "params": {"lower": list(box.lower), "upper": list(box.upper), "axis": 2,
                       "offset": m.density.offset, "slope": m.density.slope,
                       "scattering": list(m.sigma_s), "absorption": list(m.sigma_a),
                       "emission": list(m.emission), "g": m.g}}


def to_dcrender(scene: Scene, width: int, height: int, seed: int) -> str:
    """The scene as a dcrender JSON file (plugins found with --plugin-path)."""
    cam = scene.camera
    p = list(cam.position)
    camera = {"type": cam.kind, "position": p, "look_at": [p[0], p[1], p[2] + 1.0],
              "up": [0.0, 1.0, 0.0], "handedness": "left"}
    if cam.kind == "orthographic":
        camera.update({"width": cam.view_width, "height": cam.view_height})
    else:
        camera["fov"] = cam.fov_degrees
    lights = []
    for light in scene.lights:
        if isinstance(light, ParallelLight):
            lights.append({"type": "distant", "direction": list(normalize(light.direction)),
                           "color": list(light.irradiance), "irradiance": 1.0})
        else:
            lights.append({"type": "point", "position": list(light.position),
                           "color": list(light.intensity), "intensity": 1.0})
    doc = {
        "camera": camera,
        "film": {"width": width, "height": height, "samples": scene.ours.spp,
                 "pixel_center": True, "seed": seed},
        "background": list(scene.background),
        "integrator": {"estimator": "decoupled", "step_rate": scene.ours.step_rate,
                       "shadow_step_rate": scene.ours.step_rate,
                       "light_samples": scene.ours.light_samples,
                       "jitter": scene.ours.jitter, "max_bounces": 0},
        "lights": lights,
        "volumes": [_volume(b, i) for i, b in enumerate(scene.boxes)],
    }
    return json.dumps(doc, indent=1) + "\n"

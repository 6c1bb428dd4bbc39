"""One description of a validation scene, written out both as a POV-Ray 3.7
scene and as a dcrender JSON scene, so that the two can never drift apart.

Everything here is in physical units, as the library sees them:
coefficients per world unit, emission as radiance added per unit length, a
normalised phase function p (integral over the sphere = 1), parallel lights
by their irradiance E and point lights by their intensity I (radiance =
I / r^2). The POV-Ray writer converts (see the POV-Ray media notes in
docs/VALIDATION.md):

* POV's in-scattering of a light of colour C is ``sigma_s k(cos) C`` with a
  phase factor k that is not normalised: k = 1 (type 1, isotropic) and the
  bare Henyey-Greenstein lobe (type 5) average 1 over the sphere, with no
  1/(4 pi); types 2-4 are

      Mie hazy  (2): k = 0.576655375 (1 + 9 x^8),   x = (1 + cos) / 2
      Mie murky (3): k = 0.495714547 (1 + 50 x^32)
      Rayleigh  (4): k = 0.799372013 (1 + cos^2)

  whose means over the sphere, (1 / 4 pi) int k dOmega = (1/2) int_-1^1 k dcos
  with int_-1^1 x^n dcos = 2 / (n + 1), are

      hazy  0.576655375 (1 + 9/9)       = 1.15331075
      murky 0.495714547 (1 + 50/33)     = 1.24679720
      Rayleigh 0.799372013 (1 + 1/3)    = 1.06582935

  (POV_K_MEAN). The physical phase function with the same shape is
  p = k / (4 pi k_mean), so the physical in-scattering sigma_s p E equals
  POV's sigma_s k C exactly when **C = E / (4 pi k_mean)**: a parallel light
  of irradiance E gets colour E / (4 pi k_mean), and a point light of
  intensity I the colour of the next item with I / k_mean in place of I.
  For isotropic and HG media k_mean = 1 and this is the C = E / (4 pi) of
  the first cases.
* A POV point light has no 1/r^2 fall-off unless faded; with
  ``fade_power 2 fade_distance D0`` its colour c gives 2 c / (1 + (r/D0)^2),
  so c = (I / (4 pi k_mean)) / (2 D0^2) gives I / (4 pi k_mean (r^2 + D0^2)).
* Several media in one container (a Box with ``extra_media``): POV uses
  k = (1/n) sum_m k_m over the n media of the container and multiplies it by
  the summed sigma_s, while the physical phase function is the
  sigma_s-weighted mixture sum_m sigma_s,m p_m / sum_m sigma_s,m (what
  dcrender's overlapping volumes do). The two are equal when every medium
  scatters with the same phase function (then k_mean is its mean), or when
  sigma_s,m / k_mean,m is the same for every medium, in every channel (equal
  sigma_s for two HG lobes): then sum_m sigma_s,m k_m / (n k_mean) with
  k_mean = (1/n) sum_m k_mean,m is the mixture. Any other combination is
  refused (pov_phase_mean), rather than written as a scene whose POV-Ray
  render means something else. A medium without scattering counts in n with
  POV's default k = 1 (isotropic).
* ``no_shadow`` on a Box: POV's ``no_shadow`` on the container, dcrender's
  ``"visibility": {"shadow": false}``: the container's media cast no shadow,
  on other media or on their own samples (which are then lit unattenuated).
  POV-Ray does exactly that only while the shadow rays of the container's
  samples meet no shadow-casting surface beyond it; if they do, its medium
  attenuates them all the way to that surface (docs/VALIDATION.md,
  findings). Scenes must keep such surfaces out of the way.
* Sampling is POV's method 2 with jitter 0 and ``samples N,N`` (no adaptive
  random samples), which is deterministic and has a known discretisation
  (emulated in reference.py).

Geometry conventions shared by both writers: the camera looks along +z with
+y up and +x to the right of the image (POV's left-handed frame; dcrender's
camera gets ``"handedness": "left"``). Pixel (i, j) is sampled once at its
centre by POV-Ray (-A, no anti-aliasing) and by dcrender (``pixel_center``).
Boxes may touch but not overlap (overlapping media go into one Box).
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

# The phase functions a Medium may have (dcrender's homogeneous shader has
# them all under these names, "phase" parameter), POV-Ray's scattering type
# for each, and the mean over the sphere of POV's k for each (see above).
PHASES = ("hg", "isotropic", "rayleigh", "mie_hazy", "mie_murky")
POV_PHASE_TYPE = {"isotropic": 1, "mie_hazy": 2, "mie_murky": 3, "rayleigh": 4, "hg": 5}
POV_K_MEAN = {"isotropic": 1.0, "hg": 1.0,
              "mie_hazy": 0.576655375 * 2.0,
              "mie_murky": 0.495714547 * (1.0 + 50.0 / 33.0),
              "rayleigh": 0.799372013 * 4.0 / 3.0}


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
    g: float = 0.0                           # Henyey-Greenstein asymmetry (phase "hg")
    density: Optional[LinearDensity] = None  # None: constant density 1
    phase: str = "hg"                        # one of PHASES; "hg" with g = 0 is isotropic

    def __post_init__(self):
        if self.phase not in PHASES:
            raise ValueError(f"phase '{self.phase}' is not one of {', '.join(PHASES)}")
        if self.phase != "hg" and self.g != 0.0:
            raise ValueError(f"g = {self.g} is only for phase 'hg', not '{self.phase}'")

    def pov_phase(self) -> Tuple[int, float]:
        """POV-Ray's (scattering type, eccentricity); HG with g = 0 is type 1.
        A medium without scattering has POV's default type 1."""
        if not any(self.sigma_s) or self.phase == "isotropic" or (self.phase == "hg" and self.g == 0.0):
            return (1, 0.0)
        return (POV_PHASE_TYPE[self.phase], self.g if self.phase == "hg" else 0.0)

    def pov_k_mean(self) -> float:
        return POV_K_MEAN[{1: "isotropic", 2: "mie_hazy", 3: "mie_murky", 4: "rayleigh", 5: "hg"}[
            self.pov_phase()[0]]]


@dataclass(frozen=True)
class Box:
    lower: Vec
    upper: Vec
    medium: Medium
    # Further media filling the same box: one POV-Ray container with several
    # media blocks, several overlapping dcrender volumes.
    extra_media: Tuple[Medium, ...] = ()
    no_shadow: bool = False  # POV no_shadow; dcrender visibility.shadow = false

    @property
    def media(self) -> Tuple[Medium, ...]:
        return (self.medium,) + tuple(self.extra_media)

    def __post_init__(self):
        if self.extra_media and any(m.density is not None for m in self.media):
            # The step-bias budget of povray_compare is for one ramp volume.
            raise ValueError("a box with several media must have constant densities")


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
    renders: int = 2  # seeds rendered and averaged; more than 2 adds a per-pixel noise bound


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
    # Wrong models the case must be able to tell from the right one:
    # (label, the scene under that model); povray_compare checks that each
    # reference would fail the comparison, and reports by how much.
    contrasts: Tuple[Tuple[str, "Scene"], ...] = ()

    def __post_init__(self):
        for a, b in ((a, b) for i, a in enumerate(self.boxes) for b in self.boxes[i + 1:]):
            if all(min(a.upper[k], b.upper[k]) > max(a.lower[k], b.lower[k]) for k in range(3)):
                raise ValueError(f"{self.name}: boxes {a.lower}..{a.upper} and {b.lower}..{b.upper} overlap; "
                                 "put overlapping media into one Box (extra_media)")


def normalize(v: Vec) -> Vec:
    n = math.sqrt(sum(x * x for x in v))
    return (v[0] / n, v[1] / n, v[2] / n)


# ---- POV-Ray ---------------------------------------------------------------

def _pov_vec(v) -> str:
    return "<" + ", ".join(repr(float(x)) for x in v) + ">"


def pov_phase_mean(scene: Scene) -> float:
    """k_mean of the light conversion C = E / (4 pi k_mean): the one value for
    which POV-Ray's in-scattering equals the physical one in every box that
    scatters (see the module notes); ValueError where there is none."""
    means = []
    for box in scene.boxes:
        media = box.media
        if not any(any(m.sigma_s) for m in media):
            continue
        phases = {m.pov_phase() for m in media}
        if len(phases) == 1:
            means.append(media[0].pov_k_mean())
            continue
        ratios = [tuple(s / m.pov_k_mean() for s in m.sigma_s) for m in media]
        if any(not all(math.isclose(x, y, rel_tol=1e-12) for x, y in zip(r, ratios[0])) for r in ratios):
            raise ValueError(
                f"{scene.name}: POV-Ray would scatter with (1/n) sum k_m times the summed sigma_s, which is "
                "not the sigma_s-weighted mixture of these media's phase functions (it is when they share one "
                "phase function, or when sigma_s / k_mean is the same for all of them)")
        means.append(sum(m.pov_k_mean() for m in media) / len(media))
    if not means:
        return 1.0
    if any(not math.isclose(x, means[0], rel_tol=1e-12) for x in means):
        raise ValueError(f"{scene.name}: boxes whose POV phase factors have different means ({means}) "
                         "would need different light colours")
    return means[0]


def _pov_media(m: Medium, box: Box, pov: PovSettings) -> str:
    parts = [f"method 2 jitter 0 intervals {pov.intervals} samples {pov.samples},{pov.samples}"]
    if any(m.sigma_a):
        parts.append(f"absorption rgb {_pov_vec(m.sigma_a)}")
    if any(m.emission):
        parts.append(f"emission rgb {_pov_vec(m.emission)}")
    if any(m.sigma_s):
        kind, g = m.pov_phase()
        if kind == 5:
            parts.append(f"scattering {{ 5, rgb {_pov_vec(m.sigma_s)} eccentricity {g!r} }}")
        else:
            parts.append(f"scattering {{ {kind}, rgb {_pov_vec(m.sigma_s)} }}")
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
    k_mean = pov_phase_mean(scene)
    for light in scene.lights:
        if isinstance(light, ParallelLight):
            c = tuple(e / (4.0 * math.pi * k_mean) for e in light.irradiance)
            d = normalize(light.direction)
            src = tuple(-100.0 * x for x in d)
            out.append(f"light_source {{ {_pov_vec(src)} color rgb {_pov_vec(c)} parallel "
                       f"point_at <0, 0, 0> }}")
        elif isinstance(light, PointLight):
            d0 = POV_FADE_DISTANCE
            c = tuple(i / (4.0 * math.pi * k_mean) / (2.0 * d0 * d0) for i in light.intensity)
            out.append(f"light_source {{ {_pov_vec(light.position)} color rgb {_pov_vec(c)} "
                       f"fade_power 2 fade_distance {d0!r} }}")
        else:
            raise TypeError(f"unknown light {light!r}")
    for box in scene.boxes:
        out.append(f"box {{ {_pov_vec(box.lower)}, {_pov_vec(box.upper)} hollow"
                   + (" no_shadow" if box.no_shadow else ""))
        out.append("  texture { pigment { rgbt 1 } finish { ambient 0 diffuse 0 } }")
        media = [_pov_media(m, box, scene.pov) for m in box.media]
        if len(media) == 1:
            out.append(f"  interior {{ {media[0]} }}")
        else:
            out.append("  interior {")
            out.extend(f"    {text}" for text in media)
            out.append("  }")
        out.append("}")
    return "\n".join(out) + "\n"


# ---- dcrender ----------------------------------------------------------------

def _volume(box: Box, m: Medium, name: str) -> dict:
    if m.density is None:
        v = {"name": name, "shader": "homogeneous",
             "params": {"sigma_s": list(m.sigma_s), "sigma_a": list(m.sigma_a),
                        "emission": list(m.emission), "g": m.g,
                        "lower": list(box.lower), "upper": list(box.upper)}}
        if m.phase != "hg":
            v["params"]["phase"] = m.phase
    else:
        if m.phase != "hg":
            raise ValueError(f"{name}: the ramp shader has only the Henyey-Greenstein phase function")
        v = {"name": name, "plugin": "ramp", "shader": "ramp",
             "params": {"lower": list(box.lower), "upper": list(box.upper), "axis": 2,
                        "offset": m.density.offset, "slope": m.density.slope,
                        "scattering": list(m.sigma_s), "absorption": list(m.sigma_a),
                        "emission": list(m.emission), "g": m.g}}
    if box.no_shadow:
        v["visibility"] = {"shadow": False}
    return v


def _volumes(scene: Scene) -> list:
    out = []
    for i, box in enumerate(scene.boxes):
        media = box.media
        for k, m in enumerate(media):
            out.append(_volume(box, m, f"box{i}" if len(media) == 1 else f"box{i}_medium{k}"))
    return out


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
        "volumes": _volumes(scene),
    }
    return json.dumps(doc, indent=1) + "\n"

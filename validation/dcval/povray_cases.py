"""The POV-Ray comparison cases: each is one scene description (scene.py),
written both as a .pov file and as a dcrender scene.

Unless a case says otherwise: orthographic camera at z = -5 looking along +z
over a 4 x 4 view, one medium box [-1, 1] x [-1, 1] x [0, L], light in
physical units (E = irradiance of a parallel light, I = intensity of a point
light), POV-Ray method 2 with jitter 0.
"""

from __future__ import annotations

import math

from .scene import (Box, Camera, LinearDensity, Medium, OurSettings, ParallelLight, PointLight, PovSettings,
                    Scene, normalize)

FOUR_PI = 4.0 * math.pi
ORTHO = Camera("orthographic", (0.0, 0.0, -5.0), 4.0, 4.0)


def _box(depth: float, medium: Medium) -> Box:
    return Box((-1.0, -1.0, 0.0), (1.0, 1.0, depth), medium)


def _grey(v):
    return (v, v, v)


CASES = (
    Scene(
        "absorb", "absorption only",
        ORTHO, (0.8, 0.6, 0.4),
        (_box(1.0, Medium(sigma_a=(0.5, 1.0, 2.0))),),
        pov=PovSettings(intervals=1, samples=10),
        ours=OurSettings(spp=1, light_samples=1),
        closed_form="bg exp(-sigma_a L)"),
    Scene(
        "emit_absorb", "emission + absorption",
        ORTHO, _grey(0.1),
        (_box(2.0, Medium(sigma_a=(0.25, 1.0, 3.0), emission=_grey(0.3))),),
        # Constant and unlit: POV uses one interval; 1000 midpoint samples
        # bring its discretisation to ~1e-6.
        pov=PovSettings(intervals=1, samples=1000),
        ours=OurSettings(spp=1, light_samples=1),
        closed_form="e / sigma_a (1 - exp(-sigma_a L)) + bg exp(-sigma_a L)"),
    Scene(
        "iso_parallel", "isotropic scattering, parallel light from +x",
        ORTHO, _grey(0.0),
        (_box(1.0, Medium(sigma_s=(0.5, 1.0, 2.0), sigma_a=(0.2, 0.0, 0.5))),),
        lights=(ParallelLight((-1.0, 0.0, 0.0), _grey(FOUR_PI)),),
        pov=PovSettings(intervals=100, samples=10),
        ours=OurSettings(spp=4, light_samples=256),
        closed_form="sigma_s E/(4 pi) exp(-sigma_t (1 - x)) (1 - exp(-sigma_t L)) / sigma_t"),
    Scene(
        "point_light", "isotropic scattering, point light with 1/r^2 fall-off",
        ORTHO, _grey(0.0),
        (_box(1.0, Medium(sigma_s=(0.25, 0.5, 1.0), sigma_a=(0.1, 0.1, 0.1))),),
        lights=(PointLight((0.0, 2.0, 0.5), _grey(FOUR_PI * 0.6)),),
        pov=PovSettings(intervals=100, samples=10),
        ours=OurSettings(spp=4, light_samples=256),
        closed_form="int sigma_s I/(4 pi r^2) exp(-sigma_t s_light) exp(-sigma_t z) dz"),
    Scene(
        "hg_forward", "Henyey-Greenstein g = +0.6, light from behind the medium (cos = +0.71)",
        ORTHO, _grey(0.0),
        (_box(1.0, Medium(sigma_s=(0.4, 0.8, 1.2), sigma_a=_grey(0.1), g=0.6)),),
        lights=(ParallelLight(normalize((-1.0, 0.0, -1.0)), _grey(FOUR_PI * 0.5)),),
        pov=PovSettings(intervals=100, samples=10),
        ours=OurSettings(spp=4, light_samples=256),
        closed_form="int sigma_s p_HG(0.6, 0.71) E exp(-sigma_t s_light) exp(-sigma_t z) dz"),
    Scene(
        "hg_backward", "Henyey-Greenstein g = -0.6, light from the camera side (cos = -0.71)",
        ORTHO, _grey(0.0),
        (_box(1.0, Medium(sigma_s=(0.4, 0.8, 1.2), sigma_a=_grey(0.1), g=-0.6)),),
        lights=(ParallelLight(normalize((-1.0, 0.0, 1.0)), _grey(FOUR_PI * 0.5)),),
        pov=PovSettings(intervals=100, samples=10),
        ours=OurSettings(spp=4, light_samples=256),
        closed_form="int sigma_s p_HG(-0.6, -0.71) E exp(-sigma_t s_light) exp(-sigma_t z) dz"),
    Scene(
        "chromatic", "chromatic scattering, absorption and emission, coloured light, HG g = 0.3",
        ORTHO, (0.2, 0.3, 0.5),
        (_box(1.5, Medium(sigma_s=(0.9, 0.3, 0.05), sigma_a=(0.05, 0.6, 1.2), emission=(0.1, 0.02, 0.05),
                          g=0.3)),),
        lights=(ParallelLight(normalize((-1.0, -1.0, 0.0)), (FOUR_PI * 0.6, FOUR_PI * 0.42, FOUR_PI * 0.24)),),
        pov=PovSettings(intervals=100, samples=10),
        ours=OurSettings(spp=4, light_samples=256),
        closed_form="int (e + sigma_s p_HG E exp(-sigma_t s_light)) exp(-sigma_t z) dz + bg exp(-sigma_t L)"),
    Scene(
        "ramp_absorb", "linear density 0.2 + 0.8 z (POV gradient z, our ramp shader), absorbing",
        ORTHO, (0.8, 0.6, 0.4),
        (_box(1.0, Medium(sigma_a=(0.5, 1.0, 2.0), density=LinearDensity(0.2, 0.8))),),
        pov=PovSettings(intervals=100, samples=1),
        ours=OurSettings(spp=1, light_samples=1, step_rate=8.0),
        closed_form="bg exp(-sigma_a (a + b/2) L)"),
    Scene(
        "ramp_scatter", "linear density 0.2 + 0.8 z, scattering, parallel light from +x",
        ORTHO, _grey(0.0),
        (_box(1.0, Medium(sigma_s=(0.5, 1.0, 2.0), density=LinearDensity(0.2, 0.8))),),
        lights=(ParallelLight((-1.0, 0.0, 0.0), _grey(FOUR_PI)),),
        pov=PovSettings(intervals=100, samples=1),
        ours=OurSettings(spp=4, light_samples=256, step_rate=8.0),
        closed_form="int sigma_s rho(z) E/(4 pi) exp(-sigma_s rho(z) (1 - x)) exp(-sigma_s R(z)) dz"),
    Scene(
        "perspective", "perspective camera (pins the camera mapping), emission + absorption",
        # up = 2 tan(fov/2) = 0.8: the box's front edges land at 0.25 and its
        # back edges at 0.2 on the image plane, away from pixel centres.
        Camera("perspective", (0.0, 0.0, -4.0), fov_degrees=math.degrees(2.0 * math.atan(0.4))),
        (0.1, 0.2, 0.3),
        (_box(1.0, Medium(sigma_a=(0.4, 0.8, 1.6), emission=(0.3, 0.2, 0.1))),),
        pov=PovSettings(intervals=1, samples=1000),
        ours=OurSettings(spp=1, light_samples=1),
        closed_form="e / sigma_a (1 - exp(-sigma_a l)) + bg exp(-sigma_a l), l = ray length in the box"),
)


def staircase(steps: int = 16) -> Scene:
    """Slabs of thickness (k + 1) / 8, k = 0 .. steps-1, side by side along x in
    front of a constant background, all of one absorbing medium: every column
    of pixels sees one known path length (the POV-Ray extinction fit)."""
    medium = Medium(sigma_a=(0.5, 1.0, 2.0))
    width = 2.0 / steps
    boxes = tuple(Box((-1.0 + k * width, -1.0, 0.0), (-1.0 + (k + 1) * width, 1.0, (k + 1) / 8.0), medium)
                  for k in range(steps))
    return Scene("staircase", f"{steps} absorbing slabs of thickness 1/8 .. {steps}/8",
                 ORTHO, (0.8, 0.6, 0.4), boxes,
                 pov=PovSettings(intervals=1, samples=10), ours=OurSettings(spp=1, light_samples=1),
                 closed_form="bg exp(-sigma_a L_k)")


def by_name(name: str) -> Scene:
    for c in CASES:
        if c.name == name:
            return c
    if name == "staircase":
        return staircase()
    raise KeyError(f"no POV-Ray case named '{name}' (cases: {', '.join(c.name for c in CASES)}, staircase)")

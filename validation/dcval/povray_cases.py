"""The POV-Ray comparison cases: each is one scene description (scene.py),
written both as a .pov file and as a dcrender scene.

Unless a case says otherwise: orthographic camera at z = -5 looking along +z
over a 4 x 4 view, one medium box [-1, 1] x [-1, 1] x [0, L], light in
physical units (E = irradiance of a parallel light, I = intensity of a point
light), POV-Ray method 2 with jitter 0.

Cases with ``contrasts`` also carry wrong models (a phase function replaced,
a light conversion left out, shadows that should not be there): the suite
checks that each would fail the comparison, so the case can tell.
"""

from __future__ import annotations

import dataclasses
import math

from .scene import (POV_K_MEAN, Box, Camera, LinearDensity, Medium, OurSettings, ParallelLight, PointLight,
                    PovSettings, Scene, normalize)

FOUR_PI = 4.0 * math.pi
ORTHO = Camera("orthographic", (0.0, 0.0, -5.0), 4.0, 4.0)


def _box(depth: float, medium: Medium) -> Box:
    return Box((-1.0, -1.0, 0.0), (1.0, 1.0, depth), medium)


def _grey(v):
    return (v, v, v)


def _media(scene: Scene, **changes) -> Scene:
    """The scene with every medium of every box changed."""
    boxes = tuple(dataclasses.replace(b, medium=dataclasses.replace(b.medium, **changes),
                                      extra_media=tuple(dataclasses.replace(m, **changes) for m in b.extra_media))
                  for b in scene.boxes)
    return dataclasses.replace(scene, boxes=boxes, contrasts=())


def _lights_scaled(scene: Scene, factor: float) -> Scene:
    """The scene with every light factor times as strong."""
    lights = []
    for light in scene.lights:
        if isinstance(light, ParallelLight):
            lights.append(dataclasses.replace(light, irradiance=tuple(factor * e for e in light.irradiance)))
        else:
            lights.append(dataclasses.replace(light, intensity=tuple(factor * i for i in light.intensity)))
    return dataclasses.replace(scene, lights=tuple(lights), contrasts=())


def _no_shadow_ignored(scene: Scene, everywhere: bool = False) -> Scene:
    boxes = tuple(dataclasses.replace(b, no_shadow=everywhere) for b in scene.boxes)
    return dataclasses.replace(scene, boxes=boxes, contrasts=())


# Mean cosines of the Mie lobes, int cos p dOmega with p of reference.phase:
# hazy (1/4) int_-1^1 mu 9 x^8 dmu = 18 (2/10 - 1/9) / 4 = 0.4; murky
# (33/166) 100 (2/34 - 1/33) = 800/1411.
MIE_HAZY_MEAN_COSINE = 0.4
MIE_MURKY_MEAN_COSINE = 800.0 / 1411.0


# The point light of the phase and overlap cases: just above the top face of
# a box of depth 2, half-way in depth. Rays near the top see it at cosines
# from about +0.94 (front of the box, forward scattering) through 0 to -0.94
# (back); lower rays see a narrower range, so the image samples a lobe's
# whole shape. 1/r^2 runs from 1/0.3^2 to 1/2.7^2, and our noise gathers in
# the top rows: these cases render 16 seeds of 1 spp with 128 light samples
# (the samples of 2 x 4 spp x 256) for a per-pixel noise bound.
_SIDE_LIGHT = PointLight((0.0, 1.3, 1.0), _grey(FOUR_PI * 0.25))
_DEEP_BOX = ((-1.0, -1.0, 0.0), (1.0, 1.0, 2.0))
_SIDE_LIGHT_OURS = OurSettings(spp=1, light_samples=128, renders=16)


def _phase_case(phase: str, title: str, mean_cosine: float) -> Scene:
    """One homogeneous medium of the given phase function under _SIDE_LIGHT."""
    base = Scene(
        f"phase_{phase}", title, ORTHO, _grey(0.0),
        (Box(*_DEEP_BOX, Medium(sigma_s=(0.25, 0.5, 1.0), sigma_a=_grey(0.1), phase=phase)),),
        lights=(_SIDE_LIGHT,),
        pov=PovSettings(intervals=100, samples=10),
        ours=_SIDE_LIGHT_OURS,
        closed_form=f"int sigma_s p_{phase}(cos) I/r^2 exp(-sigma_t s_light) exp(-sigma_t z) dz, "
                    f"POV light colour I / (4 pi {POV_K_MEAN[phase]:.6f}) (its k averages {POV_K_MEAN[phase]:.5f})")
    contrasts = [
        ("isotropic phase", _media(base, phase="isotropic")),
        (f"POV's k taken as normalised (light not divided by {POV_K_MEAN[phase]:.5f})",
         _lights_scaled(base, POV_K_MEAN[phase])),
    ]
    if mean_cosine != 0.0:
        contrasts.append((f"HG of the same mean cosine g = {mean_cosine:.4f}",
                          _media(base, phase="hg", g=mean_cosine)))
    return dataclasses.replace(base, contrasts=tuple(contrasts))


def _overlap_contrasts(base: Scene, both_signs: bool = True):
    """Isotropic (what averaging g gives), and one lobe for both media."""
    out = [("isotropic phase (g averaged to 0)", _media(base, g=0.0)), ("HG g = +0.8 for both", _media(base, g=0.8))]
    if both_signs:
        out.append(("HG g = -0.8 for both", _media(base, g=-0.8)))
    return tuple(out)


def _overlap_media():
    """HG g = +0.8 and g = -0.8 with equal sigma_s in every channel: POV-Ray's
    (k_1 + k_2)/2 times the summed sigma_s is then exactly the
    sigma_s-weighted mixture (scene.py), which dcrender's two overlapping
    volumes must scatter with."""
    ss = (0.3, 0.45, 0.6)
    return Medium(sigma_s=ss, sigma_a=_grey(0.05), g=0.8), Medium(sigma_s=ss, sigma_a=_grey(0.05), g=-0.8)


def _overlap_behind_case() -> Scene:
    """The two media under a parallel light from behind, 15 degrees off the
    view axis (cos = +0.966): the mixture is 6.2 x isotropic there."""
    fwd, back = _overlap_media()
    a = math.radians(15.0)
    base = Scene(
        "overlap_behind", "two media in one box, HG g = +0.8 and -0.8, equal sigma_s; light from behind at 15 deg",
        ORTHO, _grey(0.0),
        (Box((-1.0, -1.0, 0.0), (1.0, 1.0, 1.0), fwd, extra_media=(back,)),),
        lights=(ParallelLight((-math.sin(a), 0.0, -math.cos(a)), _grey(FOUR_PI * 0.1)),),
        pov=PovSettings(intervals=100, samples=10),
        ours=OurSettings(spp=4, light_samples=256),
        closed_form="sigma_s (p_HG(+0.8) + p_HG(-0.8))(0.966) E exp(-sigma_t s_light) exp(-sigma_t z) dz, "
                    "sigma_s and sigma_t summed over both media")
    # At its one angle g = -0.8 for both is as far off as +0.8 (99 %): one will do.
    return dataclasses.replace(base, contrasts=_overlap_contrasts(base, both_signs=False))


def _overlap_point_case() -> Scene:
    """The two media under _SIDE_LIGHT: every scattering angle from 20 to 160
    degrees, where the mixture runs from 3.6 x isotropic through 0.17 x
    (at 90 degrees) back to 3.6 x."""
    fwd, back = _overlap_media()
    base = Scene(
        "overlap_point", "two media in one box, HG g = +0.8 and -0.8, equal sigma_s; point light beside the box",
        ORTHO, _grey(0.0),
        (Box(*_DEEP_BOX, fwd, extra_media=(back,)),),
        lights=(_SIDE_LIGHT,),
        pov=PovSettings(intervals=100, samples=10),
        ours=_SIDE_LIGHT_OURS,
        closed_form="int sigma_s (p_HG(+0.8) + p_HG(-0.8))(cos) I/r^2 exp(-sigma_t s_light) exp(-sigma_t z) dz, "
                    "sigma_s and sigma_t summed over both media")
    return dataclasses.replace(base, contrasts=_overlap_contrasts(base))


def _no_shadow_case() -> Scene:
    """Two scattering boxes side by side in the path of a parallel light from
    +x: the one nearer the light has no_shadow, so its samples are lit
    unattenuated by its own medium and it casts no shadow on the other box,
    which still shadows itself. POV-Ray gets this right only because no
    shadow-casting surface lies beyond the no_shadow box on its shadow rays
    (docs/VALIDATION.md, findings)."""
    near = Box((-0.25, -1.0, 0.0), (1.75, 1.0, 1.0),
               Medium(sigma_s=(0.5, 1.0, 2.0), sigma_a=(0.2, 0.0, 0.5), phase="isotropic"), no_shadow=True)
    far = Box((-1.75, -1.0, 0.0), (-0.5, 1.0, 1.0), Medium(sigma_s=_grey(0.6), sigma_a=(0.1, 0.3, 0.5)))
    base = Scene(
        "no_shadow", "no_shadow box nearer a parallel light (not self-shadowed, casts no shadow) beside a box "
                     "that shadows itself",
        ORTHO, _grey(0.1), (near, far),
        lights=(ParallelLight((-1.0, 0.0, 0.0), _grey(FOUR_PI * 0.8)),),
        pov=PovSettings(intervals=100, samples=10),
        ours=OurSettings(spp=4, light_samples=256),
        closed_form="no_shadow box: sigma_s E/(4 pi) (1 - exp(-sigma_t L)) / sigma_t + bg exp(-sigma_t L); other "
                    "box: sigma_s E/(4 pi) exp(-sigma_t (-0.5 - x)) (1 - exp(-sigma_t L)) / sigma_t + bg exp(-sigma_t L)")
    return dataclasses.replace(base, contrasts=(
        ("no_shadow ignored (self-shadowed, shadows the other box)", _no_shadow_ignored(base)),
        ("no shadows at all (the other box unshadowed too)", _no_shadow_ignored(base, everywhere=True)),
    ))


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
    _phase_case("rayleigh", "Rayleigh phase function (POV type 4), point light beside the medium", 0.0),
    _phase_case("mie_hazy", "Mie hazy phase function (POV type 2), point light beside the medium",
                MIE_HAZY_MEAN_COSINE),
    _phase_case("mie_murky", "Mie murky phase function (POV type 3), point light beside the medium",
                MIE_MURKY_MEAN_COSINE),
    _overlap_behind_case(),
    _overlap_point_case(),
    _no_shadow_case(),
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

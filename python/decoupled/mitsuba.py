"""decoupled.mitsuba: a Mitsuba 3 integrator whose volumes are the
decoupled library's (docs/HOSTS.md, "Mitsuba 3").

A Mitsuba scene (XML or dict: sensors, shapes, BSDFs, emitters) gets
volumes given as the library's (a shader, its parameters, a transform: a
VDB through the vdb plugin, a procedural plugin, a homogeneous box), and
the integrator ``decoupled`` renders both::

    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    import decoupled.mitsuba as dcm
    dcm.register()
    cloud = dcm.Volume("vdb", {"filename": "wdas_cloud_sixteenth.vdb",
                               "density_scale": 0.1, "g": 0.6})
    scene = mi.load_dict({..., "integrator": dcm.integrator([cloud], max_depth=-1)})
    image = mi.render(scene, spp=16)

The integrator is a wavefront loop over bounces, vectorised with numpy
and Mitsuba's JIT arrays: camera rays come from the sensor as arrays,
Mitsuba intersects the whole wavefront, the volumes' part of every ray
goes to one dc_estimate_batch (single scattering lit by the scene's
emitters converted to the library's lights, the transmittance to the
surface, the continuation of each ray from its record), whose shadow rays
Mitsuba's ``ray_test`` answers a chunk at a time through the batched
occlusion callback; surfaces are shaded by Mitsuba (emitter sampling with
visibility, BSDF sampling and evaluation, MIS with its pdfs), their
shadow rays through the volumes by dc_transmittance_batch. Each path
continues with one ray per bounce: from its volume scatter or from its
surface, chosen in proportion to their weights. No Python runs per
sample: one call per wavefront and, for shadow queries, per chunk of 64
rays.

It needs a JIT variant in RGB (``llvm_ad_rgb``; ``cuda_ad_rgb`` too):
spectral, monochrome and polarised variants are refused until the
library has wavelengths, and scalar ones, which trace one ray per call.
"""

from __future__ import annotations

import importlib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import numpy.typing as npt

from .bake import ShaderSampler, lattice
from .context import Context, ParamValue
from .lights import (DistantLight, EnvironmentLight, Light, LightSet, PointLight, QuadLight,
                     SphereLight, SpotLight)
from .options import (EstimateOptions, Estimator, MarchOptions, RayType,
                      TransmittanceMethod)

F32 = npt.NDArray[np.float32]

__all__ = ["UnsupportedError", "Volume", "check_variant", "use_llvm19", "integrator",
           "lights_of", "reference_media", "register", "volumes_from_json"]


class UnsupportedError(ValueError):
    """A scene, variant or emitter the integrator cannot render."""


def _mitsuba() -> tuple[Any, Any]:
    """The mitsuba and drjit modules (imported on first use: the package
    itself does not need them)."""
    try:
        return importlib.import_module("mitsuba"), importlib.import_module("drjit")
    except ImportError as e:  # pragma: no cover - the environment has it
        raise ImportError("decoupled.mitsuba needs Mitsuba 3 (pip install mitsuba==3.9.1; "
                          "make deps installs it in build/venv)") from e


#: Where Debian's libllvm19 puts LLVM 19, which drjit's LLVM backend needs
#: (its code generation crashes with LLVM 15).
LLVM_CANDIDATES = ("/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1",
                   "/usr/lib/x86_64-linux-gnu/libLLVM-19.so",
                   "/usr/lib/llvm-19/lib/libLLVM.so.1", "/usr/lib/llvm-19/lib/libLLVM-19.so.1")


def use_llvm19() -> str:
    """Point drjit at LLVM 19 (DRJIT_LIBLLVM_PATH) unless the variable is
    set already, and return the path; call it before mitsuba selects an
    llvm variant. Raises FileNotFoundError naming the package when LLVM 19
    is not installed."""
    given = os.environ.get("DRJIT_LIBLLVM_PATH")
    if given:
        return given
    for path in LLVM_CANDIDATES:
        if os.path.isfile(path):
            os.environ["DRJIT_LIBLLVM_PATH"] = path
            return path
    raise FileNotFoundError("LLVM 19 is missing (Mitsuba's llvm_ad_rgb variant needs it; drjit's "
                            "code generation crashes with LLVM 15): install Debian's libllvm19 "
                            "('make deps' does) or set DRJIT_LIBLLVM_PATH to a libLLVM 19")


def check_variant(variant: str | None = None) -> str:
    """The Mitsuba variant in use if the integrator can run in it, else
    :class:`UnsupportedError` saying why and what to use instead."""
    mi, _ = _mitsuba()
    v = variant if variant is not None else mi.variant()
    if not v:
        raise UnsupportedError("decoupled.mitsuba: no Mitsuba variant is set: call "
                               "mitsuba.set_variant('llvm_ad_rgb') first")
    if "spectral" in v or "mono" in v or "polarized" in v:
        raise UnsupportedError(
            f"decoupled.mitsuba: the variant '{v}' renders "
            f"{'wavelengths' if 'spectral' in v else 'one channel or polarisation'}, and the "
            "decoupled library renders linear RGB only (it has no wavelengths yet): use an RGB "
            "variant, 'llvm_ad_rgb'")
    if not v.endswith("_rgb"):
        raise UnsupportedError(f"decoupled.mitsuba: the variant '{v}' is not an RGB variant: "
                               "use 'llvm_ad_rgb'")
    if v.startswith("scalar"):
        raise UnsupportedError(
            f"decoupled.mitsuba: the variant '{v}' traces one ray per call, and the integrator "
            "is a wavefront loop over arrays of rays: use a JIT variant, 'llvm_ad_rgb' (with "
            "DRJIT_LIBLLVM_PATH naming LLVM 19, e.g. /usr/lib/x86_64-linux-gnu/libLLVM.so.19.1)")
    return str(v)


# -- volumes ----------------------------------------------------------------

def _srt(t: Mapping[str, Any]) -> npt.NDArray[np.float64]:
    """A dcrender transform object as a row-major 4x4 matrix (docs/SCENE.md:
    {"matrix": [16]}, or scale, rotate (degrees about x, y, z), translate
    applied in that order)."""
    if "matrix" in t:
        return np.asarray(t["matrix"], dtype=np.float64).reshape(4, 4)
    m = np.eye(4)
    s = t.get("scale", 1.0)
    m = np.diag([*(np.broadcast_to(np.asarray(s, dtype=np.float64), (3,))), 1.0]) @ m
    for axis, deg in enumerate(t.get("rotate", (0.0, 0.0, 0.0))):
        a = math.radians(float(deg))
        c, s1 = math.cos(a), math.sin(a)
        r = np.eye(4)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        r[i, i], r[i, j], r[j, i], r[j, j] = c, -s1, s1, c
        m = r @ m
    m[:3, 3] += np.asarray(t.get("translate", (0.0, 0.0, 0.0)), dtype=np.float64)
    return m


@dataclass(frozen=True)
class Volume:
    """A decoupled volume of the scene: a shader (the built-in
    ``homogeneous``, or a plugin's: ``vdb``, ``noise``), its parameters,
    its object-to-world transform (a row-major 4x4; None: identity), an
    optional plugin to load first, and which rays see it."""

    shader: str
    params: Mapping[str, ParamValue] = field(default_factory=dict)
    transform: Sequence[float] | None = None
    name: str | None = None
    plugin: str | None = None
    visibility: Mapping[str, bool] | None = None

    def matrix(self) -> npt.NDArray[np.float64]:
        """The object-to-world transform as a 4x4 array."""
        if self.transform is None:
            return np.eye(4)
        return np.asarray(self.transform, dtype=np.float64).reshape(4, 4)

    def to_json(self) -> dict[str, Any]:
        """This volume as a dcrender scene's volume object."""
        j: dict[str, Any] = {"shader": self.shader, "params": dict(self.params)}
        for key, value in (("name", self.name), ("plugin", self.plugin),
                           ("visibility", self.visibility)):
            if value is not None:
                j[key] = value
        if self.transform is not None:
            j["transform"] = {"matrix": [float(x) for x in self.matrix().reshape(16)]}
        return j


def volumes_from_json(text: str, base: Path | None = None) -> list[Volume]:
    """Volumes from JSON: a dcrender scene's ``volumes`` array (or a scene
    object holding one), inline or the name of a file. File-name
    parameters and plugin files are relative to the file's folder."""
    stripped = text.lstrip()
    if stripped.startswith("[") or stripped.startswith("{"):
        doc = json.loads(text)
    else:
        path = Path(text)
        doc = json.loads(path.read_text())
        base = path.resolve().parent
    items = doc.get("volumes", []) if isinstance(doc, dict) else doc
    out = []
    for vj in items:
        params = dict(vj.get("params", {}))
        for key in ("filename",):
            if base is not None and isinstance(params.get(key), str) and \
                    not os.path.isabs(params[key]):
                params[key] = str(base / params[key])
        plugin = vj.get("plugin")
        if plugin and base is not None and ("/" in plugin or plugin.endswith(".so")) and \
                not os.path.isabs(plugin):
            plugin = str(base / plugin)
        transform = _srt(vj["transform"]).reshape(16).tolist() if "transform" in vj else None
        out.append(Volume(vj.get("shader", ""), params, transform, vj.get("name"), plugin,
                          vj.get("visibility")))
    return out


def _make_context(volumes: Sequence[Volume], plugin_path: str | None,
                  threads: int | None) -> Context:
    ctx = Context(plugin_path=plugin_path, threads=threads)
    try:
        for i, v in enumerate(volumes):
            if v.plugin:
                ctx.load_plugin(v.plugin)
            shader = v.shader or Path(v.plugin or "").stem
            ctx.volume(shader, v.name or f"volumes[{i}]",
                       transform=v.matrix() if v.transform is not None else None,
                       visibility=v.visibility, **dict(v.params))
        ctx.commit()
    except BaseException:
        ctx.close()
        raise
    return ctx


# -- emitters as the library's lights ----------------------------------------

def _vec(value: Any) -> tuple[float, float, float]:
    a = np.asarray(value, dtype=np.float64).reshape(-1)
    if a.size == 1:
        return (float(a[0]),) * 3
    return (float(a[0]), float(a[1]), float(a[2]))


def _matrix(transform: Any) -> npt.NDArray[np.float64]:
    return np.asarray(transform.matrix, dtype=np.float64).reshape(4, 4)


def _color(e: Any, params: Any, key: str) -> tuple[float, float, float]:
    if f"{key}.value" not in params:
        raise UnsupportedError(
            f"decoupled.mitsuba: emitter '{e.id()}' ({e.class_name()}) has a textured {key}: "
            "the library's lights are uniform (give it an 'rgb' value)")
    return _vec(params[f"{key}.value"])


def lights_of(scene: Any) -> list[Light]:
    """The scene's emitters as the library's lights, for the volumes'
    in-scattering: point, spot, directional, constant environment, and
    area emitters on spheres and rectangles. Any other emitter (a mesh's,
    an environment map, a projector) raises :class:`UnsupportedError`:
    the library could not light the volumes with it."""
    mi, _ = _mitsuba()
    out: list[Light] = []
    for e in scene.emitters():
        kind = e.class_name()
        p = mi.traverse(e)
        if kind == "PointLight":
            out.append(PointLight(_vec(p["position"]), _color(e, p, "intensity")))
        elif kind == "SpotLight":
            m = _matrix(p["to_world"])
            out.append(SpotLight(tuple(m[:3, 3]), tuple(m[:3, :3] @ (0.0, 0.0, 1.0)),
                                 angle=math.radians(_vec(p["cutoff_angle"])[0]),
                                 inner_angle=math.radians(_vec(p["beam_width"])[0]),
                                 color=_color(e, p, "intensity")))
        elif kind == "DirectionalEmitter":
            m = _matrix(p["to_world"])
            out.append(DistantLight(tuple(m[:3, :3] @ (0.0, 0.0, 1.0)),
                                    _color(e, p, "irradiance")))
        elif kind == "ConstantBackgroundEmitter":
            out.append(EnvironmentLight(_color(e, p, "radiance")))
        elif kind == "AreaLight":
            shape = e.get_shape()
            sk = shape.class_name()
            color = _color(e, p, "radiance")
            if sk == "Sphere":
                box = shape.bbox()
                lo, hi = np.array(box.min, dtype=np.float64), np.array(box.max, dtype=np.float64)
                out.append(SphereLight(tuple((lo + hi) / 2), float((hi - lo)[0] / 2), color))
            elif sk == "Rectangle":
                m = _matrix(mi.traverse(shape)["to_world"])

                def at(x: float, y: float) -> npt.NDArray[np.float64]:
                    return (m @ (x, y, 0.0, 1.0))[:3]
                corner = at(-1.0, -1.0)
                e0, e1 = at(1.0, -1.0) - corner, at(-1.0, 1.0) - corner
                normal = np.linalg.inv(m[:3, :3]).T @ (0.0, 0.0, 1.0)
                if np.dot(np.cross(e0, e1), normal) < 0.0:
                    e0, e1 = e1, e0
                out.append(QuadLight(tuple(corner), tuple(e0), tuple(e1), color))
            else:
                raise UnsupportedError(
                    f"decoupled.mitsuba: the area emitter of shape '{shape.id()}' ({sk}) is "
                    "not one of the library's lights (spheres and rectangles are): the "
                    "volumes could not be lit by it; make it a 'sphere' or 'rectangle'")
        else:
            raise UnsupportedError(
                f"decoupled.mitsuba: emitter '{e.id()}' ({kind}) is not one of the library's "
                "lights: use point, spot, directional, constant, or area emitters on spheres "
                "and rectangles")
    return out


# -- the integrator -----------------------------------------------------------

_MASK64 = (1 << 64) - 1


def _hash64(x: npt.NDArray[np.uint64]) -> npt.NDArray[np.uint64]:
    """splitmix64's finaliser (the library's dc_random_hash), on arrays."""
    with np.errstate(over="ignore"):
        z = x + np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


def _bucket(n: int) -> int:
    """The array width n rays are padded to: one of four sizes per octave
    (at least 256), so that Mitsuba's JIT compiles a kernel once per size
    and reuses it for every wavefront and chunk of that size."""
    if n <= 256:
        return 256
    q = 1 << (n.bit_length() - 3)
    return -(-n // q) * q


def _pad(a: npt.NDArray[Any], width: int, fill: Any = 0) -> npt.NDArray[Any]:
    """a with rows appended up to width (copies of fill)."""
    if a.shape[0] == width:
        return a
    out = np.empty((width,) + a.shape[1:], dtype=a.dtype)
    out[:a.shape[0]] = a
    out[a.shape[0]:] = fill
    return out


def _power(a: F32, b: F32) -> F32:
    a2, b2 = a * a, b * b
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(a2 + b2 > 0.0, a2 / (a2 + b2), 0.0)
    return w.astype(np.float32)


@dataclass
class Settings:
    """The integrator's options (the Mitsuba properties of the same
    names): Mitsuba's ``max_depth`` (-1: no limit; 2: single scattering,
    direct light only) and ``rr_depth``; the library's ``light_samples``
    per camera ray, ``step_rate`` of camera rays, ``indirect_step_rate`` of
    every other ray, ``shadow_step_rate`` of the surfaces' shadow rays,
    ``estimator`` (decoupled or reference) and ``threads``;
    ``hide_emitters``; ``wavefront``: the most paths traced at once."""

    max_depth: int = -1
    rr_depth: int = 5
    light_samples: int = 2
    step_rate: float = 1.0
    indirect_step_rate: float = 0.5
    shadow_step_rate: float = 0.5
    estimator: str = "decoupled"
    threads: int = 0
    hide_emitters: bool = False
    wavefront: int = 1 << 18


_SETTING_TYPES: dict[str, type] = {
    "max_depth": int, "rr_depth": int, "light_samples": int, "step_rate": float,
    "indirect_step_rate": float, "shadow_step_rate": float, "estimator": str,
    "threads": int, "hide_emitters": bool, "wavefront": int,
}


class Renderer:
    """The wavefront loop behind the integrator: the volumes' context, the
    light set of the scene it last rendered and the options."""

    def __init__(self, volumes: Sequence[Volume], settings: Settings,
                 plugin_path: str | None = None) -> None:
        self.settings = settings
        if settings.estimator not in ("decoupled", "reference"):
            raise UnsupportedError(f"decoupled.mitsuba: estimator '{settings.estimator}' is "
                                   "not 'decoupled' or 'reference'")
        threads = settings.threads if settings.threads > 0 else (os.cpu_count() or 1)
        self.ctx = _make_context(volumes, plugin_path, threads)
        self._scene: Any = None
        self._lights: LightSet | None = None
        self.occlusion_calls = 0

    def close(self) -> None:
        """Free the library's context."""
        self.ctx.close()

    def _prepare(self, scene: Any) -> None:
        if self._scene is scene:
            return
        lights = lights_of(scene)
        self._lights = self.ctx.lights(lights) if lights else None
        self._scene = scene

    def _options(self, camera: bool, lit: bool) -> EstimateOptions:
        s = self.settings
        rate = s.step_rate if camera else s.indirect_step_rate
        return EstimateOptions(
            estimator=Estimator.REFERENCE if s.estimator == "reference" else Estimator.DECOUPLED,
            march=MarchOptions(step_rate=rate), shadow=MarchOptions(step_rate=s.shadow_step_rate),
            light_samples=s.light_samples if camera and s.estimator == "decoupled" else 1,
            lights=self._lights if lit else None,
            ray_type=RayType.CAMERA if camera else RayType.INDIRECT,
            shadow_transmittance=TransmittanceMethod.RATIO_TRACKING
            if s.estimator == "reference" else TransmittanceMethod.MARCH)

    # Mitsuba's arrays as numpy ((n, 3) rows from 3 columns); a literal
    # (one value for every lane: an orthographic camera's direction, a
    # sun's) is broadcast to the wavefront's width.
    _width = 1

    def _np3(self, v: Any) -> F32:
        a = np.asarray(v, dtype=np.float32).reshape(3, -1).T
        return np.ascontiguousarray(np.broadcast_to(a, (self._width, 3)) if a.shape[0] == 1
                                    else a)

    def _np1(self, v: Any) -> npt.NDArray[Any]:
        a = np.asarray(v).reshape(-1)
        return np.broadcast_to(a, (self._width,)) if a.shape[0] == 1 else a

    def _ray(self, o: F32, d: F32, time: F32, maxt: F32 | None = None) -> Any:
        mi, _ = _mitsuba()
        ray = mi.Ray3f(mi.Point3f(o.T), mi.Vector3f(d.T))
        ray.time = mi.Float(time)
        if maxt is not None:
            ray.maxt = mi.Float(maxt)
        return ray

    def occluded(self, org: F32, dir: F32, distance: F32, time: F32) -> npt.NDArray[np.bool_]:
        """The library's shadow queries of a chunk, answered by Mitsuba's
        ray_test on the whole array (dc_occluded_batch_fn)."""
        self.occlusion_calls += 1
        n = org.shape[0]
        width = _bucket(n)
        maxt = np.where(np.isfinite(distance), distance * np.float32(1.0 - 1e-4),
                        np.float32(np.inf)).astype(np.float32)
        hit = self._scene.ray_test(self._ray(_pad(org, width), _pad(dir, width, 1.0),
                                             _pad(time, width), _pad(maxt, width)))
        return np.asarray(hit, dtype=bool).reshape(-1)[:n]

    def render(self, scene: Any, sensor: Any, seed: int, spp: int) -> Any:
        """Render the sensor's film: returns the developed image (a
        Mitsuba tensor, as Integrator.render does)."""
        mi, dr = _mitsuba()
        check_variant()
        self._prepare(scene)
        film = sensor.film()
        spp = spp if spp > 0 else int(sensor.sampler().sample_count())
        w, h = (int(x) for x in film.crop_size())
        ox, oy = (int(x) for x in film.crop_offset())
        film.prepare([])
        block = film.create_block()
        total = w * h * spp
        step = max(spp, (self.settings.wavefront // spp) * spp)
        for first in range(0, total, step):
            idx = np.arange(first, min(total, first + step), dtype=np.int64)
            rng = np.random.default_rng([seed & 0xFFFFFFFF, first])
            pixel = idx // spp
            px = (pixel % w).astype(np.float32)
            py = (pixel // w).astype(np.float32)
            jitter = rng.random((idx.size, 2), dtype=np.float32)
            pos = np.stack([px, py], axis=1) + jitter
            seeds = _hash64((np.uint64(seed & _MASK64) << np.uint64(40)) ^ idx.astype(np.uint64))
            L = self._trace(scene, sensor, (pos / np.array([w, h], np.float32)).astype(np.float32),
                            seeds, rng)
            block.put(mi.Point2f((pos + np.array([ox, oy], np.float32)).T), [],
                      mi.Color3f(L.T), mi.Float(np.ones(idx.size, np.float32)),
                      mi.Float(np.ones(idx.size, np.float32)))
        film.put_block(block)
        img = film.develop()
        dr.eval(img)
        return img

    def _trace(self, scene: Any, sensor: Any, pos01: F32, seeds: npt.NDArray[np.uint64],
               rng: np.random.Generator) -> F32:
        """The radiance of every camera sample: the wavefront loop. Every
        array handed to Mitsuba is padded to a bucket width (_bucket), its
        padding masked off."""
        mi, dr = _mitsuba()
        s = self.settings
        n = pos01.shape[0]
        width = _bucket(n)
        self._width = width
        t0, topen = float(sensor.shutter_open()), float(sensor.shutter_open_time())
        time = (t0 + topen * rng.random(n, dtype=np.float32)).astype(np.float32)
        ray, weight = sensor.sample_ray(
            mi.Float(_pad(time, width)), mi.Float(rng.random(width, dtype=np.float32)),
            mi.Point2f(_pad(pos01, width, 0.5).T),
            mi.Point2f(rng.random((2, width), dtype=np.float32)))
        dr.eval(ray, weight)
        o, d = self._np3(ray.o)[:n], self._np3(ray.d)[:n]
        thr = self._np3(weight)[:n]
        L = np.zeros((n, 3), np.float32)
        pid = np.arange(n)
        kind = np.zeros(n, np.int8)           # 0 camera, 1 BSDF sample, 2 volume scatter
        prev_p = np.zeros((n, 3), np.float32)  # the BSDF sample's surface point
        prev_pdf = np.zeros(n, np.float32)
        prev_delta = np.zeros(n, bool)
        seed = seeds.copy()
        max_depth = s.max_depth if s.max_depth >= 0 else 1 << 30
        bsdf_ctx = mi.BSDFContext()
        depth = 0
        while pid.size and depth < max_depth:
            m = pid.size
            width = _bucket(m)
            self._width = width
            tm = time[pid]
            live = np.arange(width) < m
            R = self._ray(_pad(o, width), _pad(d, width, 1.0), _pad(tm, width),
                          np.where(live, np.float32(np.inf), np.float32(0.0)).astype(np.float32))
            si = scene.ray_intersect(R)
            dr.eval(si)
            t = self._np1(si.t)[:m].astype(np.float32)
            hit = self._np1(si.is_valid())[:m].astype(bool)
            tmax = np.where(hit, t, np.float32(np.inf)).astype(np.float32)
            lit = depth + 1 < max_depth
            go_volume = depth + 2 < max_depth
            camera = depth == 0
            # The library's threads take the cores while it runs; Mitsuba's
            # ray_test kernels for its shadow queries then run best on one
            # JIT thread (its pool's threads would wait for a core each).
            pool = int(dr.thread_count())
            dr.set_thread_count(1)
            try:
                est = self.ctx.estimate(org=o, dir=d, tmin=0.0, tmax=tmax, time=tm, seed=seed,
                                        options=self._options(camera, lit),
                                        occluded=self.occluded if lit else None,
                                        continuation=go_volume)
            finally:
                dr.set_thread_count(pool)
            L[pid] += thr * est.radiance
            T = est.transmittance
            # Emitters the ray reaches (surfaces' and the environment).
            # Those the library lights the volumes with are counted at a
            # volume scatter already (its light and phase samples, MIS).
            see = kind != 2
            if camera and s.hide_emitters:
                see &= hit
            if see.any():
                emitter = si.emitter(scene)
                Le = emitter.eval(si, mi.Bool(_pad(see, width, False)))
                bsdf_rays = (kind == 1) & ~prev_delta
                it = dr.zeros(mi.Interaction3f, width)
                it.p = mi.Point3f(_pad(prev_p, width).T)
                it.time = mi.Float(_pad(tm, width))
                ds = mi.DirectionSample3f(scene, si=si, ref=it)
                em_pdf = scene.pdf_emitter_direction(it, ds, mi.Bool(_pad(bsdf_rays, width,
                                                                          False)))
                dr.eval(Le, em_pdf)
                Le_np = self._np3(Le)[:m]
                wmis = np.where(bsdf_rays, _power(prev_pdf, self._np1(em_pdf)[:m]
                                                  .astype(np.float32)), 1.0)
                L[pid] += np.where(see[:, None], thr * T * Le_np * wmis[:, None], 0.0)
            # One continuation per path: its volume scatter or its surface.
            surf_ok = hit & lit
            if go_volume and est.next_scattered is not None and est.next_weight is not None:
                vol_ok = est.next_scattered == 1
                wv = est.next_weight.mean(axis=1)
            else:
                vol_ok = np.zeros(m, bool)
                wv = np.zeros(m, np.float32)
            ws = T.mean(axis=1)
            with np.errstate(invalid="ignore", divide="ignore"):
                pv = np.where(vol_ok & surf_ok, wv / (wv + ws), vol_ok.astype(np.float32))
            pv = np.nan_to_num(pv, nan=0.5).astype(np.float32)
            u = rng.random(m, dtype=np.float32)
            to_volume = vol_ok & (u < pv)
            to_surface = surf_ok & ~to_volume & (ws > 0.0)
            parts = []
            if to_surface.any():
                parts.append(self._surface(scene, si, R, bsdf_ctx, to_surface, width, pid, thr,
                                           T, np.float32(1.0) - pv, tm, seed, L, rng, depth))
            if to_volume.any() and est.next_org is not None and est.next_dir is not None \
                    and est.next_weight is not None and est.next_seed is not None:
                k = np.flatnonzero(to_volume)
                vthr = thr[k] * est.next_weight[k] / pv[k, None]
                parts.append((pid[k], est.next_org[k], est.next_dir[k], vthr,
                              np.full(k.size, 2, np.int8), np.zeros((k.size, 3), np.float32),
                              np.zeros(k.size, np.float32), np.zeros(k.size, bool),
                              est.next_seed[k]))
            del si, R
            depth += 1
            if not parts:
                break
            pid, o, d, thr, kind, prev_p, prev_pdf, prev_delta, seed = (
                np.concatenate([p[j] for p in parts]) for j in range(9))
            # Russian roulette on the throughput, from rr_depth on.
            if depth >= s.rr_depth and pid.size:
                q = np.minimum(thr.max(axis=1), np.float32(0.95))
                survive = rng.random(pid.size, dtype=np.float32) < q
                thr = thr / np.where(q > 0.0, q, 1.0)[:, None]
                keep = survive & (q > 0.0)
                pid, o, d, thr, kind, prev_p, prev_pdf, prev_delta, seed = (
                    a[keep] for a in (pid, o, d, thr, kind, prev_p, prev_pdf, prev_delta, seed))
        return L

    def _surface(self, scene: Any, si: Any, R: Any, bsdf_ctx: Any, active: npt.NDArray[np.bool_],
                 width: int, pid: npt.NDArray[Any], thr: F32, T: F32, share: F32, tm: F32,
                 seed: npt.NDArray[np.uint64], L: F32, rng: np.random.Generator,
                 depth: int) -> tuple[Any, ...]:
        """The surface vertex of the paths that continue there: Mitsuba's
        emitter sample with visibility, through the volumes by
        dc_transmittance_batch, MIS with the BSDF; then a BSDF sample. All
        of Mitsuba's outputs are evaluated together, in one kernel."""
        mi, dr = _mitsuba()
        m = pid.size
        mask = mi.Bool(_pad(active, width, False))
        w = thr * T / np.where(share > 0.0, share, 1.0)[:, None]
        bsdf = si.bsdf(R)
        ds, em_w = scene.sample_emitter_direction(
            si, mi.Point2f(rng.random((2, width), dtype=np.float32)), True, mask)
        f, bsdf_pdf = bsdf.eval_pdf(bsdf_ctx, si, si.to_local(ds.d), mask)
        infinite = mi.has_flag(ds.emitter.flags(), mi.EmitterFlags.Infinite)
        bs, bw = bsdf.sample(bsdf_ctx, si, mi.Float(rng.random(width, dtype=np.float32)),
                             mi.Point2f(rng.random((2, width), dtype=np.float32)), mask)
        spawn = si.spawn_ray(si.to_world(bs.wo))
        delta_b = mi.has_flag(bs.sampled_type, mi.BSDFFlags.Delta)
        dr.eval(ds, em_w, f, bsdf_pdf, infinite, bs, bw, spawn, delta_b)
        delta = self._np1(ds.delta)[:m].astype(bool)
        mis = np.where(delta, 1.0, _power(self._np1(ds.pdf)[:m].astype(np.float32),
                                          self._np1(bsdf_pdf)[:m].astype(np.float32)))
        direct = self._np3(em_w)[:m] * self._np3(f)[:m] * mis[:, None].astype(np.float32)
        lit = active & (direct.max(axis=1) > 0.0)
        p = self._np3(si.p)[:m]
        if lit.any():
            k = np.flatnonzero(lit)
            dist = np.where(self._np1(infinite)[:m][k].astype(bool), np.float32(np.inf),
                            self._np1(ds.dist)[:m][k].astype(np.float32)).astype(np.float32)
            Ts = self.ctx.transmittance(
                org=p[k], dir=self._np3(ds.d)[:m][k], tmin=0.0, tmax=dist, time=tm[k],
                seed=_hash64(seed[k] ^ np.uint64(0x5A5A0000 + depth)),
                options=MarchOptions(step_rate=self.settings.shadow_step_rate,
                                     transmittance=TransmittanceMethod.RATIO_TRACKING
                                     if self.settings.estimator == "reference"
                                     else TransmittanceMethod.MARCH))
            L[pid[k]] += w[k] * direct[k] * Ts
        bw_np = self._np3(bw)[:m]
        pdf = self._np1(bs.pdf)[:m].astype(np.float32)
        keep = active & (bw_np.max(axis=1) > 0.0) & (pdf > 0.0)
        k = np.flatnonzero(keep)
        return (pid[k], self._np3(spawn.o)[:m][k], self._np3(spawn.d)[:m][k], w[k] * bw_np[k],
                np.full(k.size, 1, np.int8), p[k], pdf[k],
                self._np1(delta_b)[:m][k].astype(bool),
                _hash64(seed[k] ^ np.uint64(0xB5DF0000 + depth)))


def _settings_of(props: Any) -> Settings:
    s = Settings()
    for key, kind in _SETTING_TYPES.items():
        if key in props:
            setattr(s, key, kind(props[key]))
    return s


_REGISTERED: set[str] = set()


def register() -> None:
    """Register the integrator ``decoupled`` with Mitsuba for the variant
    in use (call it after mitsuba.set_variant). Its properties: the
    :class:`Settings` fields, ``volumes`` (the JSON of a dcrender scene's
    volumes, inline or a file name; :func:`integrator` writes it) and
    ``plugin_path``."""
    mi, _ = _mitsuba()
    variant = check_variant()
    if variant in _REGISTERED:
        return

    base: Any = mi.SamplingIntegrator

    class DecoupledIntegrator(base):  # type: ignore[misc]
        """Mitsuba's integrator ``decoupled`` (see the module's text)."""

        def __init__(self, props: Any) -> None:
            super().__init__(props)
            check_variant()
            text = str(props["volumes"]) if "volumes" in props else "[]"
            plugin_path = str(props["plugin_path"]) if "plugin_path" in props \
                else None
            self.renderer = Renderer(volumes_from_json(text), _settings_of(props), plugin_path)

        def render(self, scene: Any, sensor: Any = 0, seed: int = 0, spp: int = 0,
                   develop: bool = True, evaluate: bool = True) -> Any:
            if isinstance(sensor, int):
                sensor = scene.sensors()[sensor]
            return self.renderer.render(scene, sensor, int(seed), int(spp))

        def to_string(self) -> str:
            return f"DecoupledIntegrator[{self.renderer.settings}]"

    mi.register_integrator("decoupled", lambda props: DecoupledIntegrator(props))
    _REGISTERED.add(variant)


def integrator(volumes: Sequence[Volume], plugin_path: str | None = None,
               **settings: Any) -> dict[str, Any]:
    """The scene-dict entry of the integrator ``decoupled`` with these
    volumes and :class:`Settings` (keywords), for mitsuba.load_dict."""
    for key in settings:
        if key not in _SETTING_TYPES:
            raise TypeError(f"unknown setting '{key}' (known: {', '.join(_SETTING_TYPES)})")
    d: dict[str, Any] = {"type": "decoupled",
                         "volumes": json.dumps([v.to_json() for v in volumes])}
    if plugin_path is not None:
        d["plugin_path"] = plugin_path
    d.update(settings)
    return d


# -- the same media for Mitsuba's own volume path tracer ------------------------

def reference_media(volume: Volume, resolution: int = 64, plugin_path: str | None = None,
                    bounds: tuple[Sequence[float], Sequence[float]] | None = None
                    ) -> dict[str, Any]:
    """A Mitsuba shape (a cube with a null BSDF) whose interior is the same
    medium as ``volume``, for Mitsuba's volpath: the homogeneous shader as
    Mitsuba's homogeneous medium, any other shader sampled at the voxel
    centres of a grid (``resolution`` voxels along the box's longest side)
    into gridvolumes of sigma_t and albedo (3 channels; empty voxels get
    the medium's mean albedo, since Mitsuba interpolates the two grids
    apart), with the shader's HG g (its value at the densest voxel)."""
    mi, _ = _mitsuba()
    m = volume.matrix()
    with ShaderSampler(volume.shader if volume.shader else Path(volume.plugin or "").stem,
                       plugin_path=plugin_path, **dict(volume.params)) as sampler:
        lo, hi = (np.asarray(b, dtype=np.float64) for b in
                  (bounds if bounds is not None else sampler.bounds()))
        box = mi.ScalarTransform4f(m.tolist()) @ \
            mi.ScalarTransform4f().translate(((lo + hi) / 2).tolist()) @ \
            mi.ScalarTransform4f().scale(((hi - lo) / 2).tolist())
        medium: dict[str, Any]
        if volume.shader == "homogeneous":
            c = sampler.sample(((lo + hi) / 2).reshape(1, 3))
            st = c.sigma_s[0] + c.sigma_a[0]
            medium = {"type": "homogeneous",
                      "sigma_t": {"type": "rgb", "value": st.tolist()},
                      "albedo": {"type": "rgb", "value":
                                 np.where(st > 0, c.sigma_s[0] / np.where(st > 0, st, 1), 0)
                                 .tolist()},
                      "phase": {"type": "hg", "g": float(c.g[0])}}
        else:
            ext = hi - lo
            shape = tuple(max(2, int(round(resolution * ext[k] / ext.max()))) for k in range(3))
            pts = lattice(lo, hi, (shape[0], shape[1], shape[2]))
            c = sampler.sample(pts.reshape(-1, 3))
            st = c.sigma_s + c.sigma_a
            # The albedo of empty voxels is the medium's mean albedo, not 0:
            # Mitsuba interpolates the albedo grid apart from sigma_t's, and
            # zeros there would darken every voxel at the medium's edge.
            full = st.mean(axis=1) > 0
            with np.errstate(invalid="ignore", divide="ignore"):
                albedo = np.where(st > 0, c.sigma_s / np.where(st > 0, st, 1), 0.0)
            if full.any():
                albedo[~full] = albedo[full].mean(axis=0)
            dense = int(np.argmax(st.mean(axis=1)))
            grid = (shape[2], shape[1], shape[0], 3)
            unit = mi.ScalarTransform4f(m.tolist()) @ \
                mi.ScalarTransform4f().translate(lo.tolist()) @ \
                mi.ScalarTransform4f().scale(ext.tolist())
            medium = {"type": "heterogeneous",
                      "sigma_t": {"type": "gridvolume",
                                  "grid": mi.VolumeGrid(st.reshape(grid).astype(np.float32)),
                                  "to_world": unit, "filter_type": "trilinear"},
                      "albedo": {"type": "gridvolume",
                                 "grid": mi.VolumeGrid(albedo.reshape(grid).astype(np.float32)),
                                 "to_world": unit, "filter_type": "trilinear"},
                      "phase": {"type": "hg", "g": float(c.g[dense])},
                      "scale": 1.0}
    return {"type": "cube", "to_world": box, "bsdf": {"type": "null"}, "interior": medium}

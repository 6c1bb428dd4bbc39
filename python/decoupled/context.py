"""Contexts and volumes (dc_context, dc_volume), shader metadata as dcinfo
shows it, and the batch calls (dc_*_batch) over numpy arrays."""

from __future__ import annotations

import contextlib
import os
import threading
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Mapping, Sequence, Union

import numpy as np
import numpy.typing as npt

from ._decoupled import ffi, lib
from .errors import Error, Status, c_message, check
from .lights import Light, LightChoice, LightSet
from .options import EstimateOptions, MarchOptions, PathOptions, RayType
from .rays import AOVS_DTYPE, RayBatch

ParamValue = Union[float, int, bool, str, Sequence[float], Sequence[int], Sequence[str]]

_TYPE_NAMES = {1: "float", 2: "int", 3: "color", 4: "vector", 5: "point", 6: "string"}


def default_plugin_path() -> str:
    """The plugin folder the extension was built with (the library tree's
    build/plugins, or pkg-config's plugindir); "" if none."""
    return str(ffi.string(lib.dcpy_plugin_dir()).decode())


def version() -> str:
    """The version of the linked library ("0.3.0")."""
    return str(ffi.string(lib.dc_version_string()).decode())


@dataclass(frozen=True)
class ParamInfo:
    """One parameter of a shader (dc_param_desc)."""

    name: str
    type: str                 # "float", "int", "color", "vector", "point", "string"
    array_length: int         # 0: a scalar
    default: Any
    min: float | None
    max: float | None
    help: str
    label: str
    widget: str
    page: str


@dataclass(frozen=True)
class ShaderInfo:
    """A shader's metadata (dc_shader_desc), and its plugin's."""

    name: str
    help: str
    thread_unsafe: bool
    params: tuple[ParamInfo, ...]
    plugin: str               # the plugin's name ("" for built-in shaders)
    plugin_version: str
    plugin_file: str          # the file it was loaded from ("" for built-in shaders)

    def param(self, name: str) -> ParamInfo:
        """The parameter called name (KeyError if none)."""
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(f"shader '{self.name}' has no parameter '{name}'")


def _text(ptr: Any) -> str:
    return c_message(ptr)


def _default(p: Any) -> Any:
    v = p.default_value
    kind = int(p.type)
    if kind == lib.DC_PARAM_FLOAT:
        return float(v.f[0])
    if kind == lib.DC_PARAM_INT:
        return int(v.i)
    if kind == lib.DC_PARAM_STRING:
        return _text(v.s)
    return (float(v.f[0]), float(v.f[1]), float(v.f[2]))


def _shader_info(desc: Any, plugin: Any) -> ShaderInfo:
    params = []
    for k in range(desc.param_count):
        p = desc.params[k]
        params.append(ParamInfo(
            name=_text(p.name), type=_TYPE_NAMES.get(int(p.type), "unknown"),
            array_length=int(p.array_length), default=_default(p),
            min=float(p.min) if p.flags & lib.DC_PARAM_HAS_MIN else None,
            max=float(p.max) if p.flags & lib.DC_PARAM_HAS_MAX else None,
            help=_text(p.help), label=_text(p.label), widget=_text(p.widget),
            page=_text(p.page)))
    pname = pversion = pfile = ""
    if plugin is not None:
        pd = lib.dc_plugin_desc_get(plugin)
        pname, pversion = _text(pd.name), _text(pd.version)
        pfile = _text(lib.dc_plugin_path(plugin))
    return ShaderInfo(name=_text(desc.name), help=_text(desc.help),
                      thread_unsafe=bool(desc.flags & lib.DC_SHADER_THREAD_UNSAFE),
                      params=tuple(params), plugin=pname, plugin_version=pversion,
                      plugin_file=pfile)


def shader_info(name: str, plugin_path: str | Sequence[str] | None = None) -> ShaderInfo:
    """The metadata of a shader, as dcinfo prints it: a built-in shader
    ("homogeneous"), a plugin name looked up on the plugin path ("vdb"), or
    a plugin file ("path/to/noise.so", its only or first shader)."""
    with Context(plugin_path=plugin_path) as ctx:
        return ctx.shader_info(name)


#: A host's batched occlusion (dc_occluded_batch_fn): given the (n, 3)
#: origins and unit directions, the (n,) distances (inf toward distant and
#: environment lights) and times of a chunk's shadow queries, float32 views
#: of the library's arrays valid during the call, it returns n truth values
#: (a bool or uint8 array): True where a surface lies on org + t dir for t in
#: (0, distance).
OccludedBatch = Callable[[npt.NDArray[np.float32], npt.NDArray[np.float32],
                          npt.NDArray[np.float32], npt.NDArray[np.float32]], npt.ArrayLike]


class _Occlusion:
    """The callable behind one batch's dcpy_occluded_batch handle, and the
    first exception it raised (re-raised once the batch is over)."""

    def __init__(self, fn: OccludedBatch) -> None:
        self.fn = fn
        self.error: BaseException | None = None
        self.calls = 0
        self.queries = 0


@ffi.def_extern()  # type: ignore[misc]  # (cffi's decorator is untyped)
def dcpy_occluded_batch(user: Any, n: int, org: Any, dir: Any, distance: Any, time: Any,
                        blocked: Any) -> None:
    """The extern "Python" dc_occluded_batch_fn: one Python call per chunk
    of rays answers every shadow query of the chunk (the GIL is taken for
    this call only). Exceptions are kept for the batch to raise; their
    queries count as blocked."""
    occ: _Occlusion = ffi.from_handle(user)
    out = np.frombuffer(ffi.buffer(blocked, n), dtype=np.uint8)
    if occ.error is not None:
        out[:] = 1
        return
    try:
        o = np.frombuffer(ffi.buffer(org, 12 * n), dtype=np.float32).reshape(n, 3)
        d = np.frombuffer(ffi.buffer(dir, 12 * n), dtype=np.float32).reshape(n, 3)
        dist = np.frombuffer(ffi.buffer(distance, 4 * n), dtype=np.float32)
        t = np.frombuffer(ffi.buffer(time, 4 * n), dtype=np.float32)
        answer = np.asarray(occ.fn(o, d, dist, t)).reshape(-1)
        if answer.shape != (n,):
            raise ValueError(f"the occlusion callback answered {answer.shape[0]} queries of {n}")
        out[:] = answer.astype(bool)
        occ.calls += 1
        occ.queries += n
    except BaseException as e:  # kept for the batch; C cannot unwind Python
        occ.error = e
        out[:] = 1


@dataclass
class EstimateResult:
    """What a batch of estimates or volume paths returns: (n, 3) float32
    radiance and transmittance, the (n,) dc_status of each ray, and the
    AOVs (an array of :data:`AOVS_DTYPE`) when asked for. With
    ``continuation=True`` (:meth:`Context.estimate`) also each ray's
    continuation, as dc_volume_path's first bounce draws it (the
    dc_batch_out next_* outputs): ``next_scattered`` (n,) int32 (1: it
    scatters), the next ray's ``next_org`` and unit ``next_dir`` (n, 3),
    its ``next_weight`` (n, 3; scatter times phase over pdf) and
    ``next_seed`` (n,) uint64."""

    radiance: npt.NDArray[np.float32]
    transmittance: npt.NDArray[np.float32]
    status: npt.NDArray[np.int32]
    aovs: npt.NDArray[np.void] | None = None
    next_scattered: npt.NDArray[np.int32] | None = None
    next_org: npt.NDArray[np.float32] | None = None
    next_dir: npt.NDArray[np.float32] | None = None
    next_weight: npt.NDArray[np.float32] | None = None
    next_seed: npt.NDArray[np.uint64] | None = None


@dataclass
class FreeFlightResult:
    """What a batch of free flights returns: the (n,) events (:class:`Event`
    values), their distances t, the (n, 3) weights and each ray's status."""

    event: npt.NDArray[np.int32]
    t: npt.NDArray[np.float32]
    weight: npt.NDArray[np.float32]
    status: npt.NDArray[np.int32]


def _out3(n: int, given: npt.NDArray[np.float32] | None, name: str) -> npt.NDArray[np.float32]:
    if given is None:
        return np.empty((n, 3), dtype=np.float32)
    if given.shape != (n, 3) or given.dtype != np.float32 or given.strides[1] != 4:
        raise ValueError(f"{name}: expected a float32 array of shape ({n}, 3) whose rows are "
                         f"packed, got {given.dtype} {given.shape}")
    return given


def _ptr(a: np.ndarray[Any, Any], ctype: str) -> Any:
    return ffi.cast(ctype, a.ctypes.data)


RaysLike = Union[npt.ArrayLike, RayBatch]


class Volume:
    """One shader instance of a context (dc_volume): parameters by name,
    transform, motion and visibility. Made by :meth:`Context.volume`."""

    def __init__(self, context: Context, handle: Any, shader: ShaderInfo, name: str) -> None:
        self.context = context
        self.handle = handle
        self.shader = shader
        self.name = name

    def _check(self, status: int) -> None:
        check(status, c_message(lib.dc_context_last_error_message(self.context.handle)))

    def set(self, **params: ParamValue) -> Volume:
        """Set parameters by keyword, converted to the types the shader
        declares (floats, ints, colours and vectors as 3 numbers, strings;
        arrays as sequences of their length). Returns the volume."""
        for key, value in params.items():
            self.set_param(key, value)
        return self

    def set_param(self, name: str, value: ParamValue) -> None:
        """Set one parameter (see :meth:`set`)."""
        self.context._editable()
        try:
            p = self.shader.param(name)
        except KeyError:
            p = None
        if p is None:  # the library names the shader and the parameter
            self._check(lib.dc_volume_set_param(self.handle, name.encode(), 1,
                                                ffi.new("float *", 0.0), 1))
            return
        count = max(1, p.array_length)
        values: list[Any] = list(value) if p.array_length and isinstance(value, Sequence) \
            and not isinstance(value, str) else [value]
        kind = {"float": 1, "int": 2, "color": 3, "vector": 4, "point": 5, "string": 6}[p.type]
        keep: list[Any] = []
        if p.type == "float":
            data = ffi.new("float[]", [float(v) for v in values])
        elif p.type == "int":
            data = ffi.new("int32_t[]", [int(v) for v in values])
        elif p.type == "string":
            if not all(isinstance(v, str) for v in values):
                raise TypeError(f"{self.shader.name}.{name}: expected a string")
            keep = [ffi.new("char[]", os.fsencode(v)) for v in values]
            data = ffi.new("const char *[]", keep)
        else:
            triples = values
            flat = []
            for t in triples:
                t3 = list(t)
                if len(t3) != 3:
                    raise ValueError(f"{self.shader.name}.{name}: expected 3 numbers, got "
                                     f"{len(t3)}")
                flat += [float(x) for x in t3]
            data = ffi.new("float[]", flat)
        if len(values) != count:
            raise ValueError(f"{self.shader.name}.{name}: expected {count} values, got "
                             f"{len(values)}")
        self._check(lib.dc_volume_set_param(self.handle, name.encode(), kind, data, count))

    def set_transform(self, matrix: npt.ArrayLike) -> None:
        """Object-to-world affine transform, a row-major 4x4 matrix."""
        self.context._editable()
        m = np.asarray(matrix, dtype=np.float32).reshape(16)
        self._check(lib.dc_volume_set_transform(self.handle, ffi.new("float[16]", m.tolist())))

    def set_motion(self, times: Sequence[float], matrices: npt.ArrayLike) -> None:
        """Transforms at increasing shutter times (count 4x4 matrices)."""
        self.context._editable()
        m = np.asarray(matrices, dtype=np.float32).reshape(-1)
        self._check(lib.dc_volume_set_motion(self.handle, len(times),
                                             ffi.new("float[]", [float(t) for t in times]),
                                             ffi.new("float[]", m.tolist())))

    def set_visibility(self, camera: bool = True, shadow: bool = True,
                       indirect: bool = True) -> None:
        """Which rays see the volume."""
        self.context._editable()
        flags = (lib.DC_VISIBLE_CAMERA if camera else 0) | \
            (lib.DC_VISIBLE_SHADOW if shadow else 0) | (lib.DC_VISIBLE_INDIRECT if indirect else 0)
        self._check(lib.dc_volume_set_visibility(self.handle, flags))


class Context:
    """A dc_context: plugins, volumes and, once committed, the batch calls.

    ``plugin_path``: folders searched for shader plugins (a colon-separated
    string or a sequence) before ``$DC_PLUGIN_PATH``; None: the folder the
    extension was built with (:func:`default_plugin_path`). ``threads``:
    the default threads of the batch calls (None: every core; 1: the
    calling thread alone). Use it as a context manager, or call
    :meth:`close`; the volumes, light sets and workers go with it.
    """

    def __init__(self, plugin_path: str | Sequence[str] | None = None, *,
                 builtins: bool = True, threads: int | None = None) -> None:
        if plugin_path is None:
            plugin_path = default_plugin_path()
        elif not isinstance(plugin_path, str):
            plugin_path = ":".join(str(p) for p in plugin_path)
        self.plugin_path = plugin_path
        self.threads = threads if threads is not None else min(os.cpu_count() or 1, 256)
        self._path = ffi.new("char[]", plugin_path.encode())
        desc = ffi.new("dc_context_desc *")
        lib.dc_context_desc_init_size(desc, ffi.sizeof("dc_context_desc"))
        message = ffi.new("dcpy_message *")
        desc.error_fn = ffi.addressof(lib, "dcpy_keep_message")
        desc.error_user = message
        desc.plugin_path = self._path if plugin_path else ffi.NULL
        desc.flags = 0 if builtins else lib.DC_CONTEXT_NO_BUILTINS
        out = ffi.new("dc_context **")
        check(lib.dc_context_create(desc, out), ffi.string(message.text))
        self._handle: Any = out[0]
        lib.dc_context_set_error_callback(self._handle, ffi.NULL, ffi.NULL)
        self._owned: list[LightSet] = []
        self._idle: dict[int, list[Any]] = {}
        self._lock = threading.Lock()
        self.volumes: list[Volume] = []

    # -- life cycle ---------------------------------------------------------

    @property
    def handle(self) -> Any:
        """The dc_context * (Error once closed)."""
        if self._handle is None:
            raise Error(Status.INVALID_OPERATION, "the context is closed")
        return self._handle

    def close(self) -> None:
        """Free the workers, the light sets and the context."""
        if self._handle is None:
            return
        with self._lock:
            for pool in self._idle.values():
                for w in pool:
                    lib.dc_workers_destroy(w)
            self._idle.clear()
        for ls in self._owned:
            ls.close()
        lib.dc_context_destroy(self._handle)
        self._handle = None

    def __enter__(self) -> Context:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter shutdown: the module may be gone
            pass

    def _adopt(self, lights: LightSet) -> None:
        self._owned.append(lights)

    def _message(self) -> str:
        return c_message(lib.dc_context_last_error_message(self.handle))

    def _editable(self) -> None:
        if self.committed:
            raise Error(Status.INVALID_OPERATION, "the context is committed: volumes can no "
                        "longer be added or changed")

    @property
    def committed(self) -> bool:
        """Whether :meth:`commit` has run."""
        return bool(lib.dc_context_is_committed(self.handle))

    def commit(self) -> Context:
        """Run every shader's init and freeze the context (read-only and
        shared by every thread afterwards). Returns the context."""
        check(lib.dc_context_commit(self.handle), self._message())
        return self

    def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The world box around every volume (committed contexts)."""
        lo, hi = ffi.new("float[3]"), ffi.new("float[3]")
        check(lib.dc_context_bounds(self.handle, lo, hi), self._message())
        return (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2])

    # -- plugins, shaders, volumes -----------------------------------------

    def load_plugin(self, path_or_name: str) -> list[ShaderInfo]:
        """Load a plugin (a file, or a name on the plugin path) and return
        its shaders."""
        out = ffi.new("dc_plugin **")
        check(lib.dc_context_load_plugin(self.handle, os.fsencode(path_or_name), out),
              self._message())
        pd = lib.dc_plugin_desc_get(out[0])
        return [_shader_info(pd.shaders[k], out[0]) for k in range(pd.shader_count)]

    def shader_info(self, name: str) -> ShaderInfo:
        """A registered shader's metadata; a plugin name or file is loaded
        first when no shader of that name is registered."""
        desc = lib.dc_context_find_shader(self.handle, name.encode())
        if desc != ffi.NULL:
            return _shader_info(desc, None)
        shaders = self.load_plugin(name)
        for s in shaders:
            if s.name == os.path.splitext(os.path.basename(name))[0]:
                return s
        if not shaders:
            raise Error(Status.INVALID_ARGUMENT, f"plugin '{name}' has no shaders")
        return shaders[0]

    def volume(self, shader: str, name: str | None = None, *,
               transform: npt.ArrayLike | None = None,
               visibility: Mapping[str, bool] | None = None, **params: ParamValue) -> Volume:
        """A new volume of the shader (a built-in one, or NAME.so on the
        plugin path), its parameters given as keywords:
        ``ctx.volume("vdb", filename="cloud.vdb", density_scale=0.5)``."""
        self._editable()
        out = ffi.new("dc_volume **")
        check(lib.dc_volume_create(self.handle, shader.encode(), out), self._message())
        desc = lib.dc_context_find_shader(self.handle, shader.encode())
        vol = Volume(self, out[0], _shader_info(desc, None),
                     name or f"volume {len(self.volumes)}")
        if name is not None:
            check(lib.dc_volume_set_name(out[0], name.encode()), self._message())
        vol.set(**params)
        if transform is not None:
            vol.set_transform(transform)
        if visibility is not None:
            vol.set_visibility(**visibility)
        self.volumes.append(vol)
        return vol

    def lights(self, lights: Sequence[Light], choice: LightChoice = LightChoice.RECEIVED,
               mis: bool = True, scene_radius: float = 0.0) -> LightSet:
        """A light set of this context (freed with it)."""
        return LightSet(self, lights, choice=choice, mis=mis, scene_radius=scene_radius)

    # -- batches ------------------------------------------------------------

    @contextlib.contextmanager
    def _workers(self, threads: int | None) -> Iterator[Any]:
        """A dc_workers of this many threads, from the idle ones or new."""
        n = self.threads if threads is None else threads
        with self._lock:
            pool = self._idle.setdefault(n, [])
            w = pool.pop() if pool else None
        if w is None:
            out = ffi.new("dc_workers **")
            check(lib.dc_workers_create(self.handle, n, out), self._message())
            w = out[0]
        try:
            yield w
        finally:
            with self._lock:
                if self._handle is not None:
                    self._idle.setdefault(n, []).append(w)
                else:
                    lib.dc_workers_destroy(w)

    @staticmethod
    def _batch(rays: RaysLike | None, kw: dict[str, Any]) -> RayBatch:
        if isinstance(rays, RayBatch):
            return rays
        return RayBatch(rays, **kw) if rays is not None else RayBatch(**kw)

    @staticmethod
    def _out(n: int) -> tuple[Any, npt.NDArray[np.int32]]:
        out = ffi.new("dc_batch_out *")
        out.struct_size = ffi.sizeof("dc_batch_out")
        status = np.zeros(n, dtype=np.int32)
        out.status = _ptr(status, "dc_status *")
        out.status_stride = 4
        return out, status

    def _finish(self, w: Any, status_code: int, status: npt.NDArray[np.int32],
                check_rays: bool) -> None:
        if status_code != lib.DC_OK and check_rays:
            bad = np.flatnonzero(status)
            ray = int(bad[0]) if bad.size else None
            check(status_code, c_message(lib.dc_workers_last_error_message(w)), ray)

    def estimate(self, rays: RaysLike | None = None, options: EstimateOptions | None = None, *,
                 aovs: bool = False, threads: int | None = None, check: bool = True,
                 radiance: npt.NDArray[np.float32] | None = None,
                 transmittance: npt.NDArray[np.float32] | None = None,
                 occluded: OccludedBatch | None = None, continuation: bool = False,
                 **ray_arrays: Any) -> EstimateResult:
        """dc_estimate_batch: single scattering and emission along every ray.

        ``rays``: an array of :data:`RAY_DTYPE`, or give ``org=``, ``dir=``
        (and ``tmin``, ``tmax``, ``time``, ``seed`` / ``seed_base``) as
        arrays or scalars; float32 arrays are read in place. ``radiance`` /
        ``transmittance``: (n, 3) float32 arrays to write into (None: new).
        A failed ray raises :class:`Error` with the library's message unless
        ``check`` is False (then read ``result.status``). The GIL is
        released for the whole batch.

        ``occluded``: the host's surfaces for the shadow rays of the
        options' light set (:data:`OccludedBatch`), asked once per chunk of
        64 rays and worker with every light sample of the chunk (the GIL
        is taken for that call only; an exception it raises is raised
        here once the batch is over). None: the light set's own
        occlusion (none from Python). ``continuation``: also draw each
        ray's continuation (the result's ``next_*`` arrays), for hosts
        that run the path loop themselves, wavefront by wavefront."""
        b = self._batch(rays, ray_arrays)
        keep: list[Any] = []
        opt = (options or EstimateOptions()).to_c(keep)
        out, status = self._out(b.count)
        res = EstimateResult(_out3(b.count, radiance, "radiance"),
                             _out3(b.count, transmittance, "transmittance"), status)
        self._fill_results(out, res, aovs)
        if continuation:
            n = b.count
            res.next_scattered = np.zeros(n, dtype=np.int32)
            res.next_org = np.zeros((n, 3), dtype=np.float32)
            res.next_dir = np.zeros((n, 3), dtype=np.float32)
            res.next_weight = np.zeros((n, 3), dtype=np.float32)
            res.next_seed = np.zeros(n, dtype=np.uint64)
            out.next_scattered, out.next_scattered_stride = \
                _ptr(res.next_scattered, "int32_t *"), 4
            out.next_org, out.next_org_stride = _ptr(res.next_org, "float *"), 12
            out.next_dir, out.next_dir_stride = _ptr(res.next_dir, "float *"), 12
            out.next_weight, out.next_weight_stride = _ptr(res.next_weight, "float *"), 12
            out.next_seed, out.next_seed_stride = _ptr(res.next_seed, "uint64_t *"), 8
        occ = _Occlusion(occluded) if occluded is not None else None
        handle = ffi.new_handle(occ) if occ is not None else ffi.NULL
        fn = lib.dcpy_occluded_batch if occ is not None else ffi.NULL
        with self._workers(threads) as w:
            st = lib.dc_estimate_batch(w, b.c, opt, fn, handle, out)
            if occ is not None and occ.error is not None:
                raise occ.error
            self._finish(w, st, status, check)
        return res

    def volume_path(self, rays: RaysLike | None = None, options: PathOptions | None = None, *,
                    aovs: bool = False, threads: int | None = None, check: bool = True,
                    radiance: npt.NDArray[np.float32] | None = None,
                    transmittance: npt.NDArray[np.float32] | None = None,
                    **ray_arrays: Any) -> EstimateResult:
        """dc_volume_path_batch: every order of scattering the options ask
        for along every ray (arguments as :meth:`estimate`)."""
        b = self._batch(rays, ray_arrays)
        keep: list[Any] = []
        opt = (options or PathOptions()).to_c(keep)
        out, status = self._out(b.count)
        res = EstimateResult(_out3(b.count, radiance, "radiance"),
                             _out3(b.count, transmittance, "transmittance"), status)
        self._fill_results(out, res, aovs)
        with self._workers(threads) as w:
            st = lib.dc_volume_path_batch(w, b.c, opt, ffi.NULL, ffi.NULL, out)
            self._finish(w, st, status, check)
        return res

    @staticmethod
    def _fill_results(out: Any, res: EstimateResult, aovs: bool) -> None:
        out.radiance = _ptr(res.radiance, "float *")
        out.radiance_stride = res.radiance.strides[0]
        out.transmittance = _ptr(res.transmittance, "float *")
        out.transmittance_stride = res.transmittance.strides[0]
        if aovs:
            a = np.zeros(res.radiance.shape[0], dtype=AOVS_DTYPE)
            a["struct_size"] = AOVS_DTYPE.itemsize
            res.aovs = a
            out.aovs = _ptr(a, "dc_aovs *")
            out.aovs_stride = AOVS_DTYPE.itemsize

    def transmittance(self, rays: RaysLike | None = None, options: MarchOptions | None = None, *,
                      threads: int | None = None, check: bool = True,
                      out: npt.NDArray[np.float32] | None = None,
                      status: npt.NDArray[np.int32] | None = None,
                      **ray_arrays: Any) -> npt.NDArray[np.float32]:
        """dc_transmittance_batch: the (n, 3) transmittance of the volumes
        that cast shadows from tmin to tmax of every ray. ``status``: an
        (n,) int32 array to receive each ray's status (with check=False)."""
        b = self._batch(rays, ray_arrays)
        opt = (options or MarchOptions()).to_c()
        c_out, st_array = self._out(b.count)
        if status is not None:
            if status.shape != (b.count,) or status.dtype != np.int32:
                raise ValueError(f"status: expected an int32 array of shape ({b.count},)")
            st_array = status
            c_out.status = _ptr(status, "dc_status *")
            c_out.status_stride = status.strides[0]
        result = _out3(b.count, out, "out")
        c_out.transmittance = _ptr(result, "float *")
        c_out.transmittance_stride = result.strides[0]
        with self._workers(threads) as w:
            st = lib.dc_transmittance_batch(w, b.c, opt, c_out)
            self._finish(w, st, st_array, check)
        return result

    def free_flight(self, rays: RaysLike | None = None, options: MarchOptions | None = None, *,
                    ray_type: RayType = RayType.CAMERA,
                    history: npt.ArrayLike | None = None, threads: int | None = None,
                    check: bool = True, **ray_arrays: Any) -> FreeFlightResult:
        """dc_free_flight_batch: each ray's first real collision by delta
        (spectral) tracking; ``history``: the paths' throughput so far,
        (n, 3) or (3,) for all (None: 1)."""
        b = self._batch(rays, ray_arrays)
        opt = (options or MarchOptions()).to_c()
        c_out, status = self._out(b.count)
        res = FreeFlightResult(np.empty(b.count, dtype=np.int32),
                               np.empty(b.count, dtype=np.float32),
                               np.empty((b.count, 3), dtype=np.float32), status)
        c_out.event, c_out.event_stride = _ptr(res.event, "int32_t *"), 4
        c_out.t, c_out.t_stride = _ptr(res.t, "float *"), 4
        c_out.weight, c_out.weight_stride = _ptr(res.weight, "float *"), 12
        hist, hist_stride = ffi.NULL, 0
        h = None
        if history is not None:
            h = np.ascontiguousarray(history, dtype=np.float32)
            if h.shape == (3,):
                hist_stride = 0
            elif h.shape == (b.count, 3):
                hist_stride = 12
            else:
                raise ValueError(f"history: expected shape (3,) or ({b.count}, 3), got {h.shape}")
            hist = _ptr(h, "float *")
        with self._workers(threads) as w:
            st = lib.dc_free_flight_batch(w, b.c, int(ray_type), opt, hist, hist_stride, c_out)
            self._finish(w, st, status, check)
        del h
        return res

    def counters(self) -> dict[str, int]:
        """The library's work counters summed over this context's idle
        workers (rays, steps, shader_points, shadow_rays, shadow_points,
        sanitized, capped)."""
        total = dict.fromkeys(("rays", "steps", "shader_points", "shadow_rays",
                               "shadow_points", "sanitized", "capped"), 0)
        c = ffi.new("dc_counters *")
        with self._lock:
            pools = [w for pool in self._idle.values() for w in pool]
        for w in pools:
            c.struct_size = ffi.sizeof("dc_counters")
            check(lib.dc_workers_counters(w, c), "dc_workers_counters")
            for k in total:
                total[k] += int(c.capped if k == "capped" else getattr(c.stats, k))
        return total

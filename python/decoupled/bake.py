"""A shader sampled at points, as dcbake samples it: the shader's own
callbacks (init with the parameter values, bounds, eval on batches of
points) called through its descriptor, so that a renderer that needs the
medium as voxels (Mitsuba's gridvolume, for a reference render) gets the
very values the library's marches see at those points."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
import numpy.typing as npt

from ._decoupled import ffi, lib
from .context import Context, ParamValue, ShaderInfo
from .errors import Error, Status, check

_BATCH = 256
_ALIGN = 32  # DC_BATCH_ALIGN


@dataclass
class ShaderSamples:
    """The closure of a shader at n points (object space): (n, 3)
    sigma_s, sigma_a and emission per world unit, (n,) HG g."""

    sigma_s: npt.NDArray[np.float32]
    sigma_a: npt.NDArray[np.float32]
    emission: npt.NDArray[np.float32]
    g: npt.NDArray[np.float32]


def _aligned(n: int) -> npt.NDArray[np.float32]:
    """n float32, the first at a multiple of DC_BATCH_ALIGN bytes."""
    raw = np.zeros(n + _ALIGN // 4, dtype=np.float32)
    skip = (-raw.ctypes.data % _ALIGN) // 4
    return raw[skip:skip + n]


def _values(info: ShaderInfo, params: Mapping[str, ParamValue], keep: list[Any]) -> Any:
    """The init() values of every parameter: its default, or params'."""
    unknown = set(params) - {p.name for p in info.params}
    if unknown:
        raise Error(Status.INVALID_ARGUMENT, f"shader '{info.name}' has no parameter "
                    f"'{sorted(unknown)[0]}' (its parameters: "
                    f"{', '.join(p.name for p in info.params)})")
    ptrs = []
    for p in info.params:
        count = max(1, p.array_length)
        given = params.get(p.name, p.default)
        seq = list(given) if p.array_length and not isinstance(given, str) \
            and isinstance(given, (list, tuple)) else [given] * count
        if p.type == "float":
            data = ffi.new("float[]", [float(v) for v in seq])
        elif p.type == "int":
            data = ffi.new("int32_t[]", [int(v) for v in seq])
        elif p.type == "string":
            strings = [ffi.new("char[]", os.fsencode(str(v))) for v in seq]
            keep.extend(strings)
            data = ffi.new("const char *[]", strings)
        else:
            flat: list[float] = []
            for v in seq:
                t = [float(v)] * 3 if isinstance(v, (int, float)) else [float(x) for x in v]
                if len(t) != 3:
                    raise ValueError(f"{info.name}.{p.name}: expected 3 numbers")
                flat += t
            data = ffi.new("float[]", flat)
        keep.append(data)
        ptrs.append(ffi.cast("void *", data))
    values = ffi.new("void *[]", max(1, len(ptrs)))
    for i, ptr in enumerate(ptrs):
        values[i] = ptr
    keep.append(values)
    return values


class ShaderSampler:
    """One shader instance made by the shader's init() with the given
    parameters, outside any context's volumes; sample it with
    :meth:`sample`, close it with :meth:`close` (or use ``with``)."""

    def __init__(self, shader: str, plugin_path: str | None = None,
                 **params: ParamValue) -> None:
        self._ctx = Context(plugin_path=plugin_path, threads=1)
        self._keep: list[Any] = []
        self._instance: Any = None
        try:
            self.info = self._ctx.shader_info(shader)
            self._desc = lib.dc_context_find_shader(self._ctx.handle, self.info.name.encode())
            if self._desc == ffi.NULL:
                raise Error(Status.INVALID_ARGUMENT, f"no shader '{shader}'")
            abi = (int(lib.DC_ABI_VERSION_MAJOR) << 16) | int(lib.DC_ABI_VERSION_MINOR)
            self._abi = abi
            host = ffi.new("dc_host *")
            host.abi_version = abi
            host.struct_size = ffi.sizeof("dc_host")
            name = ffi.new("char[]", f"{self.info.name} (sampled)".encode())
            instance = ffi.new("void **")
            args = ffi.new("dc_init_args *")
            args.abi_version = abi
            args.struct_size = ffi.sizeof("dc_init_args")
            args.host = host
            args.shader = self._desc
            args.values = ffi.cast("const void *const *", _values(self.info, params, self._keep))
            args.volume_name = name
            args.instance = instance
            self._keep += [host, name, instance, args]
            check(self._desc.init(args), f"{self.info.name}: init() failed with these parameters")
            self._instance = instance[0]
        except BaseException:
            self._ctx.close()
            raise

    def bounds(self) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        """The shader's object-space box (bounds())."""
        lo, hi = ffi.new("float[3]"), ffi.new("float[3]")
        args = ffi.new("dc_bounds_args *")
        args.abi_version = self._abi
        args.struct_size = ffi.sizeof("dc_bounds_args")
        args.instance = self._instance
        args.lower = lo
        args.upper = hi
        check(self._desc.bounds(args), f"{self.info.name}: bounds() failed")
        return (np.array([lo[0], lo[1], lo[2]], dtype=np.float32),
                np.array([hi[0], hi[1], hi[2]], dtype=np.float32))

    def sample(self, points: npt.ArrayLike) -> ShaderSamples:
        """The closure at (n, 3) object-space points, eval() on batches of
        256 (bad values, NaN or negative, read as 0 as the library reads
        them)."""
        p = np.asarray(points, dtype=np.float32).reshape(-1, 3)
        n = p.shape[0]
        out = ShaderSamples(np.zeros((n, 3), np.float32), np.zeros((n, 3), np.float32),
                            np.zeros((n, 3), np.float32), np.zeros(n, np.float32))
        cols = [_aligned(_BATCH) for _ in range(4 + 10)]
        x, y, z, t = cols[:4]
        ss, sa, le, g = cols[4:7], cols[7:10], cols[10:13], cols[13]
        d = ffi.new("float[3]", [1.0, 0.0, 0.0])
        args = ffi.new("dc_eval_args *")
        args.abi_version = self._abi
        args.struct_size = ffi.sizeof("dc_eval_args")
        args.instance = self._instance
        args.px, args.py, args.pz = (ffi.cast("float *", c.ctypes.data) for c in (x, y, z))
        args.t = ffi.cast("float *", t.ctypes.data)
        args.dir = d
        args.time = 0.0
        for c in range(3):
            args.out.sigma_s[c] = ffi.cast("float *", ss[c].ctypes.data)
            args.out.sigma_a[c] = ffi.cast("float *", sa[c].ctypes.data)
            args.out.emission[c] = ffi.cast("float *", le[c].ctypes.data)
        args.out.g = ffi.cast("float *", g.ctypes.data)
        for first in range(0, n, _BATCH):
            m = min(_BATCH, n - first)
            x[:m], y[:m], z[:m] = p[first:first + m].T
            t[:m] = 0.0
            for col in cols[4:]:
                col[:] = 0.0
            args.count = m
            self._desc.eval(args)
            for c in range(3):
                out.sigma_s[first:first + m, c] = ss[c][:m]
                out.sigma_a[first:first + m, c] = sa[c][:m]
                out.emission[first:first + m, c] = le[c][:m]
            out.g[first:first + m] = g[:m]
        for a in (out.sigma_s, out.sigma_a, out.emission):
            np.copyto(a, np.where(a > 0.0, a, 0.0))
        return out

    def close(self) -> None:
        """Release the instance and its context."""
        if self._instance is not None:
            if self._desc.release != ffi.NULL:
                self._desc.release(self._instance)
            self._instance = None
        self._ctx.close()

    def __enter__(self) -> ShaderSampler:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def lattice(lower: npt.ArrayLike, upper: npt.ArrayLike,
            shape: tuple[int, int, int]) -> npt.NDArray[np.float32]:
    """The voxel centres of the box cut into shape = (nx, ny, nz) voxels,
    as an (nz, ny, nx, 3) array (x fastest, as Mitsuba's grids are laid
    out): centre (i + 1/2) / n of each side, as texture lookups place
    voxels."""
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    axes = [lo[k] + (np.arange(shape[k]) + 0.5) / shape[k] * (hi[k] - lo[k]) for k in range(3)]
    zz, yy, xx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return np.stack([xx, yy, zz], axis=-1).astype(np.float32)

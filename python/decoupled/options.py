"""Options of marches, estimates and volume paths as dataclasses. Each
fills its C struct through the library's _init function first, so a field
left at its default here is the library's default (tests/test_options.py
checks that the defaults below are the library's)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

from ._decoupled import ffi, lib

if TYPE_CHECKING:
    from .lights import LightSet


class Estimator(enum.IntEnum):
    """dc_estimator."""

    DECOUPLED = 0
    BRUTE_FORCE = 1
    REFERENCE = 2


class Jitter(enum.IntEnum):
    """dc_jitter: where each step's sample point goes."""

    PER_STEP = 0
    PER_RAY = 1
    MIDPOINT = 2


class RayType(enum.IntEnum):
    """dc_ray_type: the kind of a primary ray (the volumes it sees)."""

    CAMERA = 0
    INDIRECT = 1


class TransmittanceMethod(enum.IntEnum):
    """dc_transmittance_method: how shadow rays estimate transmittance."""

    MARCH = 0
    RATIO_TRACKING = 1
    UNBIASED_MARCH = 2


class DistanceSampling(enum.IntEnum):
    """dc_distance_sampling of the decoupled estimator."""

    SCATTER = 0
    EQUIANGULAR = 1


class Event(enum.IntEnum):
    """dc_event: what a free flight found."""

    ESCAPED = 0
    SCATTERED = 1
    ABSORBED = 2


@dataclass(frozen=True)
class MarchOptions:
    """dc_march_options (and, for estimates, the dc_march_settings of their
    camera and shadow rays: step_rate, jitter, rr_threshold, max_steps)."""

    step_rate: float = 1.0
    jitter: Jitter = Jitter.PER_STEP
    rr_threshold: float = 1e-3
    max_steps: int = 1 << 20
    ray_type: RayType = RayType.CAMERA
    transmittance: TransmittanceMethod = TransmittanceMethod.MARCH
    lod: int = 0

    def to_c(self) -> Any:
        """A new dc_march_options."""
        c = ffi.new("dc_march_options *")
        lib.dc_march_options_init_size(c, ffi.sizeof("dc_march_options"))
        c.step_rate = self.step_rate
        c.jitter = int(self.jitter)
        c.rr_threshold = self.rr_threshold
        c.max_steps = self.max_steps
        c.ray_type = int(self.ray_type)
        c.transmittance = int(self.transmittance)
        c.lod = self.lod
        return c

    def fill_settings(self, s: Any) -> None:
        """Write the frozen dc_march_settings part into s."""
        lib.dc_march_options_init_size(ffi.cast("dc_march_options *", ffi.addressof(s)),
                                       ffi.sizeof("dc_march_settings"))
        s.step_rate = self.step_rate
        s.jitter = int(self.jitter)
        s.rr_threshold = self.rr_threshold
        s.max_steps = self.max_steps


@dataclass(frozen=True)
class EstimateOptions:
    """dc_estimate_options: the estimator, the marches of the camera ray
    (``march``) and of the shadow rays (``shadow``; None: ``march``'s),
    L light samples, the library's lights (a :class:`LightSet`; None:
    emission only) and the rest of the options of the header."""

    estimator: Estimator = Estimator.DECOUPLED
    march: MarchOptions = field(default_factory=MarchOptions)
    shadow: MarchOptions | None = None
    light_samples: int = 1
    lights: LightSet | None = None
    distance_sampling: DistanceSampling = DistanceSampling.SCATTER
    ray_type: RayType = RayType.CAMERA
    shadow_transmittance: TransmittanceMethod = TransmittanceMethod.MARCH
    max_points: int = 1 << 24
    guide_points: int = 0
    guide_step_rate: float = 0.25
    lod: int = 0

    def to_c(self, keep: list[Any]) -> Any:
        """A new dc_estimate_options; what it points to is appended to keep."""
        c = ffi.new("dc_estimate_options *")
        lib.dc_estimate_options_init_size(c, ffi.sizeof("dc_estimate_options"))
        c.estimator = int(self.estimator)
        self.march.fill_settings(c.march)
        (self.shadow if self.shadow is not None else self.march).fill_settings(c.shadow)
        c.light_samples = self.light_samples
        c.distance_sampling = int(self.distance_sampling)
        c.ray_type = int(self.ray_type)
        c.shadow_transmittance = int(self.shadow_transmittance)
        c.max_points = self.max_points
        c.guide_points = self.guide_points
        c.guide_step_rate = self.guide_step_rate
        c.lod = self.lod
        if self.lights is not None:
            c.lights = self.lights.handle
            keep.append(self.lights)
        keep.append(c)
        return c


@dataclass(frozen=True)
class PathOptions:
    """dc_path_options: the primary ray's estimate, the continuing rays'
    (None: the library's default from primary), bounces, splitting,
    roulette, free flight and the levels of detail of the continuing rays by
    bounce (``lod_bounce``: dc_path_options.lod_bounce, at most 8 entries);
    ``background`` is the radiance every continuing ray that escapes sees
    (the host's shade callback for a scene without surfaces; None: black)."""

    primary: EstimateOptions = field(default_factory=EstimateOptions)
    indirect: EstimateOptions | None = None
    max_bounces: int = 0
    split: int = 1
    roulette_depth: int = 8
    free_flight_depth: int = 0
    background: Sequence[float] | None = None
    lod_bounce: Sequence[int] = ()

    def to_c(self, keep: list[Any]) -> Any:
        """A new dc_path_options; what it points to is appended to keep."""
        c = ffi.new("dc_path_options *")
        lib.dc_path_options_init_size(c, ffi.sizeof("dc_path_options"))
        c.primary = self.primary.to_c(keep)
        if self.indirect is not None:
            c.indirect = self.indirect.to_c(keep)
        c.max_bounces = self.max_bounces
        c.split = self.split
        c.roulette_depth = self.roulette_depth
        c.free_flight_depth = self.free_flight_depth
        if len(self.lod_bounce) > len(c.lod_bounce):
            raise ValueError("PathOptions.lod_bounce: %d entries, at most %d"
                             % (len(self.lod_bounce), len(c.lod_bounce)))
        for i, level in enumerate(self.lod_bounce):
            c.lod_bounce[i] = level
        if self.background is not None:
            bg = ffi.new("float[3]", [float(x) for x in self.background])
            keep.append(bg)
            c.shade = ffi.addressof(lib, "dcpy_shade_constant")
            c.surface_user = bg
        keep.append(c)
        return c

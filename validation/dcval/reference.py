"""Per-pixel references for the scenes of scene.py, computed independently of
both renderers:

* ``exact_image``: the single-scattering radiance of the physical model,

      L = bg T(0, S) + integral_0^S [eps(t) + sigma_s(t) sum_l p(cos_l) L_l(t) T_l(t)] T(0, t) dt,

  with closed-form optical depths (the density is linear in z, hence linear
  along any straight path, so every optical depth is length x mean of the
  end-point extinctions) and the outer integral by adaptive vector
  quadrature (scipy.integrate.quad_vec, tolerance far below 16-bit
  quantisation).
* ``pov_emulated_image``: what POV-Ray's method 2 with jitter 0 computes for
  the same scene (see docs/VALIDATION.md): per interval of length ds, N
  samples at d_j = (j + 1/2) ds / N, contribution ds mean_j S(x_j)
  exp(-sigma_t(x_j) d_j), optical depth ds mean_j sigma_t(x_j), intervals
  composited front to back; constant, unlit media get one interval. Its
  difference from ``exact_image`` is POV-Ray's discretisation error, one of
  the stated error sources of every comparison threshold.

Both work in physical units (normalised phase function, irradiance E and
intensity I); the emulator uses POV's point-light law I / (r^2 + D0^2).
A box holding several media adds their coefficients and emission, and
scatters with the sigma_s-weighted mixture of their phase functions; a
``no_shadow`` box is left out of every shadow ray. The phase functions are
written out here (``phase``) from their definitions, not taken from the
library.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad_vec

from .scene import POV_FADE_DISTANCE, Box, ParallelLight, PointLight, Scene, normalize

# Long enough for a shadow ray toward a parallel light to leave every box.
_FAR = 1.0e3
# Points the POV-Ray emulator evaluates in one batch (memory vs speed).
_EMULATOR_POINTS = 1 << 15


def camera_rays(scene: Scene, width: int, height: int):
    """Origins and unit directions of the pixel-centre rays, shape (H, W, 3)."""
    cam = scene.camera
    i = (np.arange(width) + 0.5) / width - 0.5
    j = 0.5 - (np.arange(height) + 0.5) / height
    u, v = np.meshgrid(i, j)  # u: image right (+x), v: image up (+y)
    o = np.zeros((height, width, 3))
    d = np.zeros((height, width, 3))
    if cam.kind == "orthographic":
        o[..., 0] = cam.position[0] + u * cam.view_width
        o[..., 1] = cam.position[1] + v * cam.view_height
        o[..., 2] = cam.position[2]
        d[..., 2] = 1.0
    else:
        up = 2.0 * math.tan(math.radians(cam.fov_degrees) / 2.0)
        right = up * width / height
        o[...] = cam.position
        d[..., 0] = u * right
        d[..., 1] = v * up
        d[..., 2] = 1.0
        d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return o, d


def box_interval(o, d, box: Box):
    """Slab test: (t0, t1) of each ray inside the box; t1 <= t0 for a miss."""
    lo = np.asarray(box.lower, float)
    hi = np.asarray(box.upper, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        a = (lo - o) * inv
        b = (hi - o) * inv
    near = np.where(np.isnan(a), -np.inf, np.minimum(a, b))
    far = np.where(np.isnan(b), np.inf, np.maximum(a, b))
    # A zero direction component: inside the slab or not at all.
    flat = d == 0.0
    inside = (o >= lo) & (o <= hi)
    near = np.where(flat, np.where(inside, -np.inf, np.inf), near)
    far = np.where(flat, np.where(inside, np.inf, -np.inf), far)
    t0 = np.maximum(near.max(axis=-1), 0.0)
    t1 = far.min(axis=-1)
    return t0, t1


def density(box: Box, p, medium=None):
    """rho of one medium of the box (default: its first) at points p (..., 3)."""
    m = box.medium if medium is None else medium
    if m.density is None:
        return np.ones(p.shape[:-1])
    s = (p[..., 2] - box.lower[2]) / (box.upper[2] - box.lower[2])
    return m.density.at(np.clip(s, 0.0, 1.0))


def _k(m):
    """(sigma_s, sigma_a, sigma_t, emission) of a Medium, as arrays."""
    ss = np.asarray(m.sigma_s, float)
    sa = np.asarray(m.sigma_a, float)
    return ss, sa, ss + sa, np.asarray(m.emission, float)


def _tau_chord(box: Box, p0, p1, length):
    """Optical depth (..., 3) of the chord p0 -> p1 of the given length inside
    the box: per medium, length x extinction at the mean density of the ends
    (exact for a density linear along the chord)."""
    tau = 0.0
    for m in box.media:
        rho = 0.5 * (density(box, p0, m) + density(box, p1, m))
        tau = tau + (length * rho)[..., None] * _k(m)[2]
    return tau


def segment_optical_depth(boxes, a, b):
    """Optical depth (..., 3) of the straight segments a -> b through every box:
    per box, clipped length x extinction at the mean density of the clipped
    ends (exact for a density linear along the segment)."""
    tau = np.zeros(a.shape[:-1] + (3,))
    seg = b - a
    length = np.linalg.norm(seg, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = seg / length[..., None]
    for box in boxes:
        t0, t1 = box_interval(a, unit, box)
        t1 = np.minimum(t1, length)
        hit = t1 > t0
        # A miss can leave t0 = inf; keep its (unused) end points finite.
        t0 = np.where(hit, t0, 0.0)
        t1 = np.where(hit, t1, 0.0)
        p0 = a + t0[..., None] * unit
        p1 = a + t1[..., None] * unit
        tau += _tau_chord(box, p0, p1, t1 - t0)
    return tau


def hg_phase(g, cos_theta):
    """Normalised Henyey-Greenstein phase function (per steradian)."""
    return (1.0 - g * g) / (4.0 * math.pi * (1.0 + g * g - 2.0 * g * cos_theta) ** 1.5)


def phase(medium, cos_theta):
    """The medium's normalised phase function (per steradian) at the cosine of
    the scattering angle (+1 forward). The shapes are POV-Ray's (its k up to
    a constant); each constant makes the integral over the sphere 1, using
    2 pi int_-1^1 f(mu) dmu and int_-1^1 ((1 + mu)/2)^n dmu = 2 / (n + 1):

      isotropic  1 / (4 pi)
      Rayleigh   3 / (16 pi) (1 + mu^2)               (2 pi (2 + 2/3) = 16 pi / 3)
      Mie hazy   (1 + 9 x^8) / (8 pi),  x = (1+mu)/2   (2 pi (2 + 9 * 2/9) = 8 pi)
      Mie murky  33 (1 + 50 x^32) / (332 pi)           (2 pi (2 + 50 * 2/33) = 332 pi / 33)
    """
    mu = np.clip(cos_theta, -1.0, 1.0)
    kind = medium.phase
    if kind == "hg":
        return hg_phase(medium.g, cos_theta)
    if kind == "isotropic":
        return np.full_like(np.asarray(mu, float), 1.0 / (4.0 * math.pi))
    if kind == "rayleigh":
        return 3.0 / (16.0 * math.pi) * (1.0 + mu * mu)
    x = 0.5 * (1.0 + mu)
    if kind == "mie_hazy":
        return (1.0 + 9.0 * x ** 8) / (8.0 * math.pi)
    if kind == "mie_murky":
        return 33.0 * (1.0 + 50.0 * x ** 32) / (332.0 * math.pi)
    raise ValueError(f"unknown phase function '{kind}'")


def phase_max(medium) -> float:
    """The largest value of phase(medium, .)."""
    kind = medium.phase
    if kind == "hg":
        g = abs(medium.g)
        return (1.0 - g * g) / (4.0 * math.pi * (1.0 - g) ** 3)
    return float(phase(medium, 1.0))  # the others peak forward (Rayleigh also backward)


def phase_moments(medium):
    """(int p dOmega, int cos p dOmega) of phase(medium, .) by adaptive
    quadrature over the cosine: 1 and the mean cosine if p is right."""
    from scipy.integrate import quad

    def f(mu, power):
        return 2.0 * math.pi * mu ** power * float(phase(medium, np.asarray(mu)))

    # The Mie lobes rise steeply near mu = 1: split the range there.
    pts = (-1.0, 0.0, 0.9, 1.0)
    return tuple(sum(quad(f, a, b, args=(k,), epsabs=1e-13, epsrel=1e-13, limit=200)[0]
                     for a, b in zip(pts[:-1], pts[1:])) for k in (0, 1))


def _lit(scene: Scene, p, d, pov: bool):
    """Per light, at points p (n, 3) on rays of direction d (n, 3): the cosine
    of the scattering angle (n,) and the incident radiance times the shadow
    transmittance through every box that casts shadows (n, 3)."""
    out = []
    shadowing = [b for b in scene.boxes if not b.no_shadow]
    for light in scene.lights:
        if isinstance(light, ParallelLight):
            w = -np.asarray(normalize(light.direction), float)
            wl = np.broadcast_to(w, p.shape)
            far = p + _FAR * wl
            radiance = np.broadcast_to(np.asarray(light.irradiance, float), p.shape)
        elif isinstance(light, PointLight):
            lp = np.asarray(light.position, float)
            to = lp - p
            r2 = np.sum(to * to, axis=-1)
            wl = to / np.sqrt(r2)[..., None]
            far = np.broadcast_to(lp, p.shape)
            fall = 1.0 / (r2 + POV_FADE_DISTANCE ** 2) if pov else 1.0 / r2
            radiance = np.asarray(light.intensity, float) * fall[..., None]
        else:
            raise TypeError(f"unknown light {light!r}")
        cos = np.sum(wl * d, axis=-1)
        # POV samples shadow rays of a non-plain density with the camera's
        # method 2 as well; for a density linear along the shadow ray the
        # midpoint sum equals the exact optical depth, so one formula serves.
        tsh = np.exp(-segment_optical_depth(shadowing, p, far)) if shadowing else 1.0
        out.append((cos, radiance * tsh))
    return out


def _source(scene: Scene, box: Box, p, d, pov: bool):
    """Radiance added per unit length at p: emission + in-scattering summed
    over the box's media (each with its own phase function, which makes the
    sigma_s-weighted mixture); and the extinction there."""
    media = box.media
    lit = _lit(scene, p, d, pov) if scene.lights and any(any(m.sigma_s) for m in media) else []
    src = np.zeros(p.shape[:-1] + (3,))
    ext = np.zeros(p.shape[:-1] + (3,))
    for m in media:
        ss, _, kt, em = _k(m)
        rho = density(box, p, m)[..., None]
        src = src + rho * em
        if np.any(ss > 0):
            for cos, li in lit:
                src = src + rho * ss * phase(m, cos)[..., None] * li
        ext = ext + rho * kt
    return src, ext


def _composite(scene: Scene, t0s, contribs, transmits, shape):
    """Front-to-back composite of per-box (contribution, transmittance),
    boxes ordered along each ray by entry distance; plus the background."""
    nb = len(t0s)
    t0 = np.stack(t0s)           # (nb, n)
    c = np.stack(contribs)       # (nb, n, 3)
    tr = np.stack(transmits)     # (nb, n, 3)
    order = np.argsort(t0, axis=0)
    c = np.take_along_axis(c, order[..., None], axis=0)
    tr = np.take_along_axis(tr, order[..., None], axis=0)
    before = np.cumprod(np.concatenate([np.ones((1,) + tr.shape[1:]), tr[:-1]]), axis=0) if nb > 1 else \
        np.ones_like(tr)
    radiance = np.sum(before * c, axis=0) + np.prod(tr, axis=0) * np.asarray(scene.background, float)
    return radiance.reshape(shape + (3,))


def _per_box(scene: Scene, width: int, height: int, integrate):
    o, d = camera_rays(scene, width, height)
    shape = o.shape[:-1]
    o = o.reshape(-1, 3)
    d = d.reshape(-1, 3)
    t0s, contribs, transmits = [], [], []
    for box in scene.boxes:
        t0, t1 = box_interval(o, d, box)
        hit = t1 > t0
        c = np.zeros(o.shape)
        tr = np.ones(o.shape)
        if np.any(hit):
            c[hit], tr[hit] = integrate(box, o[hit], d[hit], t0[hit], t1[hit])
        t0s.append(np.where(hit, t0, np.inf))
        contribs.append(c)
        transmits.append(tr)
    return _composite(scene, t0s, contribs, transmits, shape)


def exact_image(scene: Scene, width: int, height: int, tol: float = 1e-10):
    """The physical single-scattering image, shape (H, W, 3), float64."""

    def integrate(box, o, d, t0, t1):
        span = t1 - t0
        p0 = o + t0[:, None] * d

        def f(s):
            t = t0 + s * span
            p = o + t[:, None] * d
            src, _ = _source(scene, box, p, d, pov=False)
            return span[:, None] * src * np.exp(-_tau_chord(box, p0, p, t - t0))

        if not scene.lights and not any(any(m.emission) for m in box.media):
            c = np.zeros(o.shape)
        else:
            c, _err = quad_vec(f, 0.0, 1.0, epsabs=tol, epsrel=tol, norm="max", limit=10000)
        p1 = o + t1[:, None] * d
        tr = np.exp(-_tau_chord(box, p0, p1, span))
        return c, tr

    return _per_box(scene, width, height, integrate)


def pov_intervals(scene: Scene, box: Box) -> int:
    """Intervals POV-Ray actually uses: 1 for constant, unlit media."""
    lit = bool(scene.lights) and any(any(m.sigma_s) for m in box.media)
    plain = all(m.density is None for m in box.media)
    return scene.pov.intervals if (not plain or lit) else 1


def pov_emulated_image(scene: Scene, width: int, height: int):
    """POV-Ray's method 2 (jitter 0) for the scene, shape (H, W, 3)."""
    n = scene.pov.samples

    def integrate(box, o, d, t0, t1):
        m = pov_intervals(scene, box)
        ds = (t1 - t0) / m
        radiance = np.zeros(o.shape)
        trans = np.ones(o.shape)
        rays = o.shape[0]
        chunk = max(1, _EMULATOR_POINTS // rays)  # samples evaluated together
        for k in range(m):
            s0 = t0 + k * ds
            contrib = np.zeros(o.shape)
            depth = np.zeros(o.shape)
            for j0 in range(0, n, chunk):
                j = np.arange(j0, min(n, j0 + chunk))
                dj = ((j + 0.5) / n)[:, None] * ds[None, :]          # (samples, rays)
                p = o[None] + (s0[None, :] + dj)[..., None] * d[None]  # (samples, rays, 3)
                src, st = _source(scene, box, p.reshape(-1, 3), np.broadcast_to(d, p.shape).reshape(-1, 3),
                                  pov=True)
                src = src.reshape(p.shape)
                st = st.reshape(p.shape)
                contrib += np.sum(src * np.exp(-st * dj[..., None]), axis=0)
                depth += np.sum(st, axis=0)
            radiance += trans * contrib * (ds / n)[:, None]
            trans = trans * np.exp(-depth * (ds / n)[:, None])
        return radiance, trans

    return _per_box(scene, width, height, integrate)


def exit_distance(scene: Scene, width: int, height: int):
    """Distance from the ray origin to the last box exit, shape (H, W); 0
    where the ray misses every box. Float32 ray-box arithmetic in a renderer
    errs in proportion to it."""
    o, d = camera_rays(scene, width, height)
    far = np.zeros(o.shape[:-1])
    for box in scene.boxes:
        t0, t1 = box_interval(o, d, box)
        far = np.where(t1 > t0, np.maximum(far, t1), far)
    return far


def source_bound(scene: Scene) -> float:
    """An upper bound of the radiance added per unit length anywhere in the
    scene: largest emission plus largest scattering x largest phase value x
    largest incident radiance."""
    best = 0.0
    for box in scene.boxes:
        incident = 0.0
        for light in scene.lights:
            if isinstance(light, ParallelLight):
                incident += max(light.irradiance)
            else:
                lp = np.asarray(light.position)
                nearest = np.clip(lp, box.lower, box.upper)
                r2 = max(float(np.sum((lp - nearest) ** 2)), POV_FADE_DISTANCE ** 2)
                incident += max(light.intensity) / r2
        total = 0.0
        for m in box.media:
            rho = 1.0 if m.density is None else max(m.density.offset, m.density.offset + m.density.slope)
            total += rho * (max(m.emission) + max(m.sigma_s) * phase_max(m) * incident)
        best = max(best, total)
    return best


def source_variation(scene: Scene, width: int, height: int, points: int = 64):
    """Per pixel (H, W): the sum over the boxes a ray crosses of the total
    variation of the source (largest channel) along the ray inside the box,
    on a grid of the given number of points, plus its values at the two
    ends. An error delta in the distances of the sample points (and of the
    ends) moves the pixel by at most delta times this (plus extinction x
    value), to first order. The grid misses only variation between two of its
    points: 64 points give V within 0.6 % of 256 for the cases here."""
    o, d = camera_rays(scene, width, height)
    shape = o.shape[:-1]
    o = o.reshape(-1, 3)
    d = d.reshape(-1, 3)
    total = np.zeros(o.shape[0])
    s = np.linspace(0.0, 1.0, points)
    for box in scene.boxes:
        t0, t1 = box_interval(o, d, box)
        hit = t1 > t0
        if not np.any(hit):
            continue
        oh, dh, a, b = o[hit], d[hit], t0[hit], t1[hit]
        prev = None
        tv = np.zeros(oh.shape[0])
        for k, sk in enumerate(s):
            src, _ = _source(scene, box, oh + (a + sk * (b - a))[:, None] * dh, dh, pov=False)
            cur = np.abs(src).max(axis=-1)
            if prev is not None:
                tv += np.abs(cur - prev)
            else:
                tv += cur
            prev = cur
        total[hit] += tv + prev
    return total.reshape(shape)


def max_extinction(scene: Scene) -> float:
    best = 0.0
    for box in scene.boxes:
        total = 0.0
        for m in box.media:
            rho = 1.0 if m.density is None else max(m.density.offset, m.density.offset + m.density.slope)
            total += rho * max(a + b for a, b in zip(m.sigma_s, m.sigma_a))
        best = max(best, total)
    return best


def hit_mask(scene: Scene, width: int, height: int):
    """Pixels whose ray crosses at least one box, shape (H, W)."""
    o, d = camera_rays(scene, width, height)
    mask = np.zeros(o.shape[:-1], bool)
    for box in scene.boxes:
        t0, t1 = box_interval(o, d, box)
        mask |= t1 > t0
    return mask


def entry_margin(scene: Scene, width: int, height: int):
    """Smallest distance, over pixel rays, between the point where a ray
    enters a box and the nearest edge of the face it enters through. Chord
    lengths through one convex box are continuous in the ray, but which of
    two adjacent boxes a ray enters (the staircase) is not: a ray close to a
    shared face could go either way under two renderers' rounding."""
    o, d = camera_rays(scene, width, height)
    best = np.inf
    for box in scene.boxes:
        t0, t1 = box_interval(o, d, box)
        hit = t1 > t0
        if not np.any(hit):
            continue
        p = o[hit] + t0[hit][:, None] * d[hit]
        dist = np.minimum(np.abs(p - np.asarray(box.lower)), np.abs(p - np.asarray(box.upper)))
        # On the entry face one coordinate is ~0; the next smallest is the margin.
        best = min(best, float(np.sort(dist, axis=-1)[:, 1].min()))
    return best

"""Per-episode random running-surface irregularities (the environments' ``surface_irregularity``).

A :class:`SurfaceSpec` is the checked argument; :func:`draw_surface` turns it and one integer seed
into the episode's :class:`~pcenv.config.schema.IrregularityParams` (the scenario's own plus a
random PSD profile and random bumps). Only the running surface seen by the collectors is drawn:
the statics of the wire, hence the catenary and its modes, stay those built at construction.
Every draw comes from ``numpy.random.default_rng(seed)``, so an episode's irregularity is named by
its seed alone.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from pcenv.config.loader import ArgumentError, from_dict, lenient_float
from pcenv.config.schema import IrregularityParams, LocalDefect, RandomProfile
from pcenv.errors import ConfigError
from pcenv.irregularity import surface_profile

SURFACE_KEYS = ("profile_rms_m", "profile_wavelength_m", "profile_exponent", "n_bumps", "bump_height_m",
                "bump_length_m", "bump_sign")
BUMP_SIGNS = ("random", "given")
# Band of the random profile unless given: 1 m keeps the excitation at or below 97 Hz at 350 km/h
# (at least 10 solver steps per period at the default 1 ms, well inside the 250 Hz modal cut-off,
# 5 times the EN 50367 band); 50 m is one span of the bundled lines: longer waves pass at under
# 2 Hz, where the span's own sag already excites the pantograph.
DEFAULT_WAVELENGTH_M = (1.0, 50.0)
DEFAULT_EXPONENT = {f.name: f.default for f in dataclasses.fields(RandomProfile)}["exponent"]
DEFAULT_BUMP_LENGTH_M = {f.name: f.default for f in dataclasses.fields(LocalDefect)}["length_m"]
MIN_WAVELENGTH_M = 0.1  # the modal solver reads the surface from a 5 mm table and moves ~0.1 m a step
MAX_RMS_M = 0.1  # RandomProfile.rms_m
MAX_BUMP_HEIGHT_M = 0.2  # LocalDefect.height_error_m
MAX_EXPONENT = 6.0  # RandomProfile.exponent
MAX_BUMPS = 1000
SEED_MAX = 2**63 - 1  # seeds are integers in [0, SEED_MAX], as the scenario's seeds


@dataclass(frozen=True)
class SurfaceSpec:
    """A checked ``surface_irregularity``: (lo, hi) ranges, sampled uniformly per episode."""

    rms_m: tuple[float, float]
    wavelength_m: tuple[float, float]
    exponent: tuple[float, float]
    n_bumps: tuple[int, int]
    bump_height_m: tuple[float, float]
    bump_length_m: tuple[float, float]
    random_sign: bool
    section_m: tuple[float, float]  # bumps are centred uniformly in it
    step_m: float  # sampling step of the profile
    period_m: float  # its period (it covers the line)

    @property
    def has_profile(self) -> bool:
        return self.rms_m[1] > 0.0


def _name(key: str) -> str:
    return f"surface_irregularity[{key!r}]"


def _bad(key: str, value, allowed: str) -> ArgumentError:
    return ArgumentError(_name(key), value, allowed)


def _value(key: str, v, allowed: str, integer: bool) -> float:
    if isinstance(v, (bool, np.bool_)):
        raise _bad(key, v, allowed)
    if integer:
        if not isinstance(v, (int, np.integer)):
            raise _bad(key, v, allowed)
        return int(v)
    try:
        return lenient_float(v)
    except ConfigError:
        raise _bad(key, v, allowed) from None


def _interval(key: str, value, low: float, high: float, unit: str, strict_low: bool = False,
              integer: bool = False) -> tuple:
    """A number or a (lo, hi) pair inside [low, high] (low excluded when strict_low)."""
    kind = "an integer" if integer else "a number"
    left = f"{low:g} <" if strict_low else f"{low:g} <="
    unit = f" {unit}" if unit else ""
    allowed = (f"must be {kind} in {'(' if strict_low else '['}{low:g}, {high:g}]{unit} or a pair (lo, hi) with "
               f"{left} lo <= hi <= {high:g}, sampled uniformly per episode")
    pair = isinstance(value, (tuple, list, np.ndarray))
    if pair and len(value) != 2:
        raise _bad(key, value, allowed)
    lo, hi = (_value(key, v, allowed, integer) for v in (value if pair else (value, value)))
    if lo > hi or (lo <= low if strict_low else lo < low) or hi > high:
        raise _bad(key, value, allowed)
    return lo, hi


def _band(value) -> tuple[float, float]:
    key = "profile_wavelength_m"
    allowed = (f"must be a pair (min, max) of wavelengths (m) with {MIN_WAVELENGTH_M:g} <= min < max "
               f"(default {DEFAULT_WAVELENGTH_M}); the band is fixed, not sampled")
    if not isinstance(value, (tuple, list, np.ndarray)) or len(value) != 2:
        raise _bad(key, value, allowed)
    lo, hi = (_value(key, v, allowed, False) for v in value)
    if not MIN_WAVELENGTH_M <= lo < hi:
        raise _bad(key, value, allowed)
    return lo, hi


def parse_surface(value, section_m: tuple[float, float], line_length_m: float) -> SurfaceSpec | None:
    """The checked argument (None stays None); an ArgumentError (a ValueError) naming the key for
    anything wrong."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ArgumentError("surface_irregularity", value,
                            f"must be None or a dict with keys among {list(SURFACE_KEYS)}")
    for key in value:
        if key not in SURFACE_KEYS:
            raise ArgumentError(_name(key), value[key], "unknown key",
                                f"surface_irregularity: unknown key {key!r}; allowed keys are {list(SURFACE_KEYS)}")
    rms = _interval("profile_rms_m", value.get("profile_rms_m", 0.0), 0.0, MAX_RMS_M, "m")
    if rms[1] == 0.0 and "profile_rms_m" not in value:
        for key in ("profile_wavelength_m", "profile_exponent"):
            if key in value:
                raise _bad(key, value[key], "has no effect without profile_rms_m > 0 (the random profile's RMS)")
    band = _band(value.get("profile_wavelength_m", DEFAULT_WAVELENGTH_M))
    expo = _interval("profile_exponent", value.get("profile_exponent", DEFAULT_EXPONENT), 0.0, MAX_EXPONENT, "")
    n_bumps = _interval("n_bumps", value.get("n_bumps", 0), 0, MAX_BUMPS, "", integer=True)
    if "n_bumps" not in value:
        for key in ("bump_height_m", "bump_length_m", "bump_sign"):
            if key in value:
                raise _bad(key, value[key], "has no effect without n_bumps (the number of bumps per episode)")
    sign = value.get("bump_sign", "random")
    if not isinstance(sign, str) or sign not in BUMP_SIGNS:
        raise _bad("bump_sign", sign, f"must be one of {list(BUMP_SIGNS)} ('random': each bump up or down with "
                                      "equal probability, bump_height_m its size; 'given': bump_height_m as drawn)")
    if n_bumps[1] > 0 and "bump_height_m" not in value:
        raise ArgumentError(_name("bump_height_m"), None, "is required when n_bumps > 0",
                            f"{_name('bump_height_m')} is required when n_bumps > 0 (n_bumps={value['n_bumps']!r})")
    low_h = 0.0 if sign == "random" else -MAX_BUMP_HEIGHT_M
    height = _interval("bump_height_m", value.get("bump_height_m", 0.0), low_h, MAX_BUMP_HEIGHT_M,
                       "m" + (" (the size; bump_sign='random' picks the sign)" if sign == "random" else ""))
    x0, x1 = (float(x) for x in section_m)
    length = _interval("bump_length_m", value.get("bump_length_m", DEFAULT_BUMP_LENGTH_M), 0.0, x1 - x0,
                       "m (at most the evaluation section)", strict_low=True)
    step = min(RandomProfile.__dataclass_fields__["step_m"].default, band[0] / 10.0)
    period = max(float(line_length_m), 4.0 * band[1])
    spec = SurfaceSpec(rms, band, expo, n_bumps, height, length, sign == "random", (x0, x1), step, period)
    if spec.has_profile:  # the loader's checks of the band, with the extreme values
        for e in expo:
            try:
                from_dict(RandomProfile, {"seed": 0, "wavelength_m": list(band), "rms_m": rms[1], "exponent": e,
                                          "step_m": step, "length_m": period})
            except ConfigError as exc:
                raise _bad("profile_wavelength_m", value.get("profile_wavelength_m", DEFAULT_WAVELENGTH_M),
                           f"gives an invalid random profile ({exc})") from None
    return spec


class EpisodeSurface:
    """The running surface of an irregularity as a callable x_m -> height (m): for a float, the
    value of :func:`pcenv.irregularity.surface_profile` itself; for an array (the modal solver's
    5 mm table of the line) the same numbers, bit for bit, with each bump evaluated only over the
    samples it can reach (surface_profile evaluates every bump over the whole array: 5 bumps
    cost 35 ms on 850 m, here well under 1 ms)."""

    def __init__(self, irr: IrregularityParams, line_length_m: float):
        self.full = surface_profile(irr, line_length_m)
        rp = irr.random_profile
        self.profile = None if rp is None else surface_profile(IrregularityParams(random_profile=rp), line_length_m)
        self.bumps = [(np.float64(d.position_m), np.float64(d.length_m), np.float64(d.height_error_m))
                      for d in irr.defects if d.position_m is not None]

    def __call__(self, x_m):
        if isinstance(x_m, (float, int)) or np.ndim(x_m) == 0:
            return self.full(x_m)
        x = np.asarray(x_m, dtype=float)
        y = self.profile(x) if self.profile is not None else np.zeros(x.shape)
        flat_x, flat_y = x.reshape(-1), y.reshape(-1)
        sorted_x = flat_x.size < 2 or bool(np.all(flat_x[1:] >= flat_x[:-1]))
        for x0, length, amp in self.bumps:
            if sorted_x:  # the samples where |x - x0| < 0.5 length can hold (with a margin)
                i0, i1 = np.searchsorted(flat_x, [x0 - 0.6 * length, x0 + 0.6 * length])
                idx = slice(int(i0), int(i1))
            else:
                idx = np.flatnonzero(np.abs(flat_x - x0) < 0.6 * length)
            r = (flat_x[idx] - x0) / length  # the expressions of surface_profile, element by element
            flat_y[idx] = flat_y[idx] + np.where(np.abs(r) < 0.5, amp * 0.5 * (1.0 + np.cos(2 * np.pi * r)), 0.0)
        return y


def episode_profile(irr: IrregularityParams, line_length_m: float) -> EpisodeSurface | None:
    """The running surface of ``irr`` (an :class:`EpisodeSurface`), or None where it has none
    (as :func:`pcenv.irregularity.surface_profile`)."""
    if irr.random_profile is None and not any(d.position_m is not None for d in irr.defects):
        return None
    return EpisodeSurface(irr, line_length_m)


def draw_surface(spec: SurfaceSpec, seed: int, base: IrregularityParams) -> tuple[IrregularityParams, dict]:
    """The episode's irregularity from ``seed`` (the scenario's ``base`` plus the drawn profile and
    bumps) and what was drawn (for ``info``)."""
    rng = np.random.default_rng(seed)
    u_rms, u_exp = rng.random(2)
    rms = spec.rms_m[0] + (spec.rms_m[1] - spec.rms_m[0]) * u_rms
    expo = spec.exponent[0] + (spec.exponent[1] - spec.exponent[0]) * u_exp
    profile_seed = int(rng.integers(0, SEED_MAX, endpoint=True))
    n = int(rng.integers(spec.n_bumps[0], spec.n_bumps[1], endpoint=True))
    (x0, x1), (h0, h1), (l0, l1) = spec.section_m, spec.bump_height_m, spec.bump_length_m
    pos = x0 + (x1 - x0) * rng.random(n)
    size = h0 + (h1 - h0) * rng.random(n)
    sign = np.where(rng.random(n) < 0.5, -1.0, 1.0) if spec.random_sign else np.ones(n)
    length = l0 + (l1 - l0) * rng.random(n)
    order = np.argsort(pos, kind="stable")
    pos, height, length = pos[order], (sign * size)[order], length[order]
    bumps = tuple(LocalDefect(height_error_m=float(h), position_m=float(p), length_m=float(w))
                  for p, h, w in zip(pos, height, length))
    profile = base.random_profile
    if rms > 0.0:
        profile = RandomProfile(seed=profile_seed, wavelength_m=spec.wavelength_m, rms_m=float(rms),
                                exponent=float(expo), step_m=spec.step_m, length_m=spec.period_m)
    irr = IrregularityParams(defects=tuple(base.defects) + bumps, random_profile=profile,
                             dropper_errors=base.dropper_errors)
    drawn = {"profile_rms_m": float(rms), "profile_exponent": float(expo), "profile_seed": profile_seed,
             "bump_position_m": pos, "bump_height_m": height, "bump_length_m": length}
    return irr, drawn

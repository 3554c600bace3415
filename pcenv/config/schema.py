"""Frozen parameter objects for catenaries, pantographs and scenarios (SI units).

Coordinates used throughout pcenv (as in the seed paper): X along the track in the
direction of travel, Y vertical (up), Z lateral. Every quantity carries its unit in
its name. Field metadata holds the bounds the loader enforces; ``check`` methods hold
the rules that involve several fields.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from pcenv.config.strip import StripParams, _nonneg, _pos
from pcenv.errors import ConfigError


@dataclass(frozen=True)
class WireParams:
    """A tensioned wire modelled as a beam in vertical and lateral bending (and axially)."""

    tension_N: float = field(metadata=_pos("N"))
    mass_per_length_kg_m: float = field(metadata=_pos("kg/m"))
    bending_stiffness_Nm2: float = field(metadata=_nonneg("N m^2"))
    axial_stiffness_N: float = field(default=1.0e7, metadata=_pos("N"))  # EA
    radius_m: float = field(default=0.0065, metadata=_pos("m"))


@dataclass(frozen=True)
class StitchWireParams:
    """Stitch wire hung from the messenger at +/- length/2 around each support."""

    length_m: float = field(metadata=_pos("m"))
    wire: WireParams


@dataclass(frozen=True)
class DropperParams:
    """Tension-only droppers: stiff in tension, slack (no force) in compression."""

    stiffness_N_m: float = field(metadata=_pos("N/m"))
    mass_per_length_kg_m: float = field(default=0.0, metadata=_nonneg("kg/m"))
    clamp_mass_contact_kg: float = field(default=0.0, metadata=_nonneg("kg"))
    clamp_mass_messenger_kg: float = field(default=0.0, metadata=_nonneg("kg"))


@dataclass(frozen=True)
class SteadyArmParams:
    """Registration arm at each support: vertical spring and mass; holds the stagger."""

    vertical_stiffness_N_m: float = field(metadata=_nonneg("N/m"))
    mass_kg: float = field(default=0.0, metadata=_nonneg("kg"))
    lateral_stiffness_N_m: float = field(default=1.0e6, metadata=_pos("N/m"))


@dataclass(frozen=True)
class MessengerSupportParams:
    """Messenger support (cantilever): a vertical spring to ground; laterally fixed."""

    vertical_stiffness_N_m: float | None = field(default=None, metadata=_pos("N/m"))
    # None means rigid (vertical displacement held at zero).


@dataclass(frozen=True)
class DampingParams:
    """Rayleigh damping C = alpha M + beta K of the whole catenary."""

    alpha_1_s: float = field(default=0.0, metadata=_nonneg("1/s"))
    beta_s: float = field(default=0.0, metadata=_nonneg("s"))


@dataclass(frozen=True)
class MeshParams:
    """Finite-element mesh: target element length (key points are always nodes)."""

    element_length_m: float = field(default=0.25, metadata=_pos("m"))
    lateral: bool = True  # lateral bending DOFs (needed for stagger and 3D contact)
    axial: bool = False  # axial DOFs (needed for longitudinal contact forces)


@dataclass(frozen=True)
class CatenaryParams:
    """A stitched or simple catenary of equal spans, pinned at both line ends."""

    name: str
    n_spans: int = field(metadata={"ge": 1, "le": 1000})
    span_length_m: float = field(metadata=_pos("m"))
    droppers_m: tuple[float, ...] = field(metadata={"ge": 0.0, "unit": "m", "min_len": 1})
    contact_wire: WireParams
    messenger_wire: WireParams
    dropper: DropperParams
    steady_arm: SteadyArmParams
    messenger_support: MessengerSupportParams = MessengerSupportParams()
    stitch_wire: StitchWireParams | None = None
    stagger_m: float = field(default=0.0, metadata=_nonneg("m"))
    presag_m: float = field(default=0.0, metadata=_nonneg("m"))
    contact_height_m: float = field(default=5.3, metadata=_pos("m"))
    encumbrance_m: float = field(default=1.2, metadata=_pos("m"))
    damping: DampingParams = DampingParams()
    mesh: MeshParams = MeshParams()
    source: str = ""

    @property
    def length_m(self) -> float:
        return self.n_spans * self.span_length_m

    @property
    def support_positions_m(self) -> tuple[float, ...]:
        return tuple(i * self.span_length_m for i in range(self.n_spans + 1))

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        d = self.droppers_m
        if any(b <= a for a, b in zip(d, d[1:])):
            raise ConfigError(p + "droppers_m", list(d), "dropper positions must be strictly increasing")
        if d[0] <= 0.0 or d[-1] >= self.span_length_m:
            raise ConfigError(
                p + "droppers_m",
                list(d),
                f"every dropper must lie strictly inside its span (0, {self.span_length_m}) m",
            )
        spacing = min([d[0], self.span_length_m - d[-1]] + [b - a for a, b in zip(d, d[1:])])
        if self.mesh.element_length_m > spacing:
            raise ConfigError(
                p + "mesh.element_length_m",
                self.mesh.element_length_m,
                f"must not exceed the smallest dropper spacing ({spacing:g} m)",
            )
        if self.stagger_m > 0 and not self.mesh.lateral:
            raise ConfigError(p + "mesh.lateral", False, "must be true when stagger_m > 0")
        if self.presag_m >= 0.05 * self.span_length_m:
            raise ConfigError(p + "presag_m", self.presag_m, "must be below 5% of the span length")
        if self.stitch_wire is not None:
            half = self.stitch_wire.length_m / 2
            if half >= self.span_length_m / 2:
                raise ConfigError(
                    p + "stitch_wire.length_m",
                    self.stitch_wire.length_m,
                    f"stitch wires of neighbouring supports would overlap (must be < {self.span_length_m} m)",
                )
            if not any(x < half or x > self.span_length_m - half for x in d):
                raise ConfigError(
                    p + "stitch_wire.length_m",
                    self.stitch_wire.length_m,
                    "no dropper hangs from the stitch wire; lengthen it or move the droppers",
                )
            if any(abs(x - half) < 1e-9 or abs(self.span_length_m - half - x) < 1e-9 for x in d):
                raise ConfigError(
                    p + "stitch_wire.length_m", self.stitch_wire.length_m,
                    "a stitch-wire end must not coincide with a dropper",
                )
        if self.encumbrance_m <= self.presag_m:
            raise ConfigError(p + "encumbrance_m", self.encumbrance_m, "must exceed presag_m")


@dataclass(frozen=True)
class AeroParams:
    """Aerodynamic uplift F = c2 v^2 + c1 v + c0 (N, with v in km/h), added to the static uplift."""

    c2_N_per_kmh2: float = 0.0
    c1_N_per_kmh: float = 0.0
    c0_N: float = 0.0

    def force_N(self, speed_kmh: float) -> float:
        return self.c2_N_per_kmh2 * speed_kmh**2 + self.c1_N_per_kmh * speed_kmh + self.c0_N


@dataclass(frozen=True)
class LumpedPantographParams:
    """A chain of masses, head first: spring/damper i joins mass i to mass i+1, the last to the car."""

    name: str
    masses_kg: tuple[float, ...] = field(metadata={"gt": 0.0, "unit": "kg", "min_len": 1})
    stiffness_N_m: tuple[float, ...] = field(metadata={"ge": 0.0, "unit": "N/m"})
    damping_Ns_m: tuple[float, ...] = field(metadata={"ge": 0.0, "unit": "N s/m"})
    static_uplift_N: float = field(metadata=_pos("N"))
    uplift_on: int = field(default=-1)  # index of the mass that carries the uplift (-1: lowest)
    aero: AeroParams = AeroParams()
    contact_stiffness_N_m: float = field(default=50000.0, metadata=_pos("N/m"))
    kind: Literal["lumped"] = "lumped"
    source: str = ""

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        n = len(self.masses_kg)
        for key in ("stiffness_N_m", "damping_Ns_m"):
            if len(getattr(self, key)) != n:
                raise ConfigError(p + key, list(getattr(self, key)), f"must hold {n} values, one per mass")
        if not -n <= self.uplift_on < n:
            raise ConfigError(p + "uplift_on", self.uplift_on, f"must index a mass (from {-n} to {n - 1})")
        if self.stiffness_N_m[-1] == 0 and self.damping_Ns_m[-1] == 0 and n > 0:
            pass  # a free-floating frame is allowed: the uplift and the wire hold it


@dataclass(frozen=True)
class RigidPantographParams:
    """Rigid multibody pan-head: two rigid collector strips (bounce, roll, and translation along X
    and Z on their guidance) on their suspensions, carried by a chain of frame masses (upper frame
    first) down to the car body."""

    name: str
    strip_mass_kg: float = field(metadata=_pos("kg"))  # each strip with its carrier
    strip_roll_inertia_kg_m2: float = field(metadata=_pos("kg m^2"))
    strip_spacing_m: float = field(metadata=_pos("m"))  # front to rear strip, along X
    suspension_stiffness_N_m: float = field(metadata=_pos("N/m"))  # per strip, both ends together
    suspension_damping_Ns_m: float = field(metadata=_nonneg("N s/m"))  # per strip
    suspension_half_track_m: float = field(metadata=_pos("m"))  # lateral distance of each end spring
    frame_masses_kg: tuple[float, ...] = field(metadata={"gt": 0.0, "unit": "kg", "min_len": 1})
    frame_stiffness_N_m: tuple[float, ...] = field(metadata={"ge": 0.0, "unit": "N/m"})
    frame_damping_Ns_m: tuple[float, ...] = field(metadata={"ge": 0.0, "unit": "N s/m"})
    static_uplift_N: float = field(metadata=_pos("N"))
    # each strip's guidance along X and Z (its mounts and the pan-head's compliance in series, per
    # strip): the strips move in X and Z as the flexible strips do on their mounts
    longitudinal_stiffness_N_m: float = field(default=20000.0, metadata=_pos("N/m"))
    lateral_stiffness_N_m: float = field(default=20000.0, metadata=_pos("N/m"))
    uplift_on: int = -1  # index into frame_masses_kg (-1: lowest)
    aero: AeroParams = AeroParams()
    contact_stiffness_N_m: float = field(default=50000.0, metadata=_pos("N/m"))
    friction_coefficient: float = field(default=0.0, metadata={"ge": 0.0, "le": 1.0})  # strip on wire, sliding
    # the contact force's direction: vertical, or normal to the rolled strip (both solvers)
    contact_normal: Literal["undeformed", "deformed"] = "undeformed"
    # contacts across each strip's width, as the hybrid's (a rigid strip does not pitch, so they move as
    # one; the wire meets them at their own X)
    contact_width_points: int = field(default=1, metadata={"ge": 1, "le": 8})
    contact_width_m: float = field(default=0.04, metadata=_pos("m"))
    kind: Literal["rigid"] = "rigid"
    source: str = ""

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        n = len(self.frame_masses_kg)
        for key in ("frame_stiffness_N_m", "frame_damping_Ns_m"):
            if len(getattr(self, key)) != n:
                raise ConfigError(p + key, list(getattr(self, key)), f"must hold {n} values, one per frame mass")
        if not -n <= self.uplift_on < n:
            raise ConfigError(p + "uplift_on", self.uplift_on, f"must index a frame mass (from {-n} to {n - 1})")


@dataclass(frozen=True)
class HybridPantographParams:
    """The rigid-flexible pan-head of the seed paper: two flexible collector strips (a reduced
    finite-element beam each, with its surface profile) on their suspensions over a frame chain."""

    name: str
    strip: StripParams  # in YAML: a bundled strip name (configs/strips) or a mapping
    strip_spacing_m: float = field(metadata=_pos("m"))
    frame_masses_kg: tuple[float, ...] = field(metadata={"gt": 0.0, "unit": "kg", "min_len": 1})
    frame_stiffness_N_m: tuple[float, ...] = field(metadata={"ge": 0.0, "unit": "N/m"})
    frame_damping_Ns_m: tuple[float, ...] = field(metadata={"ge": 0.0, "unit": "N s/m"})
    static_uplift_N: float = field(metadata=_pos("N"))
    strip_modes: int = field(default=12, metadata={"ge": 0, "le": 200})  # fixed-interface modes kept
    strip_damping_ratio: float = field(default=0.02, metadata={"ge": 0.0, "lt": 1.0})
    suspension_damping_Ns_m: float = field(default=0.0, metadata=_nonneg("N s/m"))  # per strip
    uplift_on: int = -1
    aero: AeroParams = AeroParams()
    contact_stiffness_N_m: float = field(default=50000.0, metadata=_pos("N/m"))
    friction_coefficient: float = field(default=0.0, metadata={"ge": 0.0, "le": 1.0})
    # the contact force's direction: the undeformed strip surface's normal at the contact point, or
    # the deformed strip's, with its linearisation in the step (both solvers)
    contact_normal: Literal["undeformed", "deformed"] = "undeformed"
    # the wire meets a strip across its width (the carbon's, along X): the penalty spread evenly over
    # contact_width_m, integrated at contact_width_points Gauss points, each its own contact (1: one
    # contact on the strip's centre line, the width ignored)
    contact_width_points: int = field(default=1, metadata={"ge": 1, "le": 8})
    contact_width_m: float = field(default=0.04, metadata=_pos("m"))
    kind: Literal["hybrid"] = "hybrid"
    source: str = ""

    def check(self, path: str) -> None:
        RigidPantographParams.check(self, path)  # the same frame-chain rules


PantographParams = LumpedPantographParams | RigidPantographParams | HybridPantographParams


@dataclass(frozen=True)
class SolverParams:
    """Time integration: HHT-alpha (alpha = 0 is Newmark's average acceleration).

    ``kind: reference`` integrates every DOF of the finite-element model; ``kind: modal``
    (the fast solver) integrates the catenary's modes up to ``cutoff_hz``, adds the
    quasi-static response of the omitted modes at the interfaces (``residual_flexibility``)
    and solves slack droppers and contact exactly, as the reference does. Its modes are
    stepped in closed form (``modal_scheme: exact``) or by the reference's HHT-alpha rule
    (``hht``); the pantographs always by HHT-alpha. The modal fields are ignored by the
    reference solver.

    ``dt_s: null`` (the default) takes each solver's own step, the one its convergence
    study and the agreement with the reference support (docs/validation.md,
    docs/benchmarks.md): 0.5 ms for the reference and for modal ``hht``, 1 ms for modal
    ``exact``.
    """

    kind: Literal["reference", "modal"] = "modal"
    dt_s: float | None = field(default=None, metadata=_pos("s", le=0.01))
    hht_alpha: float = field(default=-0.05, metadata={"ge": -1.0 / 3.0, "le": 0.0})
    max_active_set_iterations: int = field(default=50, metadata={"ge": 1})
    output_every: int = field(default=1, metadata={"ge": 1})
    cutoff_hz: float = field(default=250.0, metadata=_pos("Hz", le=5000.0))
    lateral_cutoff_hz: float | None = field(default=100.0, metadata=_pos("Hz", le=5000.0))
    residual_flexibility: bool = True
    residual_reach_m: float = field(default=2.0, metadata=_pos("m", le=50.0))
    dropper_window_m: float = field(default=20.0, metadata=_pos("m"))
    # how each mode is stepped: "hht" (the reference's rule) or "exact" (closed form, force linear in the step)
    modal_scheme: Literal["hht", "exact"] = "exact"
    cache: bool = True  # keep modal models on disk ($PCENV_CACHE_DIR or ~/.cache/pcenv)

    def __post_init__(self) -> None:
        if self.dt_s is None:
            object.__setattr__(self, "dt_s", default_time_step(self.kind, self.modal_scheme))


def default_time_step(kind: str, modal_scheme: str = "exact") -> float:
    """The step (s) a solver takes when ``solver.dt_s`` is not given."""
    return 1.0e-3 if kind == "modal" and modal_scheme == "exact" else 5.0e-4


@dataclass(frozen=True)
class LocalDefect:
    """A height error of the contact wire (m, + is up) spread over a dropper or a position."""

    height_error_m: float = field(metadata={"ge": -0.2, "le": 0.2, "unit": "m"})
    span: int | None = field(default=None, metadata={"ge": 0})  # 0-based span index
    dropper: int | None = field(default=None, metadata={"ge": 0})  # 0-based dropper in the span
    position_m: float | None = field(default=None, metadata={"ge": 0.0, "unit": "m"})
    length_m: float = field(default=1.0, metadata=_pos("m"))  # width of a positional bump

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        by_dropper = self.span is not None or self.dropper is not None
        if by_dropper == (self.position_m is not None):
            raise ConfigError(
                path, {"span": self.span, "dropper": self.dropper, "position_m": self.position_m},
                "give either span and dropper, or position_m",
            )
        if by_dropper and (self.span is None or self.dropper is None):
            raise ConfigError(p + ("span" if self.span is None else "dropper"), None,
                              "span and dropper go together")


_SEED = {"ge": 0, "le": 2**63 - 1}
MAX_PROFILE_SAMPLES = 2**23  # samples in one period of a random profile (64 MiB of float64)


@dataclass(frozen=True)
class RandomProfile:
    """A random vertical profile of the contact wire (m, + up), seen by the collectors.

    One-sided power spectral density in spatial frequency f = 1/wavelength (cycles/m):
    ``S(f) = psd_m3 * (f0 / f) ** exponent`` with f0 = 1 / reference_wavelength_m, kept only for
    wavelengths inside ``wavelength_m = [min, max]`` and zero outside. Give the level either as
    ``psd_m3`` (S at the reference wavelength, m^2 per cycle/m = m^3) or as ``rms_m`` (the level is
    then set so that the profile's RMS is rms_m), not both. The profile is a sum of harmonics at
    f_j = j / length_m with random phases from ``numpy.random.default_rng(seed)`` (spectral
    representation), sampled every ``step_m`` (rounded down so that length_m holds a whole
    number of steps) and interpolated linearly; it repeats with period ``length_m`` from x = 0.
    """

    seed: int = field(metadata=_SEED)
    wavelength_m: tuple[float, float] = field(metadata=_pos("m"))
    psd_m3: float | None = field(default=None, metadata=_pos("m^3", le=1.0))
    rms_m: float | None = field(default=None, metadata=_pos("m", le=0.1))
    psd: Literal["power_law"] = "power_law"
    exponent: float = field(default=2.0, metadata={"ge": 0.0, "le": 6.0})
    reference_wavelength_m: float = field(default=1.0, metadata={"ge": 1.0e-3, "le": 1.0e3, "unit": "m"})
    step_m: float = field(default=0.05, metadata=_pos("m"))
    length_m: float = field(default=10000.0, metadata=_pos("m", le=1.0e6))

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        if (self.psd_m3 is None) == (self.rms_m is None):
            raise ConfigError(path, {"psd_m3": self.psd_m3, "rms_m": self.rms_m},
                              "give exactly one of psd_m3 (the PSD level) and rms_m (an RMS target)")
        lo, hi = self.wavelength_m
        if not lo < hi:
            raise ConfigError(p + "wavelength_m", list(self.wavelength_m),
                              "must be [min, max] with min < max (m)")
        if lo < 2.0 * self.step_m:
            raise ConfigError(p + "wavelength_m", list(self.wavelength_m),
                              f"the shortest wavelength must be at least twice step_m, i.e. >= "
                              f"{2.0 * self.step_m:g} m (or make step_m at most {lo / 2.0:g} m)")
        if self.length_m < 4.0 * hi:
            raise ConfigError(p + "length_m", self.length_m,
                              f"must be at least 4 times the longest wavelength, i.e. >= {4.0 * hi:g} m")
        if self.length_m / self.step_m > MAX_PROFILE_SAMPLES:
            raise ConfigError(p + "step_m", self.step_m,
                              f"length_m / step_m must not exceed {MAX_PROFILE_SAMPLES} samples: "
                              f"step_m >= {self.length_m / MAX_PROFILE_SAMPLES:g} m for this length_m")
        # harmonics j / length_m inside the band (the same edge tolerance as the generator's)
        first = max(1.0, -(-(self.length_m / hi * (1 - 1e-12)) // 1))  # ceil
        if (self.length_m / lo * (1 + 1e-12)) // 1 < first:  # floor
            raise ConfigError(p + "wavelength_m", list(self.wavelength_m),
                              f"the band holds no harmonic j / length_m (length_m = {self.length_m:g} m); "
                              "widen it or change length_m")


@dataclass(frozen=True)
class DropperLengthErrors:
    """Random height errors of the contact wire at every dropper (m, + up: the dropper too short).

    One independent draw per dropper, span by span, from ``numpy.random.default_rng(seed)``:
    ``normal`` (mean 0, standard deviation std_m) or ``uniform`` (on +/- sqrt(3) std_m, so that its
    standard deviation is std_m). With ``max_abs_m`` the distribution is truncated to
    [-max_abs_m, max_abs_m] (std_m is then the deviation before truncation). They add to the
    dropper defects and change the static state.
    """

    seed: int = field(metadata=_SEED)
    std_m: float = field(metadata=_nonneg("m", le=0.1))
    distribution: Literal["normal", "uniform"] = "normal"
    max_abs_m: float | None = field(default=None, metadata=_pos("m", le=0.2))


@dataclass(frozen=True)
class IrregularityParams:
    """Deviations of the contact wire from its design geometry (all optional, off by default)."""

    defects: tuple[LocalDefect, ...] = ()
    random_profile: RandomProfile | None = None  # a random vertical profile from a PSD
    dropper_errors: DropperLengthErrors | None = None  # random height errors at every dropper


@dataclass(frozen=True)
class ScenarioParams:
    """One run: a catenary, a pantograph (one or several), a speed and what to evaluate."""

    name: str
    catenary: CatenaryParams
    pantograph: PantographParams
    speed_kmh: float = field(metadata=_pos("km/h"))
    start_m: float = field(metadata=_nonneg("m"))
    end_m: float = field(metadata=_pos("m"))
    section_m: tuple[float, float] = field(metadata=_nonneg("m"))
    pantograph_offsets_m: tuple[float, ...] = field(default=(0.0,), metadata={"ge": 0.0, "min_len": 1})
    band_hz: tuple[float, float] = field(default=(0.0, 20.0), metadata=_nonneg("Hz"))
    solver: SolverParams = SolverParams()
    irregularity: IrregularityParams = IrregularityParams()
    settle_s: float = field(default=0.0, metadata=_nonneg("s"))

    @property
    def speed_m_s(self) -> float:
        return self.speed_kmh / 3.6

    @property
    def duration_s(self) -> float:
        return (self.end_m - self.start_m) / self.speed_m_s

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        length = self.catenary.length_m
        if self.end_m <= self.start_m:
            raise ConfigError(p + "end_m", self.end_m, f"must be beyond start_m ({self.start_m} m)")
        if self.end_m > length:
            raise ConfigError(p + "end_m", self.end_m, f"must be within the line (at most {length} m)")
        offs = self.pantograph_offsets_m
        if offs[0] != 0.0 or any(b <= a for a, b in zip(offs, offs[1:])):
            raise ConfigError(p + "pantograph_offsets_m", list(offs),
                              "must start at 0 (the leading pantograph) and increase")
        if self.start_m - offs[-1] < 0.0:
            raise ConfigError(
                p + "start_m", self.start_m,
                f"the last pantograph ({offs[-1]} m behind) would start outside the line; "
                f"start_m must be at least {offs[-1]} m",
            )
        x0, x1 = self.section_m
        if not x0 < x1:
            raise ConfigError(p + "section_m", list(self.section_m), "must be [start, end] with start < end")
        if x0 < self.start_m or x1 > self.end_m - offs[-1]:
            raise ConfigError(
                p + "section_m", list(self.section_m),
                f"every pantograph must cover it: allowed within [{self.start_m}, {self.end_m - offs[-1]}] m",
            )
        lo, hi = self.band_hz
        if not lo < hi:
            raise ConfigError(p + "band_hz", list(self.band_hz), "must be [low, high] with low < high")
        if hi >= 0.5 / self.solver.dt_s:
            raise ConfigError(p + "band_hz", list(self.band_hz),
                              f"upper edge must be below the Nyquist frequency {0.5 / self.solver.dt_s:g} Hz")
        c = (self.catenary.contact_wire.tension_N / self.catenary.contact_wire.mass_per_length_kg_m) ** 0.5
        if self.speed_m_s >= 0.95 * c:
            raise ConfigError(
                p + "speed_kmh", self.speed_kmh,
                f"must be below 95% of the contact wire's wave speed ({0.95 * c * 3.6:.0f} km/h)",
            )
        for i, d in enumerate(self.irregularity.defects):
            q = f"{p}irregularity.defects[{i}]"
            if d.span is not None and d.span >= self.catenary.n_spans:
                raise ConfigError(q + ".span", d.span, f"must be below n_spans ({self.catenary.n_spans})")
            if d.dropper is not None and d.dropper >= len(self.catenary.droppers_m):
                raise ConfigError(q + ".dropper", d.dropper,
                                  f"must be below the droppers per span ({len(self.catenary.droppers_m)})")
            if d.position_m is not None and not 0 < d.position_m < length:
                raise ConfigError(q + ".position_m", d.position_m, f"must lie inside the line (0, {length}) m")

"""Gymnasium environments for active pantograph control on the pcenv simulator.

See ``docs/environments.md`` and the class docstrings (generated in :mod:`pcenv.envs._docs`).
"""

from __future__ import annotations

import copy
import math
import numbers
from collections import OrderedDict
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pcenv.catenary.geometry import build_geometry
from pcenv.config.bundled import available, load_raw, resolve_scenario_dict
from pcenv.config.loader import ArgumentError, from_dict, lenient_float, to_dict
from pcenv.config.schema import CatenaryParams, ScenarioParams
from pcenv.envs import _docs
from pcenv.envs.actuator import Actuator, action_to_command_N
from pcenv.envs.batch_jit import mean_over_steps
from pcenv.envs.episode import Episode
from pcenv.envs.params import EnvParams
from pcenv.envs.presets import load_presets
from pcenv.envs.reward import REWARD_TERMS, reward_terms, target_mean_force_N, total_reward
from pcenv.envs.sensing import SensorLayout, Sensing
from pcenv.envs.stepper import modal_stepper, reference_stepper
from pcenv.envs.surface import SEED_MAX, draw_surface, episode_profile, parse_surface
from pcenv.envs.systems import build_env_system
from pcenv.errors import ConfigError, SimulationError
from pcenv.pantograph import Pantograph, build_pantograph
from pcenv.solver.build import make_stepper

RESET_OPTIONS = ("speed_kmh", "uplift_scale", "tension_scale", "irregularity_seed")
# The rigid and hybrid heads' contact normal in the environments: still the undeformed strip's, the
# one every shipped policy and tuned controller used, while the bundled pantograph files take the
# deformed one. An open item, not a choice: the deformed normal moves the environments' figures by
# up to 4 % (docs/environments.md, "Contact normal"); it is one override away:
# overrides=["pantograph.contact_normal=deformed"].
ENV_CONTACT_NORMAL = "undeformed"
# One contact per strip (on its centre line), as the environments were built and tuned with; the bundled
# `hybrid` file spreads it over the carbon's width (pantograph.contact_width_points), which these
# environments' per-strip sensing and reward do not handle yet: pinned, and a value above 1 is refused.
ENV_CONTACT_WIDTH_POINTS = 1
# Start and section of the bundled scenarios and studies:
# (name, n_spans, span_m, pantograph offsets) -> (start_m, section_m).
_LAYOUTS = {
    ("seed", 10, 50.0, (0.0,)): (25.0, (100.0, 400.0)),
    ("cn350", 10, 50.0, (0.0,)): (25.0, (100.0, 400.0)),
    ("en50318", 10, 60.0, (0.0,)): (30.0, (240.0, 360.0)),
    # configs/studies/seed-double.yaml (the seed paper's Fig. 16): six spans for both pantographs
    ("seed", 17, 50.0, (0.0, 200.0)): (225.0, (300.0, 600.0)),
}


def _mean_of_steps(F: np.ndarray) -> np.ndarray:
    """Mean of a control step's solver-step totals (n_sub, n_p), the steps added in order: the
    vector environment's own :func:`~pcenv.envs.batch_jit.mean_over_steps` (numpy's sum pairs the
    terms from eight on, in an order that depends on where the slice lies in memory)."""
    out = np.empty((1, F.shape[1]))
    mean_over_steps(F[None], out)
    return out[0]

def _short(value, limit: int = 80) -> str:
    """repr of a value, cut to ``limit`` characters (for error messages)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _bad(name: str, value, allowed: str) -> ArgumentError:
    return ArgumentError(name, value, allowed)


def _number(name: str, value, allowed: str) -> float:
    """A finite number > 0 (a reset option): the loader's lenient number, worded as ``allowed``."""
    try:
        v = lenient_float(value, name)
    except ConfigError:
        raise _bad(name, value, allowed) from None
    if v <= 0.0:
        raise _bad(name, value, allowed)
    return v


def _pantograph_config(model: str, catenary) -> str:
    """The bundled pantograph of a (checked) ``pantograph_model``; "hybrid" only where it is available."""
    if model == "hybrid":
        if "hybrid" not in available("pantograph"):
            raise _bad("pantograph_model", "hybrid", "the flexible (hybrid) pantograph is not available yet; "
                                                     "use 'rigid' or 'lumped'")
        return "hybrid"
    if model == "rigid":
        return "rigid"
    return "en50318-2mass" if catenary == "en50318" else "dsa380"


def _default_layout(name, cat: CatenaryParams, offsets: tuple[float, ...]) -> tuple[float, tuple[float, float]]:
    """Start and evaluation section that every pantograph covers, clear of the line ends."""
    last, span, length = offsets[-1], cat.span_length_m, cat.length_m
    known = _LAYOUTS.get((name, cat.n_spans, cat.span_length_m, tuple(offsets))) if isinstance(name, str) else None
    if known:
        return known
    start = last + 0.5 * span
    x0, x1 = start + 1.5 * span, length - last - 2.0 * span
    if x1 - x0 >= span:
        return start, (x0, x1)
    start = last + 0.3 * span  # a short line for the train: compact run-in and run-out
    x0, x1 = start + 0.5 * span, length - last - 0.1 * span
    if x1 - x0 >= 0.5 * span:
        return start, (x0, x1)
    raise _bad("section_m", None, f"the {length:g} m line is too short for pantographs {last:g} m apart; "
                                  "give start_m and section_m, or a longer line (overrides=['catenary.n_spans=...'])")


@dataclass
class _Pan:
    """Per-pantograph data of one system."""

    off: int
    n: int
    rows: np.ndarray  # (n_coll, n) vertical rows of the collectors' accelerometers (strip centres)
    mass: np.ndarray  # (n_coll,)
    frame: np.ndarray  # (n,) uplift direction, normalised for displacement
    idx: np.ndarray  # global DOFs of the actuator force
    w: np.ndarray  # its generalised direction on them
    idx_p: np.ndarray  # the same DOFs counted from the first pantograph DOF


def _pantograph_step(stepper):
    """The stepper's ``step_pantographs`` (a step with forces on the pantographs' DOFs alone, which
    spares a full-length force vector), or None where something may have changed what a step does:
    a subclass or wrapper that redefines ``step`` (or ``run``/``_run``, which the solvers' ``step``
    goes through) above the class that defines ``step_pantographs``, or a ``step`` set on the
    instance. Then every step keeps going through ``step``."""
    if "step" in getattr(stepper, "__dict__", {}):
        return None
    for klass in type(stepper).__mro__:
        if "step_pantographs" in klass.__dict__:
            return stepper.step_pantographs
        if any(name in klass.__dict__ for name in ("step", "run", "_run")):
            return None
    return None


@dataclass
class _Entry:
    """A cached system and its stepper."""

    system: object
    stepper: object
    uplift_scale: float
    surface: object = None  # the IrregularityParams whose running surface the system holds
    pans: list[_Pan] = field(default_factory=list)
    mass: np.ndarray | None = None  # collector masses, all pantographs
    layout: object = None  # the sensors packed for the compiled readings (SensorLayout)
    flat: bool = True  # no model overrides the vertical contact (lumped): F_vertical = lam_c
    # (the rigid strips override it for their X and Z rows; their normal stays (0, 1, 0), so the
    # general path, lam_c times the normal's Y, gives the same numbers)


class PantographEnv(gym.Env):
    __doc__ = None  # set by _docs.document below

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 50}
    _DEFAULTS: dict = {}
    _TITLE = "pcenv/Pantograph-v0"

    def __init__(self, catenary="seed", pantograph_model="hybrid", speed_kmh=350.0, n_pantographs=1,
                 spacing_m=200.0, n_spans=None, start_m=None, section_m=None, control_dt_s=0.002, dt_s=0.001,
                 element_length_m=0.5, hht_alpha=-0.05, defects=(), surface_irregularity=None,
                 uplift_scale=1.0, tension_scale=1.0,
                 tension_scale_levels=None, sensor_noise_std=None, sensor_noise_scale=1.0,
                 sensor_cutoff_hz=None, history_len=5, action_history_len=3, actuator=None,
                 reward_weights=None, target_force_N=None, reward_cutoff_hz=None, observation="measured",
                 overrides=(), max_cached_systems=4, speed_weights=None, stepper_factory=None, render_mode=None):
        arguments = locals()  # (first: the arguments as given)
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise _bad("render_mode", render_mode, f"must be None or one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        # ---- the configuration, checked by the config loader (pcenv.envs.params)
        self.params = p = EnvParams.from_mapping({k: arguments[k] for k in EnvParams.names()})
        self.pantograph_model = p.pantograph_model
        pan_cfg = _pantograph_config(p.pantograph_model, p.catenary)
        self.n_pantographs = p.n_pantographs
        self.spacing_m = p.spacing_m
        offsets = tuple(i * self.spacing_m for i in range(self.n_pantographs))
        self.speed_range_kmh = p.speed_kmh
        self.speed_weights = p.speed_weights
        if p.speed_weights is not None:  # the draw's cumulative distribution over the bins
            w = np.asarray(p.speed_weights, dtype=float)
            self._speed_cdf = np.concatenate(([0.0], np.cumsum(w) / w.sum()))
        self.uplift_scale_range = p.uplift_scale
        self.tension_scale_range = p.tension_scale
        self.tension_scale_levels = p.tension_scale_levels
        self.control_dt_s = p.control_dt_s
        self.history_len = p.history_len
        self.action_history_len = p.action_history_len
        self.observation_mode = p.observation
        self.actuator_params = p.actuator
        self.reward_weights = dict(p.reward_weights)
        self.target_force_N = p.target_force_N
        self.reward_cutoff_hz = p.reward_cutoff_hz
        self.sensor_noise_std, self.sensor_cutoff_hz = dict(p.sensor_noise_std), dict(p.sensor_cutoff_hz)
        self.sensor_noise_scale = p.sensor_noise_scale
        self.max_cached_systems = p.max_cached_systems
        if stepper_factory is not None and not callable(stepper_factory):
            raise _bad("stepper_factory", stepper_factory, "must be None (the solver of solver.kind) or a callable")
        self.stepper_factory = stepper_factory  # None: the solver the scenario names (solver.kind), its settings
        self.overrides = p.overrides

        # ---- the scenario at the highest speed (validated by the loader), then our own checks
        catenary = p.catenary
        cat_ref = load_raw("catenary", catenary, "catenary") if isinstance(catenary, str) else copy.deepcopy(catenary)
        if not isinstance(cat_ref.get("mesh", {}), dict):
            raise _bad("catenary.mesh", cat_ref["mesh"], "must be a mapping of MeshParams fields")
        cat_ref.setdefault("mesh", {})["element_length_m"] = p.element_length_m
        if p.n_spans is not None:
            cat_ref["n_spans"] = p.n_spans  # before the overrides: "catenary.n_spans=..." there wins
        data = {
            "name": f"env-{catenary if isinstance(catenary, str) else 'custom'}-{p.pantograph_model}",
            "catenary": cat_ref, "pantograph": pan_cfg, "speed_kmh": self.speed_range_kmh[1],
            "pantograph_offsets_m": list(offsets), "band_hz": [0.0, 20.0],
            # the scenario names the solver the environment steps with (simulate() then agrees)
            "solver": {"kind": "reference" if stepper_factory is reference_stepper else "modal",
                       "dt_s": p.dt_s, "hht_alpha": p.hht_alpha},
            "irregularity": {"defects": [dict(d) if isinstance(d, dict) else d for d in p.defects]},
        }
        if p.start_m is not None:
            data["start_m"] = p.start_m
        if p.section_m is not None:
            data["section_m"] = list(p.section_m) if isinstance(p.section_m, tuple) else p.section_m
        # the environments' own contact normal (before the user's overrides, which may set it):
        # `undeformed` (ENV_CONTACT_NORMAL); the bundled pantograph files take `deformed`
        own = ([f"pantograph.contact_normal={ENV_CONTACT_NORMAL}",
                f"pantograph.contact_width_points={ENV_CONTACT_WIDTH_POINTS}"]
               if p.pantograph_model in ("rigid", "hybrid") else [])
        data = resolve_scenario_dict(data, [*own, *self.overrides])
        cat = from_dict(CatenaryParams, data["catenary"], "catenary")
        if "start_m" not in data or "section_m" not in data:
            start, section = _default_layout(catenary, cat, offsets)
            data.setdefault("start_m", start)
            data.setdefault("section_m", list(section))
        sec = data["section_m"]
        if isinstance(sec, (list, tuple)) and len(sec) == 2 and all(isinstance(v, (int, float)) for v in sec):
            data["end_m"] = float(sec[1]) + offsets[-1]
        else:
            data["end_m"] = cat.length_m  # the loader reports the bad section_m
        self.scenario: ScenarioParams = from_dict(ScenarioParams, data)
        s = self.scenario
        # the two built-in factories name a solver: they go through make_stepper like None does, so
        # solver.* overrides apply to them too; one that contradicts solver.kind is refused
        for factory, kind in ((reference_stepper, "reference"), (modal_stepper, "modal")):
            if stepper_factory is factory:
                if s.solver.kind != kind:
                    raise _bad("stepper_factory", factory.__name__,
                               f"selects the {kind} solver but solver.kind is {s.solver.kind!r} (from overrides); "
                               "give one of them")
                self.stepper_factory = None
        self.n_spans = s.catenary.n_spans
        self.dt_s = s.solver.dt_s
        self.hht_alpha = s.solver.hht_alpha
        self.section_m = tuple(s.section_m)
        self.start_m = s.start_m
        self.offsets_m = tuple(s.pantograph_offsets_m)
        n_sub = self.control_dt_s / self.dt_s
        self.n_substeps = int(round(n_sub))
        if self.n_substeps < 1 or abs(n_sub - self.n_substeps) > 1e-6:
            raise _bad("control_dt_s", control_dt_s,
                       f"must be a whole multiple of the solver time step dt_s={self.dt_s:g} s")
        width_points = getattr(s.pantograph, "contact_width_points", 1)
        if width_points != 1:
            raise _bad("pantograph.contact_width_points", width_points,
                       "the environments take one contact per strip (1); several across a strip's width are "
                       "for pcenv simulate and the studies")
        self._pantograph = build_pantograph(s.pantograph)
        self._coll_offsets = np.asarray(self._pantograph.collector_offsets_m, dtype=float)
        self.n_collectors = int(self._pantograph.n_collectors)
        self._h_min = float(np.min(np.diff(build_geometry(s.catenary).x_m)))
        self._span_m = s.catenary.span_length_m
        self._line_m = s.catenary.length_m
        Actuator(self.actuator_params, self.dt_s, self.n_pantographs)  # checks the delay against dt_s
        for v in self.speed_range_kmh:
            for t in self.tension_scale_range:
                self._check_episode(v, self.uplift_scale_range[0], t, "speed_kmh")
        if self.tension_scale_range[0] != 1.0:
            self._scenario_at(self.tension_scale_range[0], "tension_scale")
        self._surface = parse_surface(p.surface_irregularity, self.section_m, self._line_m)
        if self._surface is not None and self._surface.has_profile and s.irregularity.random_profile is not None:
            raise _bad("surface_irregularity", p.surface_irregularity,
                       "sets a random profile (profile_rms_m > 0) but the scenario has one already "
                       "(irregularity.random_profile, from overrides); give one of them")
        self.surface_irregularity = copy.deepcopy(p.surface_irregularity)

        # ---- spaces
        self.action_space = spaces.Box(-1.0, 1.0, (self.n_pantographs,), np.float32)
        self.sensing = Sensing(self.n_pantographs, self.n_collectors, self.history_len, self.action_history_len,
                               self.actuator_params.max_force_N, self.observation_mode == "privileged",
                               self.sensor_noise_std, self.sensor_noise_scale, self.sensor_cutoff_hz, self.dt_s,
                               self.start_m, self.offsets_m, self._span_m)
        self.observation_entries = self.sensing.entries
        self.observation_space = spaces.Box(self.sensing.low.astype(np.float32), self.sensing.high.astype(np.float32),
                                            dtype=np.float32)
        self._systems: OrderedDict = OrderedDict()
        self._ep: Episode | None = None
        self._view = None
        self._pending = None
        self._actions: list[np.ndarray] = []
        self._episode_rng_state = None
        self._episode_options: dict = {}

    # ------------------------------------------------------------------ public helpers
    @property
    def observation_names(self) -> list[str]:
        return [x.name for x in self.observation_entries]

    def target_force_at(self, speed_kmh: float) -> float:
        """Target mean contact force (N) at a speed: ``target_force_N`` or EN 50367's F_m."""
        return self.target_force_N if self.target_force_N is not None else target_mean_force_N(speed_kmh)

    def episode_steps(self, speed_kmh: float) -> int:
        """Control steps of an episode at this speed (the last pantograph leaves the section)."""
        dist = self.section_m[1] + self.offsets_m[-1] - self.start_m
        return int(math.ceil(dist / (speed_kmh / 3.6 * self.control_dt_s) - 1e-9))

    @property
    def episode_irregularity(self):
        """The :class:`~pcenv.config.schema.IrregularityParams` of the current (or just finished)
        episode: the scenario's, plus what ``surface_irregularity`` drew for it.
        ``dataclasses.replace(env.scenario, irregularity=env.episode_irregularity)`` is the
        scenario :func:`pcenv.simulate` runs the same episode of (with action 0)."""
        self._resume()
        ep = self._ep
        if ep is None or isinstance(ep, _Finished):
            raise RuntimeError("call reset() before episode_irregularity")
        return ep.irregularity

    def episode_record(self) -> dict:
        """Solver-rate record of the current (or just finished) episode, copies: ``t_s`` (n,),
        ``contact_force_N`` (n, n_pantographs, n_collectors), ``pantograph_force_N`` and
        ``actuator_force_N`` (n, n_pantographs), ``position_m`` (n, n_pantographs)."""
        self._resume()
        ep = self._ep
        if ep is None or isinstance(ep, _Finished):
            raise RuntimeError("call reset() before episode_record()")
        return ep.record(self.start_m, self.offsets_m, self.n_collectors)

    # ------------------------------------------------------------------ checks
    def _check_episode(self, v: float, uplift: float, tension: float, what: str) -> None:
        """Raise ValueError (naming ``what``) if an episode at these values cannot run."""
        s = self.scenario
        if v / 3.6 * self.dt_s > self._h_min:
            raise _bad(what, v, f"too fast for dt_s={self.dt_s:g} s: the contact point would cross more than one "
                                f"element ({self._h_min:.3g} m) per step; use at most "
                                f"{self._h_min / self.dt_s * 3.6:.0f} km/h or a smaller dt_s")
        w = s.catenary.contact_wire
        c = math.sqrt(w.tension_N * tension / w.mass_per_length_kg_m)
        if v / 3.6 >= 0.95 * c:
            raise _bad(what, v, f"must be below 95% of the contact wire's wave speed ({0.95 * c * 3.6:.0f} km/h "
                                f"at tension scale {tension:g})")
        if self._pantograph.uplift_N(v) * uplift <= 0:
            raise _bad(what, v, "the pantograph's static plus aerodynamic uplift must be positive at this speed")
        # the episode ends within one control step after the last pantograph leaves the section
        x_end = (self.section_m[1] + self.offsets_m[-1] + v / 3.6 * self.control_dt_s
                 + float(self._coll_offsets.max()))
        if x_end > self._line_m:
            raise _bad(what, v, f"the leading collector would leave the {self._line_m:g} m line ({x_end:.2f} m) "
                                "before the episode ends; end section_m earlier")
        if self.start_m - self.offsets_m[-1] + float(self._coll_offsets.min()) < 0:
            raise _bad("start_m", self.start_m, "the last pantograph's collectors would start before the line")

    def _scenario_at(self, tension_scale: float, what: str = "tension_scale") -> ScenarioParams:
        if tension_scale == 1.0:
            return self.scenario
        d = to_dict(self.scenario)
        d["catenary"]["contact_wire"]["tension_N"] *= tension_scale
        try:
            return from_dict(ScenarioParams, d)
        except ValueError as exc:
            raise _bad(what, tension_scale, f"gives an invalid scenario ({exc})") from None

    def _check_action(self, action) -> np.ndarray:
        n = self.n_pantographs
        allowed = f"must be a numeric array of shape ({n},), one value in [-1, 1] per pantograph"
        try:
            raw = np.asarray(action)
        except Exception:  # ragged nesting, objects numpy cannot read
            raise ValueError(f"action={_short(action)}: {allowed}") from None
        kind = raw.dtype.kind
        if kind == "O":  # Python numbers numpy keeps as objects (ints beyond int64, fractions)
            if not all(isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_)) for x in raw.flat):
                raise ValueError(f"action={_short(action)}: {allowed} (integers or floats)")
            # exact integers and fractions are clipped before conversion: 10**400 is out of range, not inf
            raw = np.array([float(min(max(x, -1), 1)) if isinstance(x, numbers.Rational) else float(x)
                            for x in raw.flat]).reshape(raw.shape)
        elif kind not in "iuf":  # bool, complex, strings, bytes, dates
            raise ValueError(f"action={_short(action)} has dtype {raw.dtype}: {allowed} (integers or floats)")
        if raw.shape != (n,):
            raise ValueError(f"action has shape {raw.shape}: must have shape ({n},), "
                             "one value in [-1, 1] per pantograph")
        if not np.isfinite(raw).all():
            raise ValueError(f"action={_short(raw.tolist())}: must be finite (NaN/inf given); values in [-1, 1], "
                             "out-of-range values are clipped")
        # clipped in the given dtype first (a float16 or long double beyond float64's range is out of range)
        return np.minimum(np.maximum(raw, -1.0), 1.0).astype(float)  # (np.clip: the same, 3x the overhead)

    def _check_options(self, options) -> dict:
        if options is None:
            return {}
        if not isinstance(options, dict):
            raise _bad("options", options, f"must be None or a dict with keys among {list(RESET_OPTIONS)}")
        out = {}
        for key, value in options.items():
            if key not in RESET_OPTIONS:
                raise _bad(f"options[{key!r}]", value, f"unknown option; allowed are {list(RESET_OPTIONS)}")
            if key == "irregularity_seed":
                if self._surface is None:
                    raise _bad("options['irregularity_seed']", value,
                               "needs surface_irregularity (the environment draws no irregularity without it)")
                if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
                        or not 0 <= value <= SEED_MAX:
                    raise _bad("options['irregularity_seed']", value, "must be an integer in [0, 2**63 - 1]")
                out[key] = int(value)
                continue
            out[key] = _number(f"options[{key!r}]", value, "must be a finite number > 0")
        return out

    # ------------------------------------------------------------------ systems
    def _entry(self, tension: float, uplift: float, speed: float, surface=None) -> _Entry:
        """The cached system of this tension, at this uplift and speed, its stepper reset; with
        ``surface`` (IrregularityParams) its running surface is that one's."""
        key = float(tension)
        entry = self._systems.get(key)
        if entry is None:
            sc = self._scenario_at(tension)
            system = build_env_system(sc, speed, uplift, surface)
            stepper = (make_stepper(system, sc.solver) if self.stepper_factory is None
                       else self.stepper_factory(system, self.dt_s, self.hht_alpha))
            entry = _Entry(system, stepper, uplift, surface)
            entry.pans = self._pans(system)
            entry.mass = np.concatenate([p.mass for p in entry.pans])
            entry.layout = SensorLayout(entry.pans)
            entry.flat = all(type(pg).contact_geometry is Pantograph.contact_geometry for pg in system.pantographs)
            self._systems[key] = entry
            while len(self._systems) > self.max_cached_systems:
                self._systems.popitem(last=False)
            return entry
        self._systems.move_to_end(key)
        fresh = False  # the stepper was just reset at the system's speed
        if surface is not None and surface != entry.surface:
            setter = getattr(entry.stepper, "set_surface_profile", None)
            if setter is None:
                raise ValueError(f"surface_irregularity: the stepper {type(entry.stepper).__name__} of stepper_factory "
                                 "has no set_surface_profile(profile), which a new irregularity per episode needs")
            setter(episode_profile(surface, self._line_m))  # (it resets the stepper)
            entry.surface = surface
            fresh = True
        if uplift != entry.uplift_scale:
            for pg in entry.system.pantographs:
                pg.uplift_scale = uplift
            # a speed change re-solves the static state (with the new uplift); no refactorisation
            entry.stepper.reset(float(np.nextafter(speed, 0.0)))
            entry.uplift_scale = uplift
            fresh = False
        if not (fresh and speed == entry.system.speed_kmh):
            entry.stepper.reset(speed)
        return entry

    def _pans(self, system) -> list[_Pan]:
        out = []
        for i, pg in enumerate(system.pantographs):
            rows = np.stack([np.asarray(pg.sensor_rows(j), dtype=float)[1] for j in range(pg.n_collectors)])
            up = np.asarray(pg.uplift_dofs, dtype=float)
            fdir = up if self.actuator_params.location == "frame" else np.asarray(pg.contact_rows, float).mean(axis=0)
            nz = np.flatnonzero(fdir)
            off = system.pantograph_offsets[i]
            out.append(_Pan(off, pg.n_dof, rows, np.asarray(pg.collector_mass_kg, float), up / float(up @ up),
                            nz + off, fdir[nz].copy(), nz + off - system.catenary.n_dof))
        return out

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._ep = None
        self._pending = None
        opts = self._check_options(options)
        self._episode_rng_state = copy.deepcopy(self.np_random.bit_generator.state)
        self._episode_options = dict(opts)
        self._actions = []
        obs, info = self._begin(opts)
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(self, action):
        self._resume()
        ep = self._ep
        if ep is None:
            raise RuntimeError("call reset() before step()")
        if ep.done:
            raise RuntimeError("the episode is over (terminated or truncated); call reset()")
        a = self._check_action(action)
        self._actions.append(a.copy())
        out = self._advance(a)
        if self.render_mode == "human":
            every = max(1, round(1.0 / (self.metadata["render_fps"] * self.control_dt_s)))
            if ep.k % every == 0 or ep.done:
                self.render()
        return out

    # ------------------------------------------------------------------ episode internals
    def _sample(self, lo: float, hi: float) -> float:
        return float(self.np_random.uniform(lo, hi)) if hi > lo else lo

    def _speed_draw(self) -> float:
        """The episode's speed: uniform over the range, or with ``speed_weights`` piecewise uniform
        over its equal bins (one uniform number mapped through the inverse distribution, so the
        draws after it come from the same stream either way)."""
        lo, hi = self.speed_range_kmh
        if self.speed_weights is None or not hi > lo:
            return self._sample(lo, hi)
        cdf = self._speed_cdf
        u = float(self.np_random.uniform(0.0, 1.0))
        # cdf[k] <= u < cdf[k + 1] holds for a bin of positive weight only (an empty bin has
        # cdf[k] == cdf[k + 1]); the clamp covers a last cdf entry a rounding below 1
        k = min(int(np.searchsorted(cdf, u, side="right")) - 1, cdf.size - 2)
        share = (u - cdf[k]) / (cdf[k + 1] - cdf[k])
        width = (hi - lo) / (cdf.size - 1)
        return float(min(hi, lo + (k + min(max(share, 0.0), 1.0)) * width))

    def _begin(self, opts: dict):
        v = self._speed_draw()
        up = self._sample(*self.uplift_scale_range)
        t = self._sample(*self.tension_scale_range)
        if self.tension_scale_levels is not None and self.tension_scale_range[1] > self.tension_scale_range[0]:
            levels = np.linspace(*self.tension_scale_range, self.tension_scale_levels)
            t = float(levels[int(np.argmin(np.abs(levels - t)))])
        irr_seed = surface = drawn = None
        if self._surface is not None:  # drawn after the others: without it the stream is as before
            irr_seed = int(self.np_random.integers(0, SEED_MAX, endpoint=True))
        v = opts.get("speed_kmh", v)
        up = opts.get("uplift_scale", up)
        t = opts.get("tension_scale", t)
        irr_seed = opts.get("irregularity_seed", irr_seed)
        if opts:
            name = "options['speed_kmh']" if "speed_kmh" in opts else "options"
            self._check_episode(v, up, t, name)
            self._scenario_at(t, "options['tension_scale']")
        if self._surface is not None:
            surface, drawn = draw_surface(self._surface, irr_seed, self.scenario.irregularity)
        entry = self._entry(t, up, v, surface)
        n_steps = self.episode_steps(v)
        act = Actuator(self.actuator_params, self.dt_s, self.n_pantographs)
        ep = Episode(v, up, t, self.target_force_at(v), n_steps, entry, act)
        ep.irregularity = self.scenario.irregularity if surface is None else surface
        n_p = self.n_pantographs
        ep.allocate(self.n_substeps, n_p, self.n_collectors)
        true = self.sensing.sense(entry, np.zeros(n_p))
        ep.filt = self.sensing.filter_start(true)
        ep.append(entry.stepper.t_s, true, n_p, self.n_collectors)
        ep.prev_action = np.zeros(n_p)
        ep.command_N = np.zeros(n_p)
        if self.reward_cutoff_hz is not None:
            from scipy.signal import butter, sosfilt_zi

            self._reward_sos = butter(2, self.reward_cutoff_hz, fs=1.0 / self.dt_s, output="sos")
            zi = sosfilt_zi(self._reward_sos)
            ep.reward_zi = np.stack([zi * f for f in ep.rec_F[0]], axis=-1)  # (n_sections, 2, n_p)
        ep.act_hist = np.zeros((self.action_history_len, n_p))
        ep.ft_hist = np.zeros((self.history_len, n_p * self.n_collectors))
        self._ep = ep
        meas = self.sensing.measure(ep.filt, self.np_random)
        ep.ft_hist[:] = meas["force_N"]
        obs = self.sensing.observation(ep, meas, true)
        info = {
            "speed_kmh": v, "uplift_scale": up, "tension_scale": t, "target_force_N": ep.target_N,
            "n_steps": n_steps, **self._state_info(ep, true),
        }
        if surface is not None:
            info["irregularity_seed"] = irr_seed
            info["surface_irregularity"] = drawn
        return obs, info

    def _state_info(self, ep: Episode, true: dict) -> dict:
        n_p, nc = self.n_pantographs, self.n_collectors
        t = ep.entry.stepper.t_s
        fc = true["contact_N"].reshape(n_p, nc)
        return {
            "t_s": float(t),
            "position_m": np.array(ep.positions_m(t, self.start_m, self.offsets_m)),
            "contact_force_N": fc.copy(),
            "pantograph_force_N": fc.sum(axis=1),
            "actuator_force_N": true["actuator_N"].copy(),
        }

    def _advance(self, a: np.ndarray):
        ep = self._ep
        entry, st = ep.entry, ep.entry.stepper
        n_p, nc, n = self.n_pantographs, self.n_collectors, entry.system.n_dof
        cmd = action_to_command_N(a, self.actuator_params.max_force_N)
        ep.command_N = cmd.copy()
        error = None
        i0 = ep.n_rec
        sensing = self.sensing
        filtering = sensing.filtering
        step_pan = _pantograph_step(st)
        n_f = n - entry.system.catenary.n_dof if step_pan is not None else n
        for _ in range(self.n_substeps):
            f_act = ep.actuator.step(cmd)
            force = np.zeros(n_f)
            for p, pan in enumerate(entry.pans):
                force[pan.idx_p if step_pan is not None else pan.idx] += f_act[p] * pan.w
            try:
                if step_pan is not None:
                    step_pan(force)
                else:
                    st.step(force)
            except SimulationError as exc:
                error = str(exc)
                break
            i = ep.n_rec
            ep.rec_t[i] = st.t_s
            ep.rec_Fc[i] = st.lam_c if entry.flat else sensing.contact_force(entry)
            ep.rec_act[i] = f_act
            ep.n_rec = i + 1
            if filtering:
                true = sensing.sense(entry, f_act, ep.rec_Fc[i])
                sensing.filter_step(ep.filt, true)
        i1 = ep.n_rec
        ep.rec_F[i0:i1] = ep.rec_Fc[i0:i1].reshape(i1 - i0, n_p, nc).sum(axis=2)
        if not (filtering and error is None):  # (filtering: the last substep sensed this state already)
            true = sensing.sense(entry, ep.rec_act[i1 - 1], ep.rec_Fc[i1 - 1])
        if not filtering:
            ep.filt = sensing.filter_start(true)
        ep.k += 1
        terminated = error is not None
        truncated = (not terminated) and ep.k >= ep.n_steps
        ep.done = terminated or truncated
        F_pan = ep.rec_F[i0:i1]
        F_rew = F_pan
        if self.reward_cutoff_hz is not None and i1 > i0:
            from scipy.signal import sosfilt

            F_rew, ep.reward_zi = sosfilt(self._reward_sos, F_pan, axis=0, zi=ep.reward_zi)
            # (sosfilt along axis 0 returns a column-major view, which numpy's sums would add column
            # by column: in rows, the order of every other sum of the step's samples and the batch's)
            F_rew = np.ascontiguousarray(F_rew)
        terms = reward_terms(
            self.reward_weights, F_rew, ep.rec_Fc[i0:i1], ep.rec_act[i0:i1],
            self.actuator_params.max_force_N, a, ep.prev_action, ep.target_N,
            steps_left=ep.n_steps - ep.k + 1 if terminated else 0, failed=terminated, raw_force_N=F_pan)
        reward = total_reward(terms)
        meas = sensing.measure(ep.filt, self.np_random)
        ep.prev_action = a.copy()
        if self.action_history_len:
            ep.act_hist[1:] = ep.act_hist[:-1].copy()
            ep.act_hist[0] = a
        obs = sensing.observation(ep, meas, true)
        if self.history_len:
            ep.ft_hist[1:] = ep.ft_hist[:-1].copy()
            ep.ft_hist[0] = meas["force_N"]
        info = {**self._state_info(ep, true), "command_force_N": cmd.copy(),
                "mean_pantograph_force_N": _mean_of_steps(F_pan) if i1 > i0 else ep.rec_F[i1 - 1].copy(),
                "target_force_N": ep.target_N, "speed_kmh": ep.speed_kmh}
        for name in REWARD_TERMS:
            info[f"reward_{name}"] = terms[name]
        if terminated:
            info["error"] = error
        if truncated:
            info["episode_metrics"] = ep.metrics(self.start_m, self.offsets_m, self.section_m,
                                                 self.scenario.band_hz)
        return obs, reward, terminated, truncated, info

    # ------------------------------------------------------------------ rendering
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; make the env with render_mode='rgb_array' "
                            "or 'human'")
            return None
        self._resume()
        ep = self._ep
        if ep is None or isinstance(ep, _Finished):
            raise RuntimeError("call reset() before render()")
        if self._view is None or self._view.system is not ep.entry.system:
            from pcenv.envs.render import WireView

            if self._view is not None:
                self._view.close()
            self._view = WireView(ep.entry.system, self.render_mode)
            self._view.system = ep.entry.system
        n = ep.n_rec
        t = ep.rec_t[:n]
        xs = ep.positions_m(t, self.start_m, self.offsets_m)
        pos = [x[-1] for x in xs]
        return self._view.draw(ep.entry.stepper.u, pos, float(t[-1]), xs, [ep.rec_F[:n, p] for p in
                               range(self.n_pantographs)], ep.target_N,
                               f"{self.scenario.name}  {ep.speed_kmh:.0f} km/h")

    def close(self):
        if self._view is not None:
            self._view.close()
            self._view = None

    # ------------------------------------------------------------------ pickling
    def __getstate__(self):
        state = self.__dict__.copy()
        ep = state.pop("_ep", None)
        pending = state.get("_pending")
        if ep is not None and not ep.done:
            pending = (self._episode_rng_state, dict(self._episode_options), [a.copy() for a in self._actions],
                       copy.deepcopy(self.np_random.bit_generator.state))
        state["_pending"] = pending
        state["_ep_done"] = ep is not None and ep.done
        state["_systems"] = OrderedDict()
        state["_view"] = None
        return state

    def __setstate__(self, state):
        done = state.pop("_ep_done", False)
        self.__dict__.update(state)
        self._ep = None
        if done:  # a finished episode: stepping asks for reset(), as in the original
            self._ep = _Finished()

    def _resume(self) -> None:
        """Rebuild an episode that was in progress when the environment was pickled (by replay)."""
        if self._pending is None:
            return
        rng_state, opts, actions, rng_now = self._pending
        self._pending = None
        self.np_random.bit_generator.state = copy.deepcopy(rng_state)
        self._begin(opts)
        for a in actions:
            self._advance(a)
        self._actions = actions
        if self.np_random.bit_generator.state != rng_now:  # pragma: no cover - a bug, not input
            raise RuntimeError("replay of the pickled episode diverged from the original")


class _Finished:
    done = True


class DoublePantographEnv(PantographEnv):
    __doc__ = None
    _TITLE = "pcenv/DoublePantograph-v0"

    def __init__(self, **kwargs):
        super().__init__(**{**self._DEFAULTS, **kwargs})


class PantographLiteEnv(PantographEnv):
    __doc__ = None
    _TITLE = "pcenv/PantographLite-v0"

    def __init__(self, **kwargs):
        super().__init__(**{**self._DEFAULTS, **kwargs})


_PRESETS = load_presets([c._TITLE for c in (PantographEnv, DoublePantographEnv, PantographLiteEnv)],
                        PantographEnv.__init__)
if _PRESETS[PantographEnv._TITLE]:  # its defaults are its signature's (the base class applies no preset)
    raise ValueError(f"presets: {PantographEnv._TITLE} must be empty; change PantographEnv's defaults instead")
for _cls in (DoublePantographEnv, PantographLiteEnv):
    _cls._DEFAULTS = _PRESETS[_cls._TITLE]
_docs.document(PantographEnv, DoublePantographEnv, PantographLiteEnv)

"""The interface every controller and learned policy shares, and the observation decoder.

A controller maps an environment's observation to an action in [-1, 1] per pantograph, with the
stable-baselines3 signature ``predict(obs, state=None, episode_start=None, deterministic=True) ->
(action, state)``, so SB3 policies and classical controllers are evaluated by the same loop.
Classical controllers keep their memory (integrators, filters, learned tables) inside the object:
``reset()`` clears it, as does ``episode_start`` (True for a row starts that row afresh).
They see only the measured observation, decoded from its names and scales (:class:`ObsLayout`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from pcenv.envs.reward import target_mean_force_N


@dataclass(frozen=True)
class ObsLayout:
    """Where each measured signal sits in an environment's observation, and its scale.

    Index arrays are (n_pantographs, n_collectors) for the per-collector signals and
    (n_pantographs,) for the others; multiply an entry by its scale for SI units.
    """

    n_pantographs: int
    n_collectors: int
    F_t: np.ndarray
    a_strip: np.ndarray
    frame_disp: np.ndarray
    frame_vel: np.ndarray
    actuator_force: np.ndarray
    speed: np.ndarray
    span_sin: np.ndarray
    span_cos: np.ndarray
    scale: np.ndarray  # (obs_dim,) physical value per unit of observation
    collector_mass_kg: np.ndarray  # (n_collectors,)
    max_force_N: float
    control_dt_s: float
    span_length_m: float
    target_force_N: float | None  # the env's fixed target, None: EN 50367 F_m at the speed
    location: str

    @classmethod
    def from_env(cls, env) -> "ObsLayout":
        """Read the layout of a pcenv environment (wrapped or not)."""
        u = getattr(env, "unwrapped", env)
        names = list(u.observation_names)
        where = {n: i for i, n in enumerate(names)}
        n_p, n_c = int(u.n_pantographs), int(u.n_collectors)

        def idx(field: str, per_collector: bool) -> np.ndarray:
            if per_collector:
                return np.array([[where[f"p{p}.{field}[{j}]"] for j in range(n_c)] for p in range(n_p)])
            return np.array([where[f"p{p}.{field}"] for p in range(n_p)])

        return cls(n_p, n_c, idx("F_t", True), idx("a_strip", True), idx("frame_disp", False),
                   idx("frame_vel", False), idx("actuator_force", False), idx("speed", False),
                   idx("span_sin", False), idx("span_cos", False),
                   np.array([e.scale for e in u.observation_entries], dtype=float),
                   np.asarray(u._pantograph.collector_mass_kg, dtype=float),
                   float(u.actuator_params.max_force_N), float(u.control_dt_s), float(u._span_m),
                   u.target_force_N, u.actuator_params.location)

    def contact_force_N(self, obs: np.ndarray) -> np.ndarray:
        """Estimated contact force per pantograph (B, n_p): sum over collectors of F_t + M_t a."""
        s = self.scale
        ft = obs[:, self.F_t] * s[self.F_t]
        acc = obs[:, self.a_strip] * s[self.a_strip]
        return (ft + self.collector_mass_kg * acc).sum(axis=2)

    def physical(self, obs: np.ndarray, name: str) -> np.ndarray:
        """A per-pantograph signal in SI units (B, n_p)."""
        i = getattr(self, name)
        return obs[:, i] * self.scale[i]

    def speed_kmh(self, obs: np.ndarray) -> np.ndarray:
        return self.physical(obs, "speed")

    def span_phase(self, obs: np.ndarray) -> np.ndarray:
        """Position within the span as a phase in [0, 2 pi) (B, n_p)."""
        return np.mod(np.arctan2(obs[:, self.span_sin], obs[:, self.span_cos]), 2.0 * math.pi)

    def target_N(self, speed_kmh: np.ndarray) -> np.ndarray:
        """The target mean force per row (N): the env's ``target_force_N``, or EN 50367's F_m at the
        speed (:func:`pcenv.envs.reward.target_mean_force_N`, as the reward's)."""
        if self.target_force_N is not None:
            return np.full_like(speed_kmh, self.target_force_N)
        return target_mean_force_N(np.asarray(speed_kmh, dtype=float))


class Controller:
    """Base class: a controller built for one environment's layout (``ObsLayout``).

    Subclasses set ``Params`` (a frozen dataclass of their tunable gains) and implement
    ``_act(obs, fresh) -> force_N`` on a batch (B, obs_dim) -> (B, n_pantographs) in newtons;
    ``fresh`` (B,) marks rows whose episode starts now. The action is the force divided by the
    actuator's maximum, clipped to [-1, 1].
    """

    name = "controller"
    Params: type = None  # type: ignore[assignment]

    def __init__(self, layout: ObsLayout, params=None, **gains):
        self.layout = layout
        if params is None:
            params = self.Params(**gains) if self.Params is not None else None
        elif gains:
            raise ValueError(f"{self.name}: give params or gains, not both")
        self.params = params
        self._batch = 0

    @classmethod
    def for_env(cls, env, **gains) -> "Controller":
        return cls(ObsLayout.from_env(env), **gains)

    @classmethod
    def param_names(cls) -> list[str]:
        return [f.name for f in fields(cls.Params)] if cls.Params is not None else []

    def reset(self) -> None:
        """Forget everything learned or integrated (the next call starts afresh)."""
        self._batch = 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        x = np.asarray(obs, dtype=float)
        single = x.ndim == 1
        if single:
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != self.layout.scale.size:
            raise ValueError(f"{self.name}: observation of shape {np.shape(obs)}; expected "
                             f"({self.layout.scale.size},) or (batch, {self.layout.scale.size})")
        fresh = np.zeros(x.shape[0], dtype=bool)
        if x.shape[0] != self._batch:
            self._allocate(x.shape[0])
            self._batch = x.shape[0]
            fresh[:] = True
        if episode_start is not None:
            fresh |= np.asarray(episode_start, dtype=bool).reshape(-1)
        force = self._act(x, fresh)
        action = np.minimum(np.maximum(force / self.layout.max_force_N, -1.0), 1.0).astype(np.float32)
        return (action[0] if single else action), state

    def _allocate(self, batch: int) -> None:
        """Create per-row memory for ``batch`` rows (called on the first call and batch changes)."""

    def _act(self, obs: np.ndarray, fresh: np.ndarray) -> np.ndarray:
        raise NotImplementedError

"""stable-baselines3's VecEnv over pcenv's native vector environments (one compiled call per step).

:class:`NativeVecEnv` makes ``gym.make_vec(env_id, num_envs, vectorization_mode="vector_entry_point",
autoreset_mode="same_step", ...)`` and gives SB3 what its own ``DummyVecEnv`` of Monitor-wrapped
environments gives: auto-reset at the last step with ``terminal_observation`` and
``TimeLimit.truncated`` in that copy's info, and ``episode`` ({"r", "l", "t"}: return, length,
seconds since the start) there, which SB3's logger reads. ``info_keys`` names the environment's
info entries to copy into the per-copy dicts too (``episode_metrics`` by default; every key costs
Python per copy and step). VecNormalize and the SB3 algorithms work on top of it.

With ``residual`` (a resolved spec, :mod:`agents.residual`) it is the batched twin of
:class:`agents.residual.ResidualWrapper` on every copy: one controller holds a row per copy, the
network sees the observation with the controller's action appended, and its action is combined by
the same :class:`~agents.residual.ResidualComposer`. At a copy's last step the controller's action
on the final observation (appended to ``terminal_observation``) is taken from a copy of the
controller, so that the other rows advance once per step, as each wrapper's controller does.
"""

from __future__ import annotations

import copy
import time

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv


class NativeVecEnv(VecEnv):
    """``num_envs`` copies of ``env_id`` (made with ``env_kwargs``) in one pcenv vector environment."""

    def __init__(self, env_id: str, num_envs: int, env_kwargs: dict | None = None, threads: int = 1,
                 info_keys: tuple[str, ...] = ("episode_metrics",), residual: dict | None = None):
        import gymnasium as gym

        import pcenv  # noqa: F401  (registers the ids)

        self.venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                                 threads=threads, autoreset_mode="same_step", **dict(env_kwargs or {}))
        self.env_id, self.info_keys = env_id, tuple(info_keys)
        self.render_mode = None
        obs_space = self.venv.single_observation_space
        self.composer = None
        if residual is not None:
            from agents.residual import ResidualComposer, residual_names

            single = self.venv.unwrapped.env
            self.composer = ResidualComposer(residual, single)
            n = self.composer.n_actions
            obs_space = gym.spaces.Box(low=np.concatenate([obs_space.low, -np.ones(n)]).astype(np.float32),
                                       high=np.concatenate([obs_space.high, np.ones(n)]).astype(np.float32),
                                       dtype=np.float32)
            self.observation_names = list(single.observation_names) + residual_names(single)
            self._base = np.zeros((num_envs, n), dtype=np.float32)
        super().__init__(num_envs, obs_space, self.venv.single_action_space)
        self._actions = None
        self._ret = np.zeros(num_envs)
        self._len = np.zeros(num_envs, dtype=np.int64)
        self._t0 = time.time()

    # ------------------------------------------------------------------ the VecEnv API
    def reset(self):
        seeds = self._seeds
        seed = None if all(s is None for s in seeds) else seeds
        opts = self._options[0] if self._options and all(o == self._options[0] for o in self._options) else None
        if opts is None and any(self._options):
            raise ValueError("NativeVecEnv: reset options must be the same for every copy (set_options(dict))")
        obs, info = self.venv.reset(seed=seed, options=opts or None)
        self.reset_infos = [self._one(info, b) for b in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        self._ret[:] = 0.0
        self._len[:] = 0
        if self.composer is not None:
            self.composer.reset()
            self._base = self.composer.base_action(obs, episode_start=np.ones(self.num_envs, dtype=bool))
            return self.composer.augment(obs, self._base)
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        actions = self._actions.reshape(self.num_envs, -1)
        if self.composer is not None:
            actions = self.composer.combine(self._base, actions)
        obs, rew, term, trunc, info = self.venv.step(actions)
        self._ret += rew
        self._len += 1
        dones = term | trunc
        infos = [{} for _ in range(self.num_envs)]
        final_obs, final_info = info.get("final_obs"), info.get("final_info", {})
        if self.composer is not None:
            if dones.any():  # the controller's action on the final observations, from a copy of it
                last = obs.copy()
                for b in np.flatnonzero(dones).tolist():
                    last[b] = final_obs[b]
                shadow = copy.deepcopy(self.composer)
                base_final = shadow.base_action(last)
            self._base = self.composer.base_action(obs, episode_start=dones)
            obs = self.composer.augment(obs, self._base)
        if any(key in info for key in self.info_keys):  # the entries of copies that go on
            for b in np.flatnonzero(~dones).tolist():
                infos[b] = self._one(info, b)
        for b in np.flatnonzero(dones).tolist():
            self.reset_infos[b] = self._one(info, b)  # (the top level: the new episode's reset info)
            one = self._one(final_info, b)
            one["terminal_observation"] = (final_obs[b] if self.composer is None
                                           else self.composer.augment(final_obs[b], base_final[b]))
            one["TimeLimit.truncated"] = bool(trunc[b] and not term[b])
            one["episode"] = {"r": round(float(self._ret[b]), 6), "l": int(self._len[b]),
                              "t": round(time.time() - self._t0, 6)}
            infos[b] = one
            self._ret[b] = 0.0
            self._len[b] = 0
        return obs, rew.astype(np.float32), dones, infos

    def _one(self, info: dict, b: int) -> dict:
        """Copy b's entries of the keys ``info_keys`` of a vector info."""
        out = {}
        for key in self.info_keys:
            if key in info and info[f"_{key}"][b]:
                v = info[key]
                out[key] = {k: x[b] for k, x in v.items() if not k.startswith("_")} if isinstance(v, dict) else v[b]
        return out

    def close(self) -> None:
        self.venv.close()

    # attributes and methods: those of the single environment that configures every copy
    def get_attr(self, attr_name: str, indices=None) -> list:
        return [getattr(self.venv.env, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        raise AttributeError(f"NativeVecEnv: cannot set {attr_name!r}: the copies share one configuration; "
                             "make the environment again with other env_kwargs")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        raise AttributeError(f"NativeVecEnv: no per-copy method {method_name!r}: the copies are rows of one batch")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

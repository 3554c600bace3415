"""Environment factories for training (module-level, so SubprocVecEnv workers can unpickle them)."""

from __future__ import annotations

import functools


def make_env(env_id: str, env_kwargs: dict, monitor: bool = True, residual: dict | None = None):
    """``gym.make(env_id, **env_kwargs)``, wrapped for a residual policy (``residual``: a resolved
    spec, agents/residual.py) and in SB3's Monitor (episode return and length)."""
    import gymnasium as gym

    import pcenv  # noqa: F401  (registers the ids in a fresh worker process)

    env = gym.make(env_id, **env_kwargs)
    if residual is not None:
        from agents.residual import residual_wrapper_class

        env = residual_wrapper_class()(env, residual)
    if monitor:
        from stable_baselines3.common.monitor import Monitor

        env = Monitor(env)
    return env


def make_vec_env(env_id: str, env_kwargs: dict, n_envs: int, vec_env: str = "auto",
                 start_method: str = "forkserver", residual: dict | None = None, env_threads: int = 1):
    """DummyVecEnv for one environment, SubprocVecEnv (``start_method`` workers) for several, or
    with ``vec_env="native"`` pcenv's own vector environment (all copies in one compiled call per
    step, on ``env_threads`` threads; :mod:`agents.vec_env`).

    Each worker process builds its own catenary systems (their modal bases come from the disk cache,
    ``$PCENV_CACHE_DIR``, once one process has computed them)."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if vec_env == "native":
        from agents.vec_env import NativeVecEnv

        return NativeVecEnv(env_id, n_envs, env_kwargs, threads=env_threads, residual=residual)

    fns = [functools.partial(make_env, env_id, env_kwargs, residual=residual) for _ in range(n_envs)]
    if vec_env == "subproc" or (vec_env == "auto" and n_envs > 1):
        return SubprocVecEnv(fns, start_method=start_method)
    return DummyVecEnv(fns)

"""Self-contained policy files: an SB3 zip with a ``pcenv.json`` member, and their loader.

A policy file is the zip that stable-baselines3 writes (``data``, ``policy.pth``, ...) with one more
member, ``pcenv.json`` (SB3's loader reads only ``data`` and the ``.pth`` members, so it ignores it):

- ``format`` ("pcenv-policy"), ``format_version`` (1), ``name``, ``algo``, ``env_id``, ``seed``,
  ``num_timesteps``, ``pcenv_version``, ``sb3_version``;
- ``env_kwargs``: the ``gym.make`` arguments of training (ranges and perturbations included);
- ``eval_env_kwargs``: the arguments the policy's inputs and outputs depend on (observation mode,
  actuator, history lengths, control period, number of pantographs), to pass when evaluating;
- ``observation_space`` / ``action_space``: ``{"shape": [...]}``; ``observation_names``;
- ``obs_normalization``: null, or VecNormalize's observation statistics ``{mean, var, epsilon,
  clip_obs, count}``: :meth:`PolicyController.predict` applies them, so raw observations go in;
- ``residual`` (absent or null for a plain policy): ``{controller, scale, params}`` of a residual
  policy (:mod:`agents.residual`): the network takes the observation with the controller's action
  appended and its output, times ``scale``, is added to that action. The controller is rebuilt
  from ``params`` on the evaluation environment (:meth:`PolicyController.bind`).

Importing this module does not import torch or stable-baselines3; :func:`load_policy` does.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np

from pcenv.errors import ConfigError, first_line

POLICY_MEMBER = "pcenv.json"
FORMAT = "pcenv-policy"
FORMAT_VERSION = 1
RESIDUAL_FORMAT_VERSION = 2  # a residual policy's file: a reader that predates them refuses it cleanly
ALGOS = ("ppo", "sac", "td3")


class PolicyFileError(ConfigError):
    """A policy file that cannot be used, or an environment that does not fit it (one line)."""

    def __init__(self, message: str, path: str = "policy", value=None):
        self.path, self.value, self.allowed = path, value, message
        Exception.__init__(self, message)


# ---------------------------------------------------------------------------------------------
# writing


def obs_normalization(vec_normalize) -> dict | None:
    """VecNormalize's observation statistics as plain data (None without observation normalisation)."""
    if vec_normalize is None or not getattr(vec_normalize, "norm_obs", False):
        return None
    rms = vec_normalize.obs_rms
    return {"mean": np.asarray(rms.mean, dtype=np.float64).tolist(),
            "var": np.asarray(rms.var, dtype=np.float64).tolist(),
            "count": float(rms.count), "epsilon": float(vec_normalize.epsilon),
            "clip_obs": float(vec_normalize.clip_obs)}


def policy_meta(*, name: str, algo: str, env_id: str, env_kwargs: dict, env_info: dict, vec_normalize=None,
                num_timesteps: int = 0, seed: int | None = None, residual: dict | None = None) -> dict:
    """The ``pcenv.json`` record of a model (see the module docstring)."""
    from importlib.metadata import PackageNotFoundError, version

    def ver(pkg):
        try:
            return version(pkg)
        except PackageNotFoundError:
            return None

    return {
        "format": FORMAT, "format_version": FORMAT_VERSION if residual is None else RESIDUAL_FORMAT_VERSION,
        "name": name, "algo": algo, "env_id": env_id,
        "seed": seed, "num_timesteps": int(num_timesteps),
        "env_kwargs": env_kwargs, "eval_env_kwargs": env_info["interface_kwargs"],
        "observation_space": {"shape": list(env_info["observation_shape"])},
        "action_space": {"shape": list(env_info["action_shape"])},
        "observation_names": env_info.get("observation_names", []),
        "obs_normalization": obs_normalization(vec_normalize),
        "residual": residual,
        "pcenv_version": ver("pcenv"), "sb3_version": ver("stable_baselines3"),
    }


def policy_zip_bytes(model, meta: dict) -> bytes:
    """``model.save`` into memory, plus the ``pcenv.json`` member."""
    buf = io.BytesIO()
    model.save(buf)
    with zipfile.ZipFile(buf, "a", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr(POLICY_MEMBER, json.dumps(meta, indent=2))
    return buf.getvalue()


def save_policy(model, path: str | Path, meta: dict) -> Path:
    """Write the policy file atomically (a reader sees the old file or the new one)."""
    from pcenv.io import atomic_write_bytes

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_bytes(path, policy_zip_bytes(model, meta))


# ---------------------------------------------------------------------------------------------
# reading


def read_policy_meta(path: str | Path) -> dict:
    """The ``pcenv.json`` record of a policy file, checked (PolicyFileError otherwise)."""
    p = Path(path)
    if not p.exists():
        raise PolicyFileError(f"policy file {p} does not exist", value=str(p))
    if not p.is_file():
        raise PolicyFileError(f"policy file {p} is not a file", value=str(p))
    if not zipfile.is_zipfile(p):
        raise PolicyFileError(f"policy file {p} is not a zip archive (corrupt, or not a policy saved by "
                              "agents.train)", value=str(p))
    try:
        with zipfile.ZipFile(p) as zf:
            names = zf.namelist()
            if POLICY_MEMBER not in names and "data" not in names:
                raise PolicyFileError(f"policy file {p} is not a policy zip (corrupt or truncated: it has neither "
                                      f"SB3's data member nor {POLICY_MEMBER})", value=str(p))
            if POLICY_MEMBER not in names:
                raise PolicyFileError(f"policy file {p} has no {POLICY_MEMBER} member (a plain SB3 zip? policies "
                                      "saved by agents.train carry one)", value=str(p))
            raw = zf.read(POLICY_MEMBER)
    except (zipfile.BadZipFile, OSError, EOFError, RuntimeError) as exc:
        raise PolicyFileError(f"policy file {p} is a corrupt zip archive ({exc})", value=str(p)) from None
    try:
        meta = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PolicyFileError(f"policy file {p}: {POLICY_MEMBER} is not valid JSON ({exc})", value=str(p)) from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise PolicyFileError(f"policy file {p}: {POLICY_MEMBER} is not a {FORMAT} record", value=str(p))
    if meta.get("format_version") not in (FORMAT_VERSION, RESIDUAL_FORMAT_VERSION):
        raise PolicyFileError(f"policy file {p}: {POLICY_MEMBER} format_version {meta.get('format_version')!r} "
                              f"is not supported (this pcenv reads {FORMAT_VERSION} and {RESIDUAL_FORMAT_VERSION})",
                              value=str(p))
    for key in ("algo", "env_id", "observation_space", "action_space"):
        if key not in meta:
            raise PolicyFileError(f"policy file {p}: {POLICY_MEMBER} lacks {key!r}", value=str(p))
    if meta["algo"] not in ALGOS:
        raise PolicyFileError(f"policy file {p}: algo {meta['algo']!r} is not one of {list(ALGOS)}", value=str(p))
    if meta.get("residual") is not None:
        from agents.residual import check_residual

        try:
            res = check_residual(meta["residual"], where=f"{p}: {POLICY_MEMBER}")
        except ConfigError as exc:
            raise PolicyFileError(f"policy file {p}: {exc}", value=str(p)) from None
        if not res["params"]:
            raise PolicyFileError(f"policy file {p}: {POLICY_MEMBER}'s residual has no params (the controller's "
                                  "gains)", value=str(p))
    return meta


class PolicyController:
    """A trained policy with its observation normalisation: raw observations in, actions out."""

    def __init__(self, model, meta: dict, path: str | Path | None = None):
        self.model = model
        self.meta = meta
        self.path = Path(path) if path is not None else None
        self.name = meta.get("name") or (self.path.stem if self.path else meta["algo"])
        self.algo = meta["algo"]
        self.env_id = meta["env_id"]
        self.env_kwargs = dict(meta.get("env_kwargs") or {})
        self.eval_env_kwargs = dict(meta.get("eval_env_kwargs") or {})
        self.observation_shape = tuple(meta["observation_space"]["shape"])
        self.action_shape = tuple(meta["action_space"]["shape"])
        self.num_timesteps = meta.get("num_timesteps")
        self.residual = meta.get("residual")
        self._composer = None
        # what the network takes: the observation, plus the controller's action for a residual policy
        self.model_input_shape = model_input_shape(meta)
        norm = meta.get("obs_normalization")
        if norm is not None:
            self._mean = np.asarray(norm["mean"], dtype=np.float64)
            self._std = np.sqrt(np.asarray(norm["var"], dtype=np.float64) + float(norm["epsilon"]))
            self._clip = float(norm["clip_obs"])
            if self._mean.shape != self.model_input_shape:
                raise PolicyFileError(f"policy {self.name}: obs_normalization has shape {self._mean.shape}, "
                                      f"the network's input {self.model_input_shape}")
        else:
            self._mean = None

    def __repr__(self) -> str:
        return f"PolicyController({self.name!r}, algo={self.algo!r}, env_id={self.env_id!r})"

    def normalize_obs(self, obs) -> np.ndarray:
        """The network's input as it saw it in training (VecNormalize.normalize_obs, float32); for a
        residual policy the observation with the controller's action appended."""
        obs = np.asarray(obs)
        if self._mean is None:
            return obs.astype(np.float32, copy=False)
        return np.clip((obs - self._mean) / self._std, -self._clip, self._clip).astype(np.float32)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        """``(action, state)`` for one observation (shape ``observation_shape``) or a batch ``(n, ...)``."""
        obs = np.asarray(obs)
        shape = self.observation_shape
        if obs.shape != shape and obs.shape[1:] != shape:
            raise ValueError(f"observation of shape {obs.shape}: the policy {self.name} takes {shape} or (n, *{shape})")
        if self.residual is None:
            return self.model.predict(self.normalize_obs(obs), state=state, episode_start=episode_start,
                                      deterministic=deterministic)
        if self._composer is None:
            raise PolicyFileError(f"policy {self.name} is a residual policy on the {self.residual['controller']} "
                                  "controller: bind it to its environment first (PolicyController.bind(env); "
                                  "pcenv evaluate does)", path="env")
        base = self._composer.base_action(obs, episode_start=episode_start)
        x = self.normalize_obs(self._composer.augment(obs, base))
        res, state = self.model.predict(x, state=state, episode_start=episode_start, deterministic=deterministic)
        return self._composer.combine(base, res), state

    def reset(self) -> None:
        """Start of an episode (the MLP policies keep no state; a residual policy's controller does)."""
        if self._composer is not None:
            self._composer.reset()

    def bind(self, env) -> None:
        """Build a residual policy's controller on ``env`` (a gym.Env, or a VecEnv whose first
        environment stands for all) from the gains in the file (no-op for a plain policy)."""
        if self.residual is None:
            return
        from agents.residual import ResidualComposer

        if hasattr(env, "envs"):  # DummyVecEnv (possibly under VecNormalize: .envs is forwarded)
            env = env.envs[0]
        try:
            self._composer = ResidualComposer(self.residual, env)
        except (ValueError, TypeError, KeyError, AttributeError) as exc:
            msg = first_line(exc)
            raise PolicyFileError(f"policy {self.name}: its {self.residual.get('controller')!r} controller cannot "
                                  f"be built from the file's residual.params ({msg})", path="residual") from None

    def check_env(self, env) -> None:
        """Refuse an environment (gym.Env or VecEnv) whose spaces differ from the policy's."""
        got = tuple(env.observation_space.shape)
        if got != self.observation_shape:
            raise PolicyFileError(f"the environment's observation space has shape {got}, the policy {self.name} "
                                  f"(trained on {self.env_id}) expects {self.observation_shape}; pass its "
                                  f"eval_env_kwargs {self.eval_env_kwargs}", path="env", value=got)
        act = tuple(env.action_space.shape)
        if act != self.action_shape:
            raise PolicyFileError(f"the environment's action space has shape {act}, the policy {self.name} "
                                  f"(trained on {self.env_id}) gives {self.action_shape}", path="env", value=act)

    def check_evaluation_env(self, env) -> None:
        """Refuse an evaluation environment that is not the policy's own, bar the training randomisation.

        Beyond the spaces (:meth:`check_env`): what defines the policy's inputs and outputs, its
        ``eval_env_kwargs`` (observation mode, every actuator field, history lengths, control period,
        number of pantographs) and ``observation_names``, and the plant, compared with the training
        environment built from ``env_kwargs`` (no reset: no modal basis): :data:`PLANT_FIELDS`. Speed,
        uplift and tension ranges and the running-surface irregularity may differ (the protocol's test
        conditions replace them). One line naming the policy, the field and both values."""
        from agents.config import describe_env
        from pcenv.envs.factory import make_env

        label = str(self.path) if self.path is not None else self.name
        got = describe_env(env)
        mine, theirs = _plain(self.eval_env_kwargs), _plain(got["interface_kwargs"])
        for key in sorted(set(mine) | set(theirs)):
            _refuse_difference(label, key, mine.get(key, _ABSENT), theirs.get(key, _ABSENT))
        try:
            train_env = make_env(self.env_id, self.env_kwargs)
        except (ValueError, TypeError, KeyError) as exc:
            msg = first_line(exc)
            raise PolicyFileError(f"policy {label}: its training environment {self.env_id} with env_kwargs "
                                  f"{self.env_kwargs} cannot be built here ({msg})", path="env") from None
        try:
            mine, mine_cat = plant_description(train_env), repr(train_env.unwrapped.scenario.catenary)
        finally:
            train_env.close()
        theirs = plant_description(env)
        for key in PLANT_FIELDS:
            _refuse_difference(label, key, mine[key], theirs[key])
        their_cat = repr(env.unwrapped.scenario.catenary)
        if mine_cat != their_cat:  # (the fields above agree, their types do not)
            _refuse_difference(label, "catenary", mine_cat, their_cat)
        if "observation_names" in self.meta:
            _refuse_difference(label, "observation_names", _plain(self.meta["observation_names"]),
                               _plain(got["observation_names"]))
        self.check_env(env)
        self.bind(env)


# What the plant of an environment is made of (``env.unwrapped`` attributes; the catenary as built,
# overrides and mesh included, at the nominal tension).
PLANT_FIELDS = ("pantograph_model", "n_spans", "overrides", "dt_s", "sensor_cutoff_hz", "catenary")


def plant_description(env) -> dict:
    """:data:`PLANT_FIELDS` of an environment as plain data (the catenary as its parameters)."""
    import dataclasses

    u = env.unwrapped
    cat = u.scenario.catenary
    return {"pantograph_model": _plain(u.pantograph_model),
            "catenary": _plain(dataclasses.asdict(cat)) if dataclasses.is_dataclass(cat) else repr(cat),
            "n_spans": _plain(u.n_spans), "overrides": _plain(u.overrides), "dt_s": _plain(u.dt_s),
            "sensor_cutoff_hz": _plain(u.sensor_cutoff_hz)}


class _Absent:
    def __repr__(self) -> str:
        return "<not set>"


_ABSENT = _Absent()


def _plain(v):
    """JSON-like data (what ``pcenv.json`` holds): tuples as lists, numpy scalars and arrays as Python."""
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return _plain(v.tolist())
    if isinstance(v, np.generic):
        return v.item()
    return v


def _first_difference(key: str, a, b):
    """(dotted key, a's value, b's value) of the first leaf where ``a`` and ``b`` differ, else None."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            d = _first_difference(f"{key}.{k}", a.get(k, _ABSENT), b.get(k, _ABSENT))
            if d is not None:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list) and (len(a) == len(b) or len(repr(a)) + len(repr(b)) > 160):
        n = max(len(a), len(b))  # long lists (observation names): the first entry that differs
        pad = lambda x: x + [_ABSENT] * (n - len(x))  # noqa: E731
        for i, (x, y) in enumerate(zip(pad(a), pad(b))):
            d = _first_difference(f"{key}[{i}]", x, y)
            if d is not None:
                return d
        return None
    if a is _ABSENT or b is _ABSENT:
        return None if a is b else (key, a, b)
    if type(a) is not type(b) and not (isinstance(a, (int, float)) and isinstance(b, (int, float))
                                       and not isinstance(a, bool) and not isinstance(b, bool)):
        return key, a, b
    return None if a == b else (key, a, b)


def _refuse_difference(label: str, key: str, mine, theirs) -> None:
    d = _first_difference(key, mine, theirs)
    if d is not None:
        field, a, b = d
        raise PolicyFileError(f"policy {label}: {field} is {b!r} in the evaluation environment, the policy was "
                              f"trained with {a!r}; evaluate it on its own environment (drop the --env-kwarg, or "
                              "give policies that differ in separate calls)", path="env", value=b)


def load_policy(path: str | Path, device: str = "cpu") -> PolicyController:
    """Load a policy file written by :mod:`agents.train` (final_model.zip, best_model.zip, checkpoints)."""
    meta = read_policy_meta(path)
    import stable_baselines3

    cls = getattr(stable_baselines3, meta["algo"].upper())
    try:
        model = cls.load(str(path), device=device)
    except Exception as exc:  # noqa: BLE001  (torch, pickle and zip errors of a damaged file)
        msg = first_line(exc)
        raise PolicyFileError(f"policy file {path}: cannot load the {meta['algo']} model ({msg})",
                              value=str(path)) from None
    got = tuple(model.observation_space.shape)
    if got != model_input_shape(meta):
        raise PolicyFileError(f"policy file {path}: the model's observation shape {got} differs from "
                              f"{POLICY_MEMBER}'s {model_input_shape(meta)}", value=str(path))
    return PolicyController(model, meta, path)


def model_input_shape(meta: dict) -> tuple:
    """Shape of the network's input: the observation's, one more entry per action for a residual policy."""
    shape = tuple(meta["observation_space"]["shape"])
    if meta.get("residual") is None:
        return shape
    return shape[:-1] + (shape[-1] + int(meta["action_space"]["shape"][-1]),)

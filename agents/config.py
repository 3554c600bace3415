"""Hyperparameters: the YAML files in ``agents/hyperparams/``, ``--set`` overrides and their checks.

Layout as in rl-baselines3-zoo: one file per algorithm, keyed by Gymnasium id; an entry holds the
run keys (:data:`RUN_KEYS`) and the algorithm's own constructor arguments. Every key is checked:
a run key, or an argument of the algorithm's constructor (by its signature), else an error names the
key and the file (or ``--set``). Values are plain YAML data (``yaml.safe_load``, never ``eval``):
activation functions are names from :data:`ACTIVATIONS`, action noise a small mapping, linear
schedules ``lin_<value>``. :func:`resolve_config` returns the resolved configuration as plain data
(what ``config.yml`` holds); :func:`algo_kwargs` turns it into the constructor's arguments.
"""

from __future__ import annotations

import copy
import difflib
import importlib
import inspect
import math
from pathlib import Path

import yaml

from pcenv.config.loader import OverrideError
from pcenv.config.loader import parse_override as _parse_override
from pcenv.errors import ConfigError, first_line
from pcenv.evaluation.protocol import EVAL_SEED, TEST_SEED

ALGOS = ("ppo", "sac", "td3")
OFF_POLICY = ("sac", "td3")
HYPERPARAMS_DIR = Path(__file__).with_name("hyperparams")

# Keys of an entry that are not arguments of the algorithm's constructor.
RUN_KEYS = {
    "n_timesteps": "total environment steps of the run",
    "policy": "policy name of the algorithm (MlpPolicy)",
    "policy_kwargs": "mapping passed to the policy (net_arch, activation_fn by name, log_std_init, ...)",
    "n_envs": "environments stepped together (SubprocVecEnv when > 1)",
    "vec_env": "auto (subproc when n_envs > 1), dummy, subproc, or native (pcenv's vector environment: every "
               "copy in one compiled call per step, agents/vec_env.py)",
    "env_threads": "threads the native vector environment steps its copies on (vec_env: native; default 1)",
    "start_method": "start method of SubprocVecEnv workers: forkserver or spawn",
    "normalize": "VecNormalize: false, true, or {obs, reward, gamma, clip_obs, clip_reward, epsilon}",
    "env_kwargs": "arguments of gym.make for training",
    "eval_env_kwargs": "arguments of gym.make for the periodic evaluation, on top of env_kwargs",
    "eval_freq": "evaluate every this many environment steps (0: never)",
    "n_eval_episodes": f"episodes of the periodic evaluation (seeds {EVAL_SEED} + i, below {TEST_SEED})",
    "save_freq": "checkpoint every this many environment steps (0: only at the end)",
    "torch_threads": "torch.set_num_threads for the learner",
    "log_interval": "SB3 log_interval (rollouts for PPO, episodes for SAC/TD3)",
    "residual": "null, or {controller: pid|skyhook|repetitive, scale: S (default 1), params: gains or null}: the "
                "network's action, times S, is added to that controller's (agents/residual.py)",
}
# Constructor arguments that the run sets itself, or that take Python classes (not YAML data).
RESERVED = {"policy", "env", "policy_kwargs", "tensorboard_log", "verbose", "seed", "device", "_init_setup_model"}
CLASS_KEYS = {"replay_buffer_class", "rollout_buffer_class", "features_extractor_class", "optimizer_class"}
ACTIVATIONS = {"relu": "ReLU", "tanh": "Tanh", "elu": "ELU", "leaky_relu": "LeakyReLU", "gelu": "GELU",
               "silu": "SiLU", "selu": "SELU", "softplus": "Softplus"}
# policy_kwargs.features_extractor_class by name (classes are never read from YAML): name -> module:attr
FEATURES_EXTRACTORS = {"flatten": "stable_baselines3.common.torch_layers:FlattenExtractor",
                       "phase_harmonics": "agents.features:PhaseHarmonics"}
NORMALIZE_DEFAULTS = {"obs": False, "reward": False, "gamma": None, "clip_obs": 10.0, "clip_reward": 10.0,
                      "epsilon": 1e-8}
NOISE_TYPES = ("normal", "ornstein_uhlenbeck")
VEC_ENVS = ("auto", "dummy", "subproc", "native")
START_METHODS = ("forkserver", "spawn")
DEFAULT_TORCH_THREADS = 1  # measured on the 2-core machine: docs/agents.md


class HyperparamError(ConfigError):
    """A bad hyperparameter: one line naming the key, where it came from and what is allowed."""

    def __init__(self, key: str, value, allowed: str, where: str = ""):
        ConfigError.__init__(self, key, value, allowed + (f" (in {where})" if where else ""))


class InputError(ConfigError):
    """Bad input told in a message of its own (the CLI exits with 2, as for every ConfigError)."""

    def __init__(self, key: str, message: str):
        self.path, self.value, self.allowed = key, None, message
        Exception.__init__(self, message)


def algo_class(algo: str):
    import stable_baselines3

    if algo not in ALGOS:
        raise ConfigError("--algo", algo, f"must be one of {list(ALGOS)}")
    return getattr(stable_baselines3, algo.upper())


def hyperparams_path(algo: str, path: str | Path | None = None) -> Path:
    if algo not in ALGOS:
        raise ConfigError("--algo", algo, f"must be one of {list(ALGOS)}")
    return Path(path) if path is not None else HYPERPARAMS_DIR / f"{algo}.yml"


def load_hyperparams(algo: str, env_id: str, path: str | Path | None = None) -> tuple[dict, str]:
    """The entry of ``env_id`` in the algorithm's YAML file (a deep copy) and the file's name."""
    file = hyperparams_path(algo, path)
    try:
        data = yaml.safe_load(file.read_text())
    except OSError as exc:
        raise ConfigError("--hyperparams", str(file), f"cannot be read ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise ConfigError("--hyperparams", str(file), f"is not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise ConfigError("--hyperparams", str(file), "must be a mapping of Gymnasium ids to hyperparameters")
    if env_id not in data:
        raise ConfigError("--env", env_id, f"has no entry in {file}; entries: {sorted(data)}")
    entry = data[env_id]
    if not isinstance(entry, dict):
        raise HyperparamError(env_id, entry, "must be a mapping of hyperparameters", str(file))
    return copy.deepcopy(entry), str(file)


_OVERRIDE_ERRORS = {"form": "must be KEY=VALUE, e.g. n_timesteps=5000 or env_kwargs.speed_kmh=300",
                    "key": "must be KEY=VALUE with a dotted KEY, e.g. policy_kwargs.net_arch=[64,64]"}


def parse_override(text: str) -> tuple[str, object]:
    """``"a.b=value"`` -> ("a.b", yaml.safe_load("value")), None for a blank value
    (:func:`pcenv.config.loader.parse_override`, its errors worded for ``--set``)."""
    if not isinstance(text, str):
        raise ConfigError("--set", text, _OVERRIDE_ERRORS["form"])
    try:
        return _parse_override(text, empty=None)
    except OverrideError as exc:
        allowed = (_OVERRIDE_ERRORS[exc.part] if exc.part in _OVERRIDE_ERRORS
                   else f"the value is not valid YAML ({first_line(exc.reason)})")
        raise ConfigError("--set", text, allowed) from None


def apply_overrides(hp: dict, overrides) -> tuple[dict, list[str]]:
    """A copy of ``hp`` with every ``key=value`` set (dotted keys reach into mappings); the keys set."""
    hp = copy.deepcopy(hp)
    keys = []
    for text in overrides or ():
        key, value = parse_override(text)
        parts = key.split(".")
        cur = hp
        for i, part in enumerate(parts[:-1]):
            prefix = ".".join(parts[: i + 1])
            if part == "normalize" and i == 0 and isinstance(cur.get(part), bool):
                cur[part] = {"obs": cur[part], "reward": cur[part]}
            if cur.get(part) is None:
                cur[part] = {}
            elif not isinstance(cur[part], dict):
                raise ConfigError("--set", text, f"{prefix} is {cur[part]!r}, not a mapping; set {prefix}=... whole")
            cur = cur[part]
        cur[parts[-1]] = value
        keys.append(key)
    return hp, keys


# ---------------------------------------------------------------------------------------------
# value checks


def _int(key, v, where, lo=None, also=()):
    if v in also and not isinstance(v, bool):
        return v
    x = v
    if isinstance(v, str):
        try:
            x = float(v)
        except ValueError:
            x = None
    if isinstance(x, float) and math.isfinite(x) and x.is_integer():
        x = int(x)
    if isinstance(x, bool) or not isinstance(x, int) or (lo is not None and x < lo):
        extra = f" or {', '.join(map(str, also))}" if also else ""
        raise HyperparamError(key, v, f"must be an integer >= {lo}{extra}" if lo is not None else "must be an integer",
                              where)
    return x


def _float(key, v, where, lo=None, hi=None, lo_open=False, none=False):
    if v is None and none:
        return None
    allowed = "must be a number" + (f" > {lo}" if lo is not None and lo_open else f" >= {lo}" if lo is not None else "")
    if hi is not None:
        allowed += f" and <= {hi}"
    if none:
        allowed += " or null"
    if isinstance(v, bool):
        raise HyperparamError(key, v, allowed, where)
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise HyperparamError(key, v, allowed, where) from None
    if not math.isfinite(x) or (lo is not None and (x <= lo if lo_open else x < lo)) or (hi is not None and x > hi):
        raise HyperparamError(key, v, allowed, where)
    return x


def _bool(key, v, where):
    if not isinstance(v, bool):
        raise HyperparamError(key, v, "must be true or false", where)
    return v


def _schedule(key, v, where):
    """A number > 0, or ``lin_<number>`` (linear decay to 0 over the run, rl-baselines3-zoo)."""
    if isinstance(v, str) and v.startswith("lin_"):
        try:
            _float(key, v[4:], where, lo=0.0, lo_open=True)
        except HyperparamError:
            raise HyperparamError(key, v, "must be a number > 0 or lin_<number> (linear schedule)", where) from None
        return v
    if isinstance(v, str):
        try:
            return _float(key, v, where, lo=0.0, lo_open=True)
        except HyperparamError:
            raise HyperparamError(key, v, "must be a number > 0 or lin_<number> (linear schedule)", where) from None
    return _float(key, v, where, lo=0.0, lo_open=True)


def _mapping(key, v, where, none_ok=True):
    if v is None and none_ok:
        return {}
    if not isinstance(v, dict):
        raise HyperparamError(key, v, "must be a mapping", where)
    return v


def _unknown(key: str, allowed, what: str, where: str, value=None):
    close = difflib.get_close_matches(key.rsplit(".", 1)[-1], list(allowed), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return HyperparamError(key, value, f"unknown {what}{hint} allowed: {sorted(allowed)}", where)


def _net_arch(key, v, where, heads):
    def layers(k, lst):
        if not isinstance(lst, list) or not all(isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in lst):
            raise HyperparamError(k, lst, "must be a list of layer sizes > 0, e.g. [256, 256]", where)
        return lst

    if isinstance(v, dict):
        bad = sorted(set(v) - set(heads))
        if bad:
            raise _unknown(f"{key}.{bad[0]}", heads, "net_arch head", where, v[bad[0]])
        return {h: layers(f"{key}.{h}", v[h]) for h in v}
    return layers(key, v)


def _action_noise(key, v, where):
    if v is None:
        return None
    v = _mapping(key, v, where, none_ok=False)
    allowed = {"type", "sigma", "theta", "dt"}
    for k in v:
        if k not in allowed:
            raise _unknown(f"{key}.{k}", allowed, "action_noise key", where, v[k])
    if v.get("type") not in NOISE_TYPES:
        raise HyperparamError(f"{key}.type", v.get("type"), f"must be one of {list(NOISE_TYPES)}", where)
    out = {"type": v["type"], "sigma": _float(f"{key}.sigma", v.get("sigma", 0.1), where, lo=0.0)}
    if v["type"] == "ornstein_uhlenbeck":
        out["theta"] = _float(f"{key}.theta", v.get("theta", 0.15), where, lo=0.0)
        out["dt"] = _float(f"{key}.dt", v.get("dt", 1e-2), where, lo=0.0, lo_open=True)
    elif "theta" in v or "dt" in v:
        raise HyperparamError(key, v, "theta and dt belong to type ornstein_uhlenbeck", where)
    return out


def _train_freq(key, v, where):
    if isinstance(v, list):
        if len(v) != 2 or v[1] not in ("step", "episode"):
            raise HyperparamError(key, v, "must be an integer >= 1 or [n, step|episode]", where)
        return [_int(key, v[0], where, 1), v[1]]
    return _int(key, v, where, 1)


def _ent_coef(key, v, where, algo):
    allowed = "must be a number >= 0" + (", auto or auto_<initial value>" if algo == "sac" else "")
    try:
        if algo == "sac" and isinstance(v, str) and (v == "auto" or v.startswith("auto_")):
            if v != "auto":
                _float(key, v[5:], where, lo=0.0, lo_open=True)
            return v
        return _float(key, v, where, lo=0.0)
    except HyperparamError:
        raise HyperparamError(key, v, allowed, where) from None


_INT_KEYS = {"n_steps": 1, "batch_size": 1, "n_epochs": 1, "buffer_size": 1, "learning_starts": 0,
             "target_update_interval": 1, "policy_delay": 1, "stats_window_size": 1}
_FLOAT_KEYS = {  # key: (lo, hi, lo_open)
    "gamma": (0.0, 1.0, True), "gae_lambda": (0.0, 1.0, False), "tau": (0.0, 1.0, True),
    "vf_coef": (0.0, None, False), "max_grad_norm": (0.0, None, True), "target_policy_noise": (0.0, None, False),
    "target_noise_clip": (0.0, None, False),
}
_BOOL_KEYS = {"use_sde", "normalize_advantage", "optimize_memory_usage", "use_sde_at_warmup"}


def _algo_value(algo, key, v, where):
    if key in CLASS_KEYS:
        raise HyperparamError(key, v, "takes a Python class and cannot be set from YAML; leave it out", where)
    if key in _INT_KEYS:
        return _int(key, v, where, _INT_KEYS[key])
    if key in _FLOAT_KEYS:
        lo, hi, lo_open = _FLOAT_KEYS[key]
        return _float(key, v, where, lo=lo, hi=hi, lo_open=lo_open)
    if key in _BOOL_KEYS:
        return _bool(key, v, where)
    if key in ("learning_rate", "clip_range"):
        return _schedule(key, v, where)
    if key == "clip_range_vf":
        return None if v is None else _schedule(key, v, where)
    if key == "target_kl":
        return _float(key, v, where, lo=0.0, lo_open=True, none=True)
    if key == "gradient_steps":
        return _int(key, v, where, 1, also=(-1,))
    if key == "sde_sample_freq":
        return _int(key, v, where, -1)
    if key == "train_freq":
        return _train_freq(key, v, where)
    if key == "action_noise":
        return _action_noise(key, v, where)
    if key == "ent_coef":
        return _ent_coef(key, v, where, algo)
    if key == "target_entropy":
        return v if v == "auto" else _float(key, v, where)
    if key in ("replay_buffer_kwargs", "rollout_buffer_kwargs"):
        return _mapping(key, v, where) or None
    return v


# ---------------------------------------------------------------------------------------------
# environments


def env_class(env_id: str):
    """The entry point of a registered Gymnasium id (a pcenv id's class, by pcenv.envs.factory)."""
    from pcenv.envs import factory
    from pcenv.envs.registration import ENV_IDS

    if env_id in ENV_IDS:
        return factory.env_class(env_id)
    import gymnasium as gym

    try:
        spec = gym.spec(env_id)
    except gym.error.Error as exc:
        raise ConfigError("--env", env_id, f"is not a registered Gymnasium id ({exc})") from None
    ep = spec.entry_point
    if isinstance(ep, str):
        module, attr = ep.split(":")
        ep = getattr(importlib.import_module(module), attr)
    return ep


def env_arguments(env_id: str) -> list[str]:
    """Names the environment's constructor accepts (:func:`pcenv.envs.factory.init_arguments`)."""
    from pcenv.envs.factory import init_arguments

    return init_arguments(env_class(env_id))


def check_env_kwargs(env_id: str, kwargs: dict, key: str, where: str) -> dict:
    """Check the names against the constructor, then build the environment to check the values."""
    allowed = env_arguments(env_id)
    for k in kwargs:
        if k not in allowed:
            raise _unknown(f"{key}.{k}", allowed, f"argument of {env_id}", where, kwargs[k])
    from pcenv.envs.registration import ENV_IDS

    try:
        if env_id in ENV_IDS:
            from pcenv.envs.factory import make_env

            env = make_env(env_id, kwargs)
        else:
            import gymnasium as gym

            env = gym.make(env_id, **kwargs)
    except (ValueError, TypeError, KeyError) as exc:
        msg = first_line(exc)
        raise InputError(key, f"{key} (in {where}): {msg}") from None
    try:
        return describe_env(env)
    finally:
        env.close()


def describe_env(env) -> dict:
    """What a policy depends on: spaces and the interface arguments (observation, actuator, histories)."""
    import dataclasses

    u = env.unwrapped
    iface = {}
    for name, attr in (("observation", "observation_mode"), ("history_len", "history_len"),
                       ("action_history_len", "action_history_len"), ("control_dt_s", "control_dt_s"),
                       ("n_pantographs", "n_pantographs")):
        if hasattr(u, attr):
            iface[name] = getattr(u, attr)
    act = getattr(u, "actuator_params", None)
    if act is not None and dataclasses.is_dataclass(act):
        iface["actuator"] = dataclasses.asdict(act)
    return {
        "observation_shape": list(env.observation_space.shape),
        "action_shape": list(env.action_space.shape),
        "observation_names": list(getattr(u, "observation_names", []) or []),
        "interface_kwargs": iface,
    }


# ---------------------------------------------------------------------------------------------
# resolution


def _where(key: str, override_keys, file: str) -> str:
    for p in override_keys:
        if key == p or key.startswith(p + ".") or p.startswith(key + "."):
            return "--set"
    return file


def resolve_hyperparams(algo: str, env_id: str, hp: dict, file: str, override_keys=(), check_env: bool = True):
    """Checked and completed hyperparameters (plain data) and the environment's description."""
    cls = algo_class(algo)
    sig = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
    algo_keys = [p for p in sig if p not in RESERVED]
    allowed = sorted(set(RUN_KEYS) | set(algo_keys))
    w = lambda k: _where(k, override_keys, file)  # noqa: E731
    for k in hp:
        if k not in allowed:
            raise _unknown(k, allowed, f"hyperparameter of {algo.upper()}", w(k), hp[k])
    out = {}
    if "n_timesteps" not in hp:
        raise HyperparamError("n_timesteps", None, "is required (total environment steps)", file)
    out["n_timesteps"] = _int("n_timesteps", hp["n_timesteps"], w("n_timesteps"), 1)
    policy = hp.get("policy", "MlpPolicy")
    if policy != "MlpPolicy":
        raise HyperparamError("policy", policy, "must be MlpPolicy (the observations are flat vectors)", w("policy"))
    out["policy"] = policy
    out["policy_kwargs"] = _policy_kwargs(algo, cls, _mapping("policy_kwargs", hp.get("policy_kwargs"),
                                                              w("policy_kwargs")), w)
    out["n_envs"] = _int("n_envs", hp.get("n_envs", 1), w("n_envs"), 1)
    out["vec_env"] = hp.get("vec_env", "auto")
    if out["vec_env"] not in VEC_ENVS:
        raise HyperparamError("vec_env", out["vec_env"], f"must be one of {list(VEC_ENVS)}", w("vec_env"))
    if "env_threads" in hp or out["vec_env"] == "native":  # (only then: older configs resolve as before)
        out["env_threads"] = _int("env_threads", hp.get("env_threads", 1), w("env_threads"), 1)
        if out["vec_env"] != "native":
            raise HyperparamError("env_threads", hp["env_threads"], "is read by vec_env: native only", w("env_threads"))
    out["start_method"] = hp.get("start_method", "forkserver")
    if out["start_method"] not in START_METHODS:
        raise HyperparamError("start_method", out["start_method"], f"must be one of {list(START_METHODS)}",
                              w("start_method"))
    out["normalize"] = _normalize(hp.get("normalize", False), hp.get("gamma", 0.99), w)
    out["env_kwargs"] = copy.deepcopy(_mapping("env_kwargs", hp.get("env_kwargs"), w("env_kwargs")))
    out["eval_env_kwargs"] = copy.deepcopy(_mapping("eval_env_kwargs", hp.get("eval_env_kwargs"), w("eval_env_kwargs")))
    out["eval_freq"] = _int("eval_freq", hp.get("eval_freq", 20000), w("eval_freq"), 0)
    out["n_eval_episodes"] = _int("n_eval_episodes", hp.get("n_eval_episodes", 2), w("n_eval_episodes"), 1)
    if out["n_eval_episodes"] > TEST_SEED - EVAL_SEED:
        raise HyperparamError("n_eval_episodes", hp["n_eval_episodes"],
                              f"must be at most {TEST_SEED - EVAL_SEED}: the periodic evaluation's seeds "
                              f"{EVAL_SEED} + i must stay below the test episodes' {TEST_SEED}", w("n_eval_episodes"))
    out["save_freq"] = _int("save_freq", hp.get("save_freq", 50000), w("save_freq"), 0)
    out["torch_threads"] = _int("torch_threads", hp.get("torch_threads", DEFAULT_TORCH_THREADS), w("torch_threads"), 1)
    out["log_interval"] = _int("log_interval", hp.get("log_interval", 1 if algo == "ppo" else 4),
                               w("log_interval"), 1)
    for k in algo_keys:
        if k in hp:
            out[k] = _algo_value(algo, k, hp[k], w(k))
    from agents.residual import check_residual

    out["residual"] = check_residual(hp.get("residual"), w("residual"))
    info = None
    if check_env:
        info = check_env_kwargs(env_id, out["env_kwargs"], "env_kwargs", w("env_kwargs"))
        eval_kwargs = {**out["env_kwargs"], **out["eval_env_kwargs"]}
        if out["eval_env_kwargs"]:
            check_env_kwargs(env_id, eval_kwargs, "eval_env_kwargs", w("eval_env_kwargs"))
        if out["residual"] is not None:
            out["residual"] = _resolve_residual(env_id, out["env_kwargs"], out["residual"], w("residual"))
    return out, info


def _resolve_residual(env_id: str, env_kwargs: dict, spec: dict, where: str) -> dict:
    """The residual's controller gains, fixed now on the training environment (see agents/residual.py)."""
    from agents.residual import resolve_residual
    from pcenv.envs.factory import make_env

    env = make_env(env_id, env_kwargs)
    try:
        return resolve_residual(spec, env, where)
    finally:
        env.close()


def _policy_kwargs(algo, cls, pk: dict, w) -> dict:
    policy_cls = cls.policy_aliases["MlpPolicy"]
    allowed = [p for p in inspect.signature(policy_cls.__init__).parameters
               if p not in ("self", "observation_space", "action_space", "lr_schedule")]
    out = {}
    for k, v in pk.items():
        key = f"policy_kwargs.{k}"
        if k not in allowed:
            raise _unknown(key, allowed, f"argument of {policy_cls.__name__}", w(key), v)
        if k == "features_extractor_class":
            if v not in FEATURES_EXTRACTORS:
                raise HyperparamError(key, v, f"must be one of {sorted(FEATURES_EXTRACTORS)}", w(key))
            out[k] = v
            continue
        if k in CLASS_KEYS:
            raise HyperparamError(key, v, "takes a Python class and cannot be set from YAML; leave it out", w(key))
        if k == "activation_fn":
            if v not in ACTIVATIONS:
                raise HyperparamError(key, v, f"must be one of {sorted(ACTIVATIONS)}", w(key))
        elif k == "net_arch":
            v = _net_arch(key, v, w(key), ("pi", "vf") if algo == "ppo" else ("pi", "qf"))
        elif k == "log_std_init":
            v = _float(key, v, w(key))
        elif k in ("ortho_init", "use_sde", "full_std", "use_expln", "squash_output", "share_features_extractor",
                   "normalize_images"):
            v = _bool(key, v, w(key))
        elif k == "n_critics":
            v = _int(key, v, w(key), 1)
        elif k in ("optimizer_kwargs", "features_extractor_kwargs"):
            v = _mapping(key, v, w(key))
        out[k] = v
    return out


def _normalize(v, gamma, w) -> dict:
    key = "normalize"
    if isinstance(v, bool):
        v = {"obs": v, "reward": v}
    v = _mapping(key, v, w(key))
    out = dict(NORMALIZE_DEFAULTS)
    for k, x in v.items():
        if k not in NORMALIZE_DEFAULTS:
            raise _unknown(f"{key}.{k}", NORMALIZE_DEFAULTS, "normalize key", w(f"{key}.{k}"), x)
        out[k] = x
    out["obs"] = _bool("normalize.obs", out["obs"], w("normalize.obs"))
    out["reward"] = _bool("normalize.reward", out["reward"], w("normalize.reward"))
    if out["gamma"] is None:
        out["gamma"] = float(gamma) if not isinstance(gamma, bool) and isinstance(gamma, (int, float)) else 0.99
    out["gamma"] = _float("normalize.gamma", out["gamma"], w("normalize.gamma"), lo=0.0, hi=1.0, lo_open=True)
    for k in ("clip_obs", "clip_reward", "epsilon"):
        out[k] = _float(f"normalize.{k}", out[k], w(f"normalize.{k}"), lo=0.0, lo_open=True)
    return out


def check_seed(seed, n_envs: int) -> int:
    """``--seed``: an integer >= 0 whose ``n_envs`` environments (seeds ``seed + i``) stay below
    ``EVAL_SEED``, so training never runs the periodic evaluation's episodes nor the test episodes."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("--seed", seed, "must be an integer >= 0")
    if seed + n_envs > EVAL_SEED:
        raise ConfigError("--seed", seed, f"must be at most {EVAL_SEED - n_envs} with n_envs={n_envs}: the training "
                          f"environments take seeds seed + i (i < n_envs), which must stay below {EVAL_SEED} (the "
                          f"periodic evaluation's seeds; the test episodes' start at {TEST_SEED})")
    return seed


def resolve_config(algo: str, env_id: str, seed: int = 0, overrides=(), hyperparams_file=None,
                   n_timesteps: int | None = None, check_env: bool = True) -> tuple[dict, dict | None]:
    """The run's resolved configuration ``{algo, env_id, seed, hyperparams_file, hyperparams}`` and
    the environment's description (spaces, interface arguments)."""
    if algo not in ALGOS:
        raise ConfigError("--algo", algo, f"must be one of {list(ALGOS)}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("--seed", seed, "must be an integer >= 0")
    hp, file = load_hyperparams(algo, env_id, hyperparams_file)
    hp, keys = apply_overrides(hp, overrides)
    if n_timesteps is not None:
        hp["n_timesteps"] = n_timesteps
        keys.append("n_timesteps")
    resolved, info = resolve_hyperparams(algo, env_id, hp, file, keys, check_env=check_env)
    check_seed(seed, resolved["n_envs"])
    return {"algo": algo, "env_id": env_id, "seed": seed, "hyperparams_file": file, "hyperparams": resolved}, info


# ---------------------------------------------------------------------------------------------
# to SB3 objects


def _schedule_obj(v):
    if isinstance(v, str) and v.startswith("lin_"):
        from stable_baselines3.common.utils import LinearSchedule

        start = float(v[4:])
        return LinearSchedule(start, 0.0, 1.0)
    return float(v)


def policy_kwargs_obj(pk: dict) -> dict:
    import torch.nn as nn

    out = copy.deepcopy(pk)
    if "activation_fn" in out:
        out["activation_fn"] = getattr(nn, ACTIVATIONS[out["activation_fn"]])
    if "features_extractor_class" in out:
        module, attr = FEATURES_EXTRACTORS[out["features_extractor_class"]].split(":")
        out["features_extractor_class"] = getattr(importlib.import_module(module), attr)
    return out


def algo_kwargs(config: dict, n_actions: int) -> dict:
    """Constructor arguments of the algorithm (objects) from the resolved configuration."""
    import numpy as np

    algo = config["algo"]
    cls = algo_class(algo)
    sig = set(inspect.signature(cls.__init__).parameters) - RESERVED - {"self"}
    hp = config["hyperparams"]
    kw = {}
    for k, v in hp.items():
        if k not in sig:
            continue
        if k in ("learning_rate", "clip_range") or (k == "clip_range_vf" and v is not None):
            v = _schedule_obj(v)
        elif k == "train_freq" and isinstance(v, list):
            v = tuple(v)
        elif k == "action_noise" and v is not None:
            from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

            mean, sigma = np.zeros(n_actions), v["sigma"] * np.ones(n_actions)
            v = (NormalActionNoise(mean, sigma) if v["type"] == "normal"
                 else OrnsteinUhlenbeckActionNoise(mean, sigma, theta=v["theta"], dt=v["dt"]))
        kw[k] = v
    kw["policy_kwargs"] = policy_kwargs_obj(hp.get("policy_kwargs", {}))
    return kw

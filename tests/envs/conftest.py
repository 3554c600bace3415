"""Quick settings for the environment tests (short sections, low control rate)."""

import numpy as np
import pytest

# Short sections keep episodes to a few hundred control steps; the catenary of each line is built
# once per process (pcenv.envs.systems caches it).
# The mechanics tests read DOF layouts of the rigid pan-head, so the quick settings name it; the
# ids' default (hybrid) is covered by CHECK_CASES below.
QUICK = {
    "pcenv/Pantograph-v0": dict(start_m=40.0, section_m=(50.0, 60.0), control_dt_s=0.005, pantograph_model="rigid"),
    "pcenv/DoublePantograph-v0": dict(start_m=215.0, section_m=(240.0, 250.0), control_dt_s=0.005,
                                      pantograph_model="rigid"),
    "pcenv/PantographLite-v0": dict(start_m=40.0, section_m=(50.0, 60.0), control_dt_s=0.005),
}
# (id, extra kwargs) cases for the API checkers: every id, and both pantograph models.
CHECK_CASES = [
    ("pcenv/Pantograph-v0", {"pantograph_model": "hybrid"}),
    ("pcenv/Pantograph-v0", {"pantograph_model": "rigid"}),
    ("pcenv/Pantograph-v0", {"pantograph_model": "lumped"}),
    ("pcenv/DoublePantograph-v0", {"pantograph_model": "hybrid"}),
    ("pcenv/PantographLite-v0", {}),
    ("pcenv/PantographLite-v0", {"pantograph_model": "rigid"}),
]


def case_id(case):
    env_id, extra = case
    return env_id.split("/")[1] + ("-" + extra["pantograph_model"] if extra else "")


def quick(env_id, **extra):
    return {**QUICK[env_id], **extra}


def run_episode(env, seed, actions=None, max_steps=None):
    """Observations, rewards and infos of one episode with a seeded action stream."""
    rng = np.random.default_rng(seed + 1000)
    obs, info = env.reset(seed=seed)
    out = {"obs": [obs], "rew": [], "info": [info]}
    n = 0
    while True:
        a = rng.uniform(-1, 1, env.action_space.shape) if actions is None else actions
        obs, r, term, trunc, info = env.step(a)
        out["obs"].append(obs)
        out["rew"].append(r)
        out["info"].append(info)
        n += 1
        if term or trunc or (max_steps is not None and n >= max_steps):
            return out


def assert_same_episode(a, b):
    """Two ``run_episode`` outputs are identical: observations, rewards and contact forces."""
    assert len(a["obs"]) == len(b["obs"])
    for x, y in zip(a["obs"], b["obs"]):
        np.testing.assert_array_equal(x, y)
    assert a["rew"] == b["rew"]
    for x, y in zip(a["info"][1:], b["info"][1:]):
        np.testing.assert_array_equal(x["contact_force_N"], y["contact_force_N"])


def assert_record_matches_simulation(rec, res, n_collectors):
    """An environment's solver-rate record equals ``pcenv.simulation``'s result over their common steps."""
    n = min(len(rec["t_s"]), len(res.t_s))
    assert n > 200
    np.testing.assert_array_equal(rec["t_s"][:n], res.t_s[:n])
    for j in range(n_collectors):
        np.testing.assert_allclose(rec["contact_force_N"][:n, 0, j], res.contact_force_N(0, j)[:n],
                                   rtol=1e-12, atol=1e-9)
    return n


@pytest.fixture(scope="module")
def lite_quick():
    from pcenv.envs.pantograph_env import PantographLiteEnv

    return PantographLiteEnv(**QUICK["pcenv/PantographLite-v0"])

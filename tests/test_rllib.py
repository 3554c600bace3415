"""pcenv.rllib.register(): the ids in Ray Tune's registry, made from an env_config as Ray makes
them, the arguments checked by name."""

import numpy as np
import pytest


def test_registered_ids_make_the_environment_from_an_env_config():
    pytest.importorskip("ray.tune")
    from ray.tune.registry import ENV_CREATOR, _global_registry

    from pcenv.rllib import register

    ids = register()
    assert "pcenv/PantographLite-v0" in ids and register() == ids  # idempotent
    creator = _global_registry.get(ENV_CREATOR, "pcenv/PantographLite-v0")
    env = creator({"start_m": 40.0, "section_m": [50.0, 60.0], "speed_kmh": 300.0})
    obs, info = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape and info["speed_kmh"] == 300.0
    _, r, *_ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    assert np.isfinite(r)
    env.close()
    with pytest.raises(ValueError, match="'speed'"):  # a misspelt argument named
        creator({"speed": 300.0})

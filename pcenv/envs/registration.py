"""Gymnasium ids of the pcenv environments (entry points are strings: nothing heavy is imported)."""

from __future__ import annotations

ENV_IDS = {
    "pcenv/Pantograph-v0": "pcenv.envs.pantograph_env:PantographEnv",
    "pcenv/DoublePantograph-v0": "pcenv.envs.pantograph_env:DoublePantographEnv",
    "pcenv/PantographLite-v0": "pcenv.envs.pantograph_env:PantographLiteEnv",
}
# the native vector environments (gym.make_vec(..., vectorization_mode="vector_entry_point"))
VECTOR_ENTRY_POINTS = {
    "pcenv/Pantograph-v0": "pcenv.envs.vector_env:PantographVectorEnv",
    "pcenv/DoublePantograph-v0": "pcenv.envs.vector_env:DoublePantographVectorEnv",
    "pcenv/PantographLite-v0": "pcenv.envs.vector_env:PantographLiteVectorEnv",
}


def register_envs() -> list[str]:
    """Register the ids with Gymnasium (idempotent); returns them."""
    import gymnasium

    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, vector_entry_point=VECTOR_ENTRY_POINTS[env_id],
                               nondeterministic=False)
    return list(ENV_IDS)

"""Per-id presets of the environments: the arguments each id sets over ``PantographEnv``'s defaults,
kept as bundled YAML (``pcenv/configs/environments/presets.yaml``) rather than in the classes."""

from __future__ import annotations

import inspect

import yaml

from pcenv.config.bundled import CONFIG_DIR
from pcenv.config.loader import did_you_mean

PRESETS_FILE = CONFIG_DIR / "environments" / "presets.yaml"


def load_presets(env_ids, init) -> dict[str, dict]:
    """{id: {argument: value}} for ``env_ids``, each argument checked against the signature of
    ``init`` (PantographEnv.__init__): a typo names the id, the key, the allowed ones and the
    closest of them (the values are checked where the environment is made, by its EnvParams)."""
    data = yaml.safe_load(PRESETS_FILE.read_text(encoding="utf-8")) or {}
    allowed = [k for k in inspect.signature(init).parameters if k != "self"]
    out = {}
    for env_id in env_ids:
        entry = data.get(env_id)
        if not isinstance(entry, dict):
            raise ValueError(f"{PRESETS_FILE}: {env_id!r} must map arguments to values (got {entry!r})")
        bad = sorted(set(entry) - set(allowed))
        if bad:
            raise ValueError(f"{PRESETS_FILE}: {env_id}.{bad[0]}: unknown argument; allowed are {allowed}"
                             f"{did_you_mean(bad[0], allowed)}")
        out[env_id] = dict(entry)
    extra = sorted(set(data) - set(env_ids))
    if extra:
        raise ValueError(f"{PRESETS_FILE}: {extra[0]!r}: not an environment id; ids are {list(env_ids)}")
    return out

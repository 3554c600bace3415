"""Per-id presets come from bundled YAML, are checked by name, and are what the ids get."""

from __future__ import annotations

import pytest
import yaml

from pcenv.envs import presets
from pcenv.envs.pantograph_env import DoublePantographEnv, PantographEnv, PantographLiteEnv

IDS = ["pcenv/Pantograph-v0", "pcenv/DoublePantograph-v0", "pcenv/PantographLite-v0"]


def test_the_ids_take_the_bundled_presets():
    data = yaml.safe_load(presets.PRESETS_FILE.read_text())
    assert data["pcenv/DoublePantograph-v0"] == {"n_pantographs": 2, "n_spans": 17}
    assert DoublePantographEnv._DEFAULTS == data["pcenv/DoublePantograph-v0"]
    assert PantographLiteEnv._DEFAULTS == {"catenary": "en50318", "pantograph_model": "lumped", "speed_kmh": 250.0}
    assert PantographEnv._DEFAULTS == {}


def test_a_typo_in_a_preset_names_the_id_and_the_key(tmp_path, monkeypatch):
    bad = tmp_path / "presets.yaml"
    bad.write_text("pcenv/Pantograph-v0: {}\npcenv/DoublePantograph-v0: {n_pantograph: 2}\n"
                   "pcenv/PantographLite-v0: {}\n")
    monkeypatch.setattr(presets, "PRESETS_FILE", bad)
    with pytest.raises(ValueError, match=r"pcenv/DoublePantograph-v0\.n_pantograph: unknown argument; allowed are"):
        presets.load_presets(IDS, PantographEnv.__init__)
    bad.write_text("pcenv/Pantograph-v0: {}\npcenv/DoublePantograph-v0: {}\npcenv/PantographLite-v0: {}\n"
                   "pcenv/Pantograph-v9: {}\n")
    with pytest.raises(ValueError, match=r"'pcenv/Pantograph-v9': not an environment id"):
        presets.load_presets(IDS, PantographEnv.__init__)

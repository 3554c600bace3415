#!/usr/bin/env bash
# The environments' tests on the oldest Gymnasium pcenv supports (1.2.2, the one Ray's RLlib pins),
# and RLlib's PPO on them (its checkpoints scored beside an SB3 policy), in a second environment
# (.venv-gym12: pcenv with its rl and dev extras, torch as the CPU build, ray[rllib]); the main .venv
# has the newest Gymnasium. Run after scripts/setup.sh (the numba cache it compiled is shared
# through the source tree).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv-gym12/bin/python ]; then
  "$PY" -m venv .venv-gym12
fi
.venv-gym12/bin/python -m pip install -q --upgrade pip
.venv-gym12/bin/python -m pip install -q "torch==2.13.0"
.venv-gym12/bin/python -m pip install -q -e ".[rl,dev]" "gymnasium==1.2.2" "ray[rllib]>=2.40"
.venv-gym12/bin/python -c "import gymnasium; assert gymnasium.__version__ == '1.2.2', gymnasium.__version__"
.venv-gym12/bin/python -m pytest -q tests/envs tests/test_rllib.py tests/agents/test_rllib.py

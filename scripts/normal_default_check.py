"""`pcenv evaluate` as the contact-normal check of the environments' default runs it
(docs/environments.md, "Contact normal"): the same command line, with two things made blind to
``pantograph.contact_normal`` so that a policy and its residual feedforward run unchanged on the
deformed normal: the tuned gains' plant digest (``registry._params_repr``) and the policy file's
refusal of another environment (``--env-kwarg overrides=[...]`` would differ from the training's).

    .venv/bin/python scripts/normal_default_check.py evaluate --controller POLICY.zip \
        --env-kwarg "overrides=[pantograph.contact_normal=deformed]" --json F
"""
import dataclasses
import sys

import agents.policy as policy
import pcenv.controllers.registry as reg

_digest_repr = reg._params_repr
_refuse = policy._refuse_difference


def _blind_repr(p):
    if dataclasses.is_dataclass(p) and hasattr(p, "contact_normal"):
        p = dataclasses.replace(p, contact_normal="undeformed")
    return _digest_repr(p)


def _refuse_but_the_normal(label, key, mine, theirs):
    normal = ["pantograph.contact_normal=deformed"], ["pantograph.contact_normal=undeformed"]
    if key == "overrides" and list(mine or []) == [] and list(theirs or []) in normal:
        return None
    return _refuse(label, key, mine, theirs)


reg._params_repr = _blind_repr
policy._refuse_difference = _refuse_but_the_normal
from pcenv.cli import main  # noqa: E402

sys.exit(main(sys.argv[1:]))

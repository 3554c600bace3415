"""``pcenv evaluate`` and ``pcenv tune``: argument parsing and the commands themselves."""

from __future__ import annotations

import json
import sys
from pathlib import Path


def _kwargs(items: list[str], flag: str) -> dict:
    from pcenv.config.loader import OverrideError, parse_override
    from pcenv.errors import first_line

    out = {}
    for text in items:
        try:
            key, value = parse_override(text, empty=None)
        except OverrideError as exc:
            if exc.part == "value":
                raise ValueError(f"{flag} {text!r}: VALUE is not valid YAML ({first_line(exc.reason)})") from None
            raise ValueError(f"{flag} {text!r}: must be KEY=VALUE (VALUE read as YAML)") from None
        *parents, leaf = key.split(".")
        node = out
        for part in parents:  # actuator.location=head -> {"actuator": {"location": "head"}}
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ValueError(f"{flag} {text!r}: {part} is already given a value, not a mapping")
        node[leaf] = value
    return out


def _speeds(text: str | None):
    if text is None:
        return None  # the environment's test speeds
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--speeds {text!r}: must be comma-separated speeds in km/h, e.g. 300,350") from None
    if not vals or any(not v > 0 for v in vals):
        raise ValueError(f"--speeds {text!r}: must be comma-separated speeds > 0 km/h")
    return vals


def add_parsers(sub) -> None:
    from pcenv.evaluation import DEFAULT_EPISODES, TEST_SEED

    sp = sub.add_parser("evaluate", help="controllers and policies on the held-out test episodes")
    sp.add_argument("--env", help="environment id (default: the policy's)")
    sp.add_argument("--controller", action="append", default=[], metavar="NAME_OR_ZIP",
                    help="passive, pid, skyhook, repetitive or a policy file .zip (repeatable)")
    sp.add_argument("--speeds", help="comma-separated speeds in km/h (default the test speeds: 300,325,350,375,400; Lite 200-300)")
    sp.add_argument("--episodes", type=int, default=DEFAULT_EPISODES, help=f"episodes per speed (default {DEFAULT_EPISODES})")
    sp.add_argument("--seed", type=int, default=TEST_SEED, help=f"first episode seed (default {TEST_SEED})")
    sp.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE",
                    help="environment argument, VALUE as YAML (repeatable)")
    sp.add_argument("--group", action="append", default=[], metavar="LABEL=A,B,...",
                    help="summarise controllers of the call together (e.g. the training seeds of one "
                         "configuration): mean, spread and range over them (repeatable)")
    sp.add_argument("--json", help="write the results as JSON")
    sp.add_argument("--markdown", help="write the results as markdown tables (per controller, then the groups)")
    sp.add_argument("--plot", help="write figures into this folder")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    sp.set_defaults(func=cmd_evaluate)

    sp = sub.add_parser("tune", help="tune a classical controller on training conditions (writes tuned.yaml)")
    sp.add_argument("--env", required=True, help="environment id")
    sp.add_argument("--controller", required=True, help="pid, skyhook or repetitive")
    sp.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE",
                    help="environment argument, VALUE as YAML (repeatable); actuator.location picks the entry")
    sp.add_argument("--episodes", type=int, default=2, help="training episodes per speed (default 2)")
    sp.add_argument("--out", help="tuned-gains file to update (default the bundled pcenv/controllers/tuned.yaml)")
    sp.add_argument("--quiet", action="store_true")
    sp.set_defaults(func=cmd_tune)


def _fail(command: str, exc: Exception) -> int:
    print(f"pcenv {command}: error: {exc}", file=sys.stderr)
    return 2


def cmd_evaluate(args) -> int:
    from pcenv.evaluation import evaluate, format_table, public
    from pcenv.evaluation.groups import format_groups, group_rows, parse_groups
    from pcenv.io import atomic_write_text

    try:
        if not args.controller:
            raise ValueError("--controller: give at least one (passive, pid, skyhook, repetitive or a policy .zip)")
        groups = parse_groups(args.group, list(dict.fromkeys(args.controller)))  # checked before the runs
        for out in (args.json, args.markdown):
            if out:
                Path(out).resolve().parent.mkdir(parents=True, exist_ok=True)
        result = evaluate(args.env, args.controller, _speeds(args.speeds), args.episodes, args.seed,
                          _kwargs(args.env_kwarg, "--env-kwarg"), progress=not args.quiet,
                          keep_traces=bool(args.plot))
    except (ValueError, FileNotFoundError) as exc:
        if args.debug:
            raise
        return _fail("evaluate", exc)
    if groups:
        result["groups"] = group_rows(result, groups)
    print(format_table(result))
    if groups:
        print()
        print(format_groups(result["groups"]))
    if args.json:
        atomic_write_text(args.json, json.dumps(public(result), indent=2))
        print(f"wrote {args.json}")
    if args.markdown:
        atomic_write_text(args.markdown, markdown_tables(result))
        print(f"wrote {args.markdown}")
    if args.plot:
        from pcenv.evaluation.plots import plot_evaluation

        paths = plot_evaluation(result, args.plot)
        print(f"wrote {len(paths)} figures into {args.plot}")
    return 0


def markdown_tables(result: dict) -> str:
    """Per pantograph the per-controller table, then the groups' table (if any)."""
    from pcenv.evaluation.groups import format_groups_markdown
    from pcenv.evaluation.protocol import format_markdown

    pans = sorted({r["pantograph"] for r in result["results"]})
    parts = [f"{result['env']}, episode seeds {result['episode_seeds']} per speed"]
    for p in pans:
        if len(pans) > 1:
            parts.append(f"pantograph {p}")
        parts.append(format_markdown(result, pantograph=p))
        if result.get("groups"):
            parts.append("std reduction against passive over the members of each group: mean ± spread [min, max]")
            parts.append(format_groups_markdown(result["groups"], pantograph=p))
    return "\n\n".join(parts) + "\n"


def cmd_tune(args) -> int:
    from pcenv.evaluation.tuning import tune

    try:
        entry, path = tune(args.env, args.controller, _kwargs(args.env_kwarg, "--env-kwarg"), args.episodes,
                           args.out, progress=not args.quiet)
    except ValueError as exc:
        if args.debug:
            raise
        return _fail("tune", exc)
    shown = {k: v for k, v in entry.items() if not k.startswith("response_")}
    print(f"{args.controller} on {args.env}: {shown}")
    print(f"wrote {path}")
    return 0

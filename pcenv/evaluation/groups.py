"""Groups of controllers summarised together: the training seeds of one configuration.

``pcenv evaluate --group LABEL=A,B,C`` names controllers of the call (policy files of three training
seeds, say); each group gets, per speed and pantograph and averaged over the speeds, the mean, the
spread (standard deviation over the members, as the per-episode ``*_spread`` fields) and the range
of the members' figures. The members ran on the same episodes, so the spread is the training seed's.
"""

from __future__ import annotations

import numpy as np

GROUP_KEYS = ("std_N", "std_reduction_pct", "mean_N", "loss_pct", "actuator_rms_N")


def parse_group(text: str, controllers: list[str]) -> tuple[str, list[str]]:
    """``LABEL=A,B,...`` -> (label, members); every member must be one of ``controllers``."""
    label, sep, rest = text.partition("=")
    members = [m.strip() for m in rest.split(",") if m.strip()]
    if not sep or not label.strip() or not members:
        raise ValueError(f"--group {text!r}: must be LABEL=CONTROLLER,CONTROLLER,... (controllers of this call)")
    for m in members:
        if m not in controllers:
            raise ValueError(f"--group {text!r}: {m!r} is not a --controller of this call; allowed are {controllers}")
    if len(set(members)) != len(members):
        raise ValueError(f"--group {text!r}: a member is named twice")
    return label.strip(), members


def parse_groups(items: list[str], controllers: list[str]) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for text in items:
        label, members = parse_group(text, controllers)
        if label in out or label in controllers:
            raise ValueError(f"--group {text!r}: the label {label!r} is already used (by a group or a controller)")
        out[label] = members
    return out


def _stats(values) -> dict:
    v = np.asarray(values, dtype=float)
    return {"mean": float(v.mean()), "spread": float(v.std()), "min": float(v.min()), "max": float(v.max())}


def group_rows(result: dict, groups: dict[str, list[str]]) -> list[dict]:
    """One row per group, speed and pantograph, then one per group and pantograph with ``speed_kmh``
    ``"mean"`` (the members' figures averaged over the speeds first)."""
    rows = result["results"]
    speeds = result["speeds_kmh"]
    pans = sorted({r["pantograph"] for r in rows})
    at = {(r["controller"], r["speed_kmh"], r["pantograph"]): r for r in rows}
    out = []
    for label, members in groups.items():
        for p in pans:
            for v in list(speeds) + ["mean"]:
                row = {"group": label, "members": list(members), "speed_kmh": v, "pantograph": p}
                for key in GROUP_KEYS:
                    if v == "mean":
                        vals = [np.mean([at[(m, s, p)][key] for s in speeds]) for m in members]
                    else:
                        vals = [at[(m, v, p)][key] for m in members]
                    for stat, x in _stats(vals).items():
                        row[f"{key}_{stat}"] = x
                out.append(row)
    return out


def format_groups(grows: list[dict]) -> str:
    """Plain text: the std reduction's mean, spread and range over each group's members."""
    if not grows:
        return ""
    multi = any(r["pantograph"] for r in grows)
    width = max([len(r["group"]) for r in grows] + [5])
    head = (f"{'group':<{width}} {'n':>2} {'km/h':>6}" + (" pan" if multi else "") +
            f" {'std red % mean':>14} {'spread':>7} {'min':>6} {'max':>6} {'mean N':>8} {'loss % max':>10}")
    lines = ["over the members of each group (training seeds):", head, "-" * len(head)]
    for r in grows:
        v = r["speed_kmh"]
        lines.append(f"{r['group']:<{width}} {len(r['members']):>2} " + (f"{v:>6.0f}" if v != "mean" else f"{v:>6}") +
                     (f" {r['pantograph']:>3d}" if multi else "") +
                     f" {r['std_reduction_pct_mean']:>14.1f} {r['std_reduction_pct_spread']:>7.1f}"
                     f" {r['std_reduction_pct_min']:>6.1f} {r['std_reduction_pct_max']:>6.1f}"
                     f" {r['mean_N_mean']:>8.1f} {r['loss_pct_max']:>10.3f}")
    return "\n".join(lines)


def format_groups_markdown(grows: list[dict], pantograph: int = 0) -> str:
    """Markdown: per group the std reduction (mean +/- spread over the members, and the range) per speed."""
    rows = [r for r in grows if r["pantograph"] == pantograph]
    speeds = list(dict.fromkeys(r["speed_kmh"] for r in rows))
    labels = list(dict.fromkeys(r["group"] for r in rows))
    head = ("| group (members) | " + " | ".join(
        f"{v:g} km/h" if v != "mean" else "mean over speeds" for v in speeds) + " |")
    lines = [head, "|" + "---|" * (len(speeds) + 1)]
    members = {}
    for label in labels:
        mine = {r["speed_kmh"]: r for r in rows if r["group"] == label}
        n = len(next(iter(mine.values()))["members"])
        cells = [f"{mine[v]['std_reduction_pct_mean']:+.1f} ± {mine[v]['std_reduction_pct_spread']:.1f} "
                 f"[{mine[v]['std_reduction_pct_min']:+.1f}, {mine[v]['std_reduction_pct_max']:+.1f}]" for v in speeds]
        lines.append(f"| {label} ({n}) | " + " | ".join(cells) + " |")
        members[label] = next(iter(mine.values()))["members"]
    lines.append("")
    lines += [f"{label}: {', '.join(m)}" for label, m in members.items()]
    return "\n".join(lines)

"""EN 50318:2002 validation: run the reference case and compare with the standard's ranges."""

from __future__ import annotations

from typing import Iterable

from pcenv.config import load_scenario

# Ranges per ../shared/reference/en50318.md (EN 50318:2002, quoted in Wang, Liu et al., IEEE).
EN50318_RANGES = {
    "250": {"mean_N": (110, 120), "std_N": (26, 31), "stat_max_N": (190, 210), "stat_min_N": (20, 40),
            "max_N": (175, 210), "min_N": (50, 75), "uplift_max_mm": (48, 55), "loss_pct": (0, 0)},
    "300": {"mean_N": (110, 120), "std_N": (32, 40), "stat_max_N": (210, 230), "stat_min_N": (-5, 20),
            "max_N": (190, 225), "min_N": (30, 55), "uplift_max_mm": (55, 65), "loss_pct": (0, 0)},
}


def compare(summary: dict, speed_key: str) -> dict:
    """Each quantity of one case: our value, the range and whether it lies inside."""
    total = summary["pantographs"][0]["total"]
    values = dict(total)
    values["uplift_max_mm"] = summary["uplift_max_mm"]
    out = {}
    for q, (lo, hi) in EN50318_RANGES[speed_key].items():
        v = float(values[q])
        out[q] = {"value": v, "range": [lo, hi], "ok": bool(lo <= v <= hi)}
    return out


def validate(speeds: Iterable[str] = ("250", "300"), overrides: Iterable[str] = (), progress: bool = False):
    """Run the bundled ``en50318`` scenario at each speed; returns the validation JSON dict."""
    from pcenv.simulation import simulate

    cases = {}
    for key in speeds:
        s = load_scenario("en50318", [*overrides, f"speed_kmh={float(key)}"])
        cases[key] = compare(simulate(s, progress=progress).summary(), key)
    return {"standard": "EN 50318:2002", "cases": cases}


def format_table(report: dict) -> str:
    lines = []
    for key, case in report["cases"].items():
        lines.append(f"EN 50318 reference case at {key} km/h")
        lines.append(f"  {'quantity':<16}{'pcenv':>10}   {'range':<14}{'':>4}")
        for q, row in case.items():
            lo, hi = row["range"]
            lines.append(f"  {q:<16}{row['value']:>10.2f}   {f'{lo} .. {hi}':<14}{'in' if row['ok'] else 'OUT':>4}")
    return "\n".join(lines)

"""``report.md``: the findings (ours beside the paper's), Tables 2 and 3, figures, the cases.

:func:`render_report` is pure (findings, tables, figure list and run facts in, markdown out), so it
can be tested on synthetic results; figure links are relative (``figures/<name>.png``), so the
report and its ``figures/`` folder can be copied together into ``docs/`` (as
``docs/reproduction.md`` plus ``docs/figures/``) from a full run.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

from pcenv.reproduce.findings import Finding

PAPER = "Zhou, Zhang, Li, J. Zhejiang Univ. Sci. A 12(12), 2011"

# What the runs so far showed where a finding did not hold (shown only for findings that do not hold;
# measured on the quick settings with the reference solver, see tests/reproduce/test_findings.py).
EXPLANATIONS = {
    1: "Findings 1 and 2: with the EN 50318 penalty contact stiffness (50 kN/m, `contact_stiffness_N_m`) the "
       "hybrid and rigid models give nearly the same vertical force and acceleration statistics, unfiltered and "
       "in both bands (docs/pantographs.md): the strips' vertical modes (111.68 Hz and up) lie far above the "
       "contact spring on the strip mass (sqrt(50 kN/m / 3.56 kg) = 19 Hz), so the contact filters them out. The "
       "paper does not publish its contact compliance; it has not been tuned here. A stiffer contact (up to "
       "1e8 N/m, docs/contact-stiffness.md) does not make finding 1 hold either.",
    3: "Finding 3: the hybrid spectrum does have its largest peak above 50 Hz in the 100-130 Hz band, and the "
       "peak moves down when the strip's moduli are scaled by 0.8, but by less than the strip's second mode "
       "(see the ratios above), outside the 3 % margin. The peak is broad (Fig. 8) and under --quick the 1 ms "
       "step lowers frequencies near 110 Hz by about 4 % (omega dt = 0.7), so a run at the full settings is "
       "needed before reading more into the difference.",
    4: "Finding 4: the hybrid model does not lose contact of the total force at a lower sweep speed than the "
       "rigid one (Fig. 7); at the full settings it first loses it at a higher one, the reverse of the paper's "
       "order. With the penalty spread over each strip's width the strips' pitch is held back and the hybrid's "
       "total force fluctuates a little less than the rigid's (finding 1); as in findings 1 and 2, their "
       "vertical dynamics are nearly the same with this contact stiffness.",
    5: "Finding 5: the paper does not say how it imposed its 20 mm height error, so two shapes are run, both "
       "raising the wire by 20 mm at 371 m. The dropper length error (`irregularity.defects` by dropper) raises "
       "its static height with linear ramps to the neighbouring droppers (363 and 379 m): a 16 m wide bump, "
       "passed in 0.17 s at 350 km/h, a low-frequency excitation. The 1 m raised-cosine bump of the running "
       "surface (by position) is passed in 10 ms: the wire rises away from the strips, which lose contact "
       "there and meet it again softly. In neither shape does either model's vertical strip acceleration rise "
       "near the defect (Figs. 13, 14 and 13 b, 14 b), and the two models react alike.",
    6: "Finding 6: the trailing pantograph's force fluctuates more than the leading one's in the hybrid model, "
       "as the paper has it, but in the rigid model it does too (Fig. 16), where the paper has the rear close "
       "to the front: the rigid clause misses, so the contrast between the models is not there.",
    7: "Finding 7: the bundled hybrid and rigid heads take the deformed normal (`pantograph.contact_normal: "
       "deformed`, both solvers, docs/pantographs.md), so the force turns with the strips' roll and bending "
       "slope: the Z force std on the seed line at 350 km/h is 11.09 N (hybrid) against 11.54 N (rigid), a "
       "ratio of 0.96, so the criterion misses: the Z force comes mostly from the strips' roll on their mount "
       "springs, common to both models. X is friction in both (a wire's force is normal to its axis), so its "
       "histories correlate fully and its ratio is that of the vertical forces. With the undeformed normal "
       "(`--set pantograph.contact_normal=undeformed`) Z is friction turned by the strips' lateral vibration "
       "alone: 0.009 N std in the hybrid model, zero in the rigid one.",
}


def notes_for(findings: list[Finding]) -> list[str]:
    """The explanations of the findings that do not hold (findings 1 and 2 share one)."""
    failed = {f.number for f in findings if f.holds is False}
    keys = sorted({1 if n == 2 else n for n in failed})
    return [EXPLANATIONS[k] for k in keys if EXPLANATIONS.get(k)]


def _holds(h: bool | None) -> str:
    return {True: "**holds**", False: "**does not hold**", None: "not run"}[h]


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _n(v, digits: int = 1) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def render_report(findings: list[Finding], table2: dict | None, table3: dict | None,
                  figures: Iterable[tuple[str, str]], cases: list[dict], info: dict,
                  figure_dir: str = "figures") -> str:
    """The markdown report. ``cases`` rows: case, model, speed_kmh, std_N, loss_pct, wall_s, hash;
    ``info``: command, mode, settings, solver, wall_s, notes (list of str), xfail (finding -> reason)."""
    L: list[str] = []
    L.append("# Reproduction of the seed paper's findings")
    L.append("")
    L.append(f"Paper: {PAPER} (`../shared/seed/`, numbers in `../shared/reference/seed-case.md`).")
    L.append(f"Generated by `{info.get('command', 'pcenv reproduce')}` ({info.get('mode', 'full')} settings: "
             f"{info.get('settings', '')}; solver `{info.get('solver', 'reference')}`; "
             f"{info.get('n_cases', len(cases))} cases, {info.get('wall_s', 0.0):.0f} s wall).")
    L.append("Nothing in the models was tuned to make a finding hold; the criteria and margins below were fixed "
             "before the runs. Where a finding does not hold, that is the result.")
    L.append("")
    L.append("## Findings")
    L.append("")
    n_hold = sum(1 for f in findings if f.holds)
    L.append(f"{n_hold} of {len(findings)} hold.")
    L.append("")
    L.append("| # | finding | paper | ours | criterion | result |")
    L.append("|---|---|---|---|---|---|")
    for f in findings:
        L.append(f"| {f.number} | {_cell(f.title)} ({f.figure}) | {_cell(f.paper)} | {_cell(f.ours)} | "
                 f"{_cell(f.criterion)} | {_holds(f.holds)} |")
    L.append("")
    for f in findings:
        L.append(f"{f.number}. {f.title}: paper {f.paper}; ours {f.ours}: {_holds(f.holds).replace('**', '')}."
                 + (f" {f.note}" if f.note else ""))
    notes = info.get("notes") or []
    if notes:
        L.append("")
        for note in notes:
            L.append(f"- {note}")
    L.append("")
    if table2:
        L.append("## Table 2: natural frequencies of the flexible collector strip (Hz)")
        L.append("")
        L.append("| mode | paper | ours | difference | shape (ours) |")
        L.append("|---|---|---|---|---|")
        for k, (p, o) in enumerate(zip(table2["paper_hz"], table2["ours_hz"])):
            shape = table2.get("shapes", [""] * 5)[k] if k < len(table2.get("shapes", [])) else ""
            L.append(f"| {k + 1} | {p:.2f} | {o:.2f} | {100 * (o / p - 1):+.3f} % | {_cell(shape)} |")
        L.append("")
        L.append("The strip's section properties are calibrated to these frequencies (`docs/strip.md`); this "
                 "table checks the calibration, it is not an independent result.")
        L.append("")
    if table3:
        L.append("## Table 3: contact force at 350 km/h (N)")
        L.append("")
        L.append("| method | mean | min | max | std | min / max unfiltered | std unfiltered | std 20-200 Hz | loss (%) |")
        L.append("|---|---|---|---|---|---|---|---|---|")
        paper = table3.get("paper", {})
        for key, label in (("field test", "field test (paper)"), ("hybrid", "hybrid model (paper)"),
                           ("rigid", "rigid model (paper)")):
            if key in paper:
                p = paper[key]
                L.append(f"| {label} | {p['mean']:.2f} | {p['min']:.2f} | {p['max']:.2f} | - | - | - | - | - |")
        for key, label in (("hybrid", "hybrid model (ours)"), ("rigid", "rigid model (ours)")):
            o = table3.get("ours", {}).get(key)
            if o:
                L.append(f"| {label} | {o['mean']:.2f} | {o['min']:.2f} | {o['max']:.2f} | {o['std']:.2f} | "
                         f"{o['raw_min']:.2f} / {o['raw_max']:.2f} | {_n(o.get('raw_std'), 2)} | "
                         f"{_n(o.get('high_band_std'), 2)} | {o['loss_pct']:.2f} |")
        L.append("")
        L.append("Ours: total vertical force of the pantograph in the evaluation section; mean, min, max and std of "
                 "the 0-20 Hz filtered force (EN 50317), then the unfiltered extremes and std and the std of the "
                 "20-200 Hz band (where the strip modes lie), loss of contact on the unfiltered force. The paper's "
                 "minima of 0 N are unfiltered (a contact loss), so they compare with the unfiltered column. Stated, not tuned: the uplift follows the published DSA380 static force and "
                 "aerodynamic law (186.8 N at 350 km/h), so the mean is set by it, not fitted to the paper.")
        L.append("")
    figures = list(figures)
    if figures:
        L.append("## Figures")
        L.append("")
        for name, caption in figures:
            L.append(f"![{caption}]({figure_dir}/{name})")
            L.append("")
            L.append(f"*{caption}.*")
            L.append("")
    if cases:
        L.append("## Cases")
        L.append("")
        L.append("| case | model | speed (km/h) | std (N) | loss total (%) | wall (s) | config hash |")
        L.append("|---|---|---|---|---|---|---|")
        for r in cases:
            L.append(f"| `{r['case']}` | {r['model']} | {r['speed_kmh']:g} | {_n(r.get('std_N'))} | "
                     f"{_n(r.get('loss_pct'), 2)} | {_n(r.get('wall_s'), 0)} | `{str(r.get('hash', ''))[:12]}` |")
        L.append("")
        L.append("Each case is stored in `cases/<case>.npz` (time series, the `timeseries.csv` columns of "
                 "`docs/cli.md`) and `cases/<case>.json` (scenario, summary, config hash); a case whose "
                 "two-pantograph rows show std only gives the leading pantograph's here.")
        L.append("")
    return "\n".join(L)


def case_rows(records: Iterable[dict]) -> list[dict]:
    rows = []
    for rec in records:
        p = rec["summary"]["pantographs"][0]["total"]
        rows.append({"case": rec["case"], "model": rec["model"], "speed_kmh": rec["speed_kmh"],
                     "std_N": p["std_N"], "loss_pct": p["loss_pct"], "wall_s": rec.get("wall_s"),
                     "hash": rec.get("hash", "")})
    return rows


def findings_json(findings: list[Finding], table2: dict | None, table3: dict | None) -> str:
    def clean(v):
        if isinstance(v, dict):
            return {str(k): clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if isinstance(v, float) and v != v:
            return None
        if v == float("inf"):
            return "inf"
        return v

    data = {"findings": [{"number": f.number, "title": f.title, "figure": f.figure, "paper": f.paper,
                          "ours": f.ours, "criterion": f.criterion, "holds": f.holds, "values": clean(f.values),
                          "note": f.note}
                         for f in findings],
            "table2": table2, "table3": clean(table3)}
    return json.dumps(data, indent=2)


def write_report(out: Path, text: str, findings_text: str) -> Path:
    from pcenv.io import atomic_write_text

    atomic_write_text(Path(out) / "findings.json", findings_text)
    return atomic_write_text(Path(out) / "report.md", text)

"""The actuator's bound on the protocol's test episodes: the best open-loop command per episode.

For every test speed and episode of ``pcenv evaluate`` (same environment arguments, seeds and
irregularity), iterative learning over repeated passes finds the command that the actuator
would need with perfect knowledge of the episode (pcenv.controllers.oracle): once free, and once
restricted to the span-periodic harmonics (the bound of any span-periodic feedforward). Writes a
JSON (rows like the evaluation's, plus each pass's std) and a markdown table:

    .venv/bin/python scripts/oracle_bound.py --location head --passes 15 \
        --json docs/results/oracle-bound-head.json --markdown docs/results/oracle-bound-head.md
    .venv/bin/python scripts/oracle_bound.py --location head --passes 15 --max-force-N 300 --speeds 375,400 \
        --json docs/results/oracle-bound-head-300N.json --markdown docs/results/oracle-bound-head-300N.md
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def main() -> None:
    from tqdm import tqdm

    from pcenv.controllers.identify import DEFAULT_FREQUENCIES_HZ, identify_response
    from pcenv.controllers.oracle import oracle_feedforward
    from pcenv.envs.factory import make_env
    from pcenv.evaluation.protocol import DEFAULT_EPISODES, TEST_ENV_KWARGS, TEST_SEED, test_speeds
    from pcenv.io import atomic_write_text

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="pcenv/Pantograph-v0")
    ap.add_argument("--location", default="head", choices=("head", "frame"))
    ap.add_argument("--passes", type=int, default=15)
    ap.add_argument("--max-force-N", type=float, default=None, help="the actuator's force limit (default: the env's)")
    ap.add_argument("--span-harmonics", type=int, default=10)
    ap.add_argument("--reidentify", type=int, default=0,
                    help="at a pass worse than the best, identify the response afresh about the best command "
                         "(at most this many times per run) before halving the step")
    ap.add_argument("--episodes", type=int, default=DEFAULT_EPISODES)
    ap.add_argument("--speeds", default=None, help="comma-separated km/h (default: the test speeds)")
    ap.add_argument("--json", required=True)
    ap.add_argument("--markdown", required=True)
    a = ap.parse_args()
    speeds = [float(v) for v in a.speeds.split(",")] if a.speeds else list(test_speeds(a.env))
    actuator = {"location": a.location} if a.max_force_N is None else {"location": a.location, "max_force_N": a.max_force_N}
    kwargs = {**TEST_ENV_KWARGS, "actuator": actuator}
    env = make_env(a.env, kwargs)
    rows = []
    t0 = time.time()
    bar = tqdm(total=len(speeds) * a.episodes, desc="oracle", unit="episode")
    for v in speeds:
        for k in range(a.episodes):
            seed = TEST_SEED + k
            freqs = np.asarray(DEFAULT_FREQUENCIES_HZ)
            G = identify_response(env, v, freqs, seed=seed)  # the oracle knows this episode's plant
            n_p = env.unwrapped.n_pantographs
            prow = [{"speed_kmh": v, "episode": k, "seed": seed, **({"pantograph": p} if n_p > 1 else {})}
                    for p in range(n_p)]
            for label, H in (("free", None), ("periodic", a.span_harmonics)):
                r = oracle_feedforward(env, seed, v, passes=a.passes, response=(freqs, G), span_harmonics=H,
                                       reidentify=a.reidentify)
                p0, best = r.history[0], r.best
                max_N = env.unwrapped.actuator_params.max_force_N
                for p, row in enumerate(prow):
                    row["passive_std_N"] = float(p0["std_N"][p])
                    row["passive_mean_N"] = float(p0["mean_N"][p])
                    row["passive_loss_pct"] = float(p0["loss_pct"][p])
                    row[f"{label}_std_N"] = float(best["std_N"][p])
                    row[f"{label}_mean_N"] = float(best["mean_N"][p])
                    row[f"{label}_loss_pct"] = float(best["loss_pct"][p])
                    row[f"{label}_actuator_rms_N"] = float(best["actuator_rms_N"][p])
                    row[f"{label}_best_pass"] = r.best_pass
                    row[f"{label}_saturated_pct"] = float(100 * np.mean(np.abs(r.command_N[:, p]) >= 0.999 * max_N))
                    row[f"{label}_std_by_pass_N"] = [float(h["std_N"][p]) for h in r.history]
            rows.extend(prow)
            bar.update()
    bar.close()
    out = {"env": a.env, "env_kwargs": kwargs, "passes": a.passes, "span_harmonics": a.span_harmonics,
           **({"reidentify": a.reidentify} if a.reidentify else {}),
           "wall_s": round(time.time() - t0, 1), "rows": rows}
    for path in (a.json, a.markdown):
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(a.json, json.dumps(out, indent=1) + "\n")
    lines = [f"Open-loop bound on {a.env}, actuator at the {a.location} (limit "
             f"{env.unwrapped.actuator_params.max_force_N:g} N; {a.passes} passes per episode, "
             f"{a.episodes} episodes per speed; std: mean over the episodes; reduction: of that mean against passive's, as `pcenv evaluate` gives it)", "",
             "| speed km/h | passive std N | free command: std N (red. %) | span-periodic (H="
             f"{a.span_harmonics}): std N (red. %) | free: actuator rms N | free: mean N (passive) | "
             "free: loss % (passive) | free: command at its limit, % of steps |", "|---|---|---|---|---|---|---|---|"]
    n_p = env.unwrapped.n_pantographs
    if n_p > 1:  # a column for the pantograph (0: the leading one)
        lines[2] = lines[2].replace("| speed km/h |", "| speed km/h | pantograph |")
        lines[3] += "---|"
    for p in range(n_p):
        red_free, red_per = [], []
        for v in speeds:
            rs = [r for r in rows if r["speed_kmh"] == v and r.get("pantograph", 0) == p]
            ps = np.mean([r["passive_std_N"] for r in rs])
            fs = np.mean([r["free_std_N"] for r in rs])
            pe = np.mean([r["periodic_std_N"] for r in rs])
            rf, rp = 100 * (1 - fs / ps), 100 * (1 - pe / ps)  # as the protocol: of the episodes' mean std
            red_free.append(rf)
            red_per.append(rp)
            lines.append(f"| {v:g} | {f'{p} | ' if n_p > 1 else ''}{ps:.1f} | {fs:.1f} ({rf:+.1f}) | {pe:.1f} ({rp:+.1f}) | "
                         f"{np.mean([r['free_actuator_rms_N'] for r in rs]):.1f} | "
                         f"{np.mean([r['free_mean_N'] for r in rs]):.1f} ({np.mean([r['passive_mean_N'] for r in rs]):.1f}) | "
                         f"{np.mean([r['free_loss_pct'] for r in rs]):.3f} ({np.mean([r['passive_loss_pct'] for r in rs]):.3f}) | "
                         f"{np.mean([r['free_saturated_pct'] for r in rs]):.1f} |")
        lines.append(f"| mean over speeds | {f'{p} | ' if n_p > 1 else ''}| ({np.mean(red_free):+.1f}) | "
                     f"({np.mean(red_per):+.1f}) | | | | |")
    atomic_write_text(a.markdown, "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

"""What stands between a policy and no contact loss on one test episode: the actuator, the
observation, or the learning?

On one episode (default: test episode 1000002 at 350 km/h, where the shipped head policies keep one
loss sample), the policy's actions are recorded and then replayed open-loop (the simulator is
deterministic for a seed: the replay gives the same forces, checked). Then:

1. **Actuator, with perfect knowledge**: a full-force (+1) pulse of 2-32 ms, ending 0-60 ms before
   the first loss sample, is added to the recorded actions; each pulse is one episode. Which remove
   the loss, and at what cost in std and mean? Beside them, constant offsets of the whole command.
2. **Observation**: the same actions replayed on the same episode without its running-surface bumps
   (the random profile kept: it is drawn before the bumps); the first control step at which the
   measured observation differs, against the latest pulse start that removes the loss.

Prints a summary and writes JSON (``--json``). About two minutes here.

    .venv/bin/python scripts/loss_sample.py --json docs/results/loss-sample-350.json
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from pcenv.envs.factory import make_env  # noqa: E402
from pcenv.evaluation.protocol import TEST_SURFACE, load_candidates, resolve_env  # noqa: E402
from pcenv.io import atomic_write_text  # noqa: E402

POLICY = "agents/policies/pantograph-v0-head-residual-ppo-scale1/seed0/final_model.zip"


def episode(env, seed, speed_kmh, policy=None, actions=None):
    """One episode, by the policy (deterministic) or by a list of actions; (actions, observations,
    total force, position, time, metrics)."""
    u = env.unwrapped
    obs, _ = env.reset(seed=seed, options={"speed_kmh": speed_kmh})
    if policy is not None:
        policy.reset()
    acts, obs_all, k, start = [], [obs], 0, True
    while True:
        a = policy.predict(obs, episode_start=np.array([start]), deterministic=True)[0] if policy else actions[k]
        start = False
        k += 1
        acts.append(np.asarray(a, dtype=np.float32).copy())
        obs, _, term, trunc, info = env.step(a)
        if term:
            raise RuntimeError(f"episode failed: {info.get('error')}")
        obs_all.append(obs)
        if trunc:
            rec = u.episode_record()
            return (np.array(acts), np.array(obs_all), rec["contact_force_N"][:, 0, :].sum(axis=1),
                    rec["position_m"][:, 0], rec["t_s"], info["episode_metrics"])


def summary(env, F, x, m):
    x0, x1 = env.unwrapped.section_m
    inside = (x >= x0) & (x <= x1)
    return {"loss_samples": int(np.count_nonzero(inside & (F <= 0.0))), "min_N": float(F[inside].min()),
            "std_N": float(m["std_N"][0]), "mean_N": float(m["mean_N"][0])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default=POLICY)
    ap.add_argument("--seed", type=int, default=1000002)
    ap.add_argument("--speed", type=float, default=350.0)
    ap.add_argument("--json")
    args = ap.parse_args(argv)

    cands = load_candidates([args.policy])
    env_id, kwargs = resolve_env(None, cands, {})
    env = make_env(env_id, kwargs)
    pol = cands[0].controller
    pol.check_evaluation_env(env)
    dt_c = env.unwrapped.control_dt_s
    acts, obs, F, x, t, m = episode(env, args.seed, args.speed, policy=pol)
    base = summary(env, F, x, m)
    _, _, F2, _, _, _ = episode(env, args.seed, args.speed, actions=acts)
    if not np.array_equal(F, F2):
        raise SystemExit("the open-loop replay differs from the policy's episode")
    x0, x1 = env.unwrapped.section_m
    lost = np.flatnonzero((x >= x0) & (x <= x1) & (F <= 0.0))
    if lost.size == 0:
        print(f"no loss sample in episode {args.seed} at {args.speed:g} km/h")
        return 0
    t_ev, x_ev = float(t[lost[0]]), float(x[lost[0]])
    k_ev = int(round(t_ev / dt_c))  # the control step in which it falls
    print(f"policy: {base['loss_samples']} loss sample(s), the first at t = {t_ev:.4f} s, x = {x_ev:.2f} m; "
          f"std {base['std_N']:.2f} N, mean {base['mean_N']:.2f} N")

    pulses = []
    for dur_ms in (2, 4, 8, 16, 32):
        for lead_ms in range(0, 62, 2):
            a = acts.copy()
            k1 = k_ev - lead_ms // 2
            k0 = k1 - dur_ms // 2
            a[max(k0, 0):max(k1, 0)] = 1.0
            _, _, Fp, xp, _, mp = episode(env, args.seed, args.speed, actions=a)
            r = summary(env, Fp, xp, mp)
            r.update(duration_ms=dur_ms, ends_before_ms=lead_ms, starts_before_ms=lead_ms + dur_ms)
            pulses.append(r)
    offsets = []
    for c in (0.02, 0.04, 0.06, 0.08, 0.10, 0.15, 0.20):
        _, _, Fo, xo, _, mo = episode(env, args.seed, args.speed, actions=np.clip(acts + c, -1.0, 1.0))
        r = summary(env, Fo, xo, mo)
        r.update(offset=c, offset_N=c * env.unwrapped.actuator_params.max_force_N)
        offsets.append(r)
    env.close()

    # the same actions without the bumps: when does the observation first differ?
    flat = dict(kwargs)
    flat["surface_irregularity"] = {**{k: v for k, v in TEST_SURFACE.items() if "bump" not in k}, "n_bumps": 0}
    env0 = make_env(env_id, flat)
    _, obs0, F0, _, _, _ = episode(env0, args.seed, args.speed, actions=acts)
    names = list(env0.unwrapped.observation_names)
    env0.close()
    diff = np.abs(obs.astype(float) - obs0.astype(float))
    k_first = int(np.flatnonzero(diff.max(axis=1) > 0)[0])
    seen = []
    for k in range(k_first, k_ev + 1):
        big = {n: float(diff[k, j]) for j, n in enumerate(names) if diff[k, j] > 0}
        top = sorted(big.items(), key=lambda kv: -kv[1])[:3]
        seen.append({"control_step": k, "before_ms": 1e3 * (t_ev - k * dt_c), "largest": top})

    ok = [p for p in pulses if p["loss_samples"] == 0]
    latest = min(ok, key=lambda p: (p["starts_before_ms"], p["std_N"])) if ok else None  # the latest, then the cheapest
    print(f"pulses removing the loss: {len(ok)} of {len(pulses)}"
          + (f"; the latest start {latest['starts_before_ms']} ms before it ({latest['duration_ms']} ms long: "
             f"std {latest['std_N']:.2f} N, mean {latest['mean_N']:.2f} N)" if latest else ""))
    if ok:
        cheap = min(ok, key=lambda p: p["std_N"])
        print(f"  the cheapest: {cheap['duration_ms']} ms ending {cheap['ends_before_ms']} ms before: std "
              f"{cheap['std_N']:.2f} N (+{cheap['std_N'] - base['std_N']:.2f}), mean {cheap['mean_N']:.2f} N")
    need = [o for o in offsets if o["loss_samples"] == 0]
    print("constant offsets: " + ", ".join(f"+{o['offset_N']:.0f} N -> mean {o['mean_N']:.1f} N, "
                                            f"{o['loss_samples']} lost" for o in offsets))
    if need:
        print(f"  the smallest that removes it: +{need[0]['offset_N']:.0f} N (mean {need[0]['mean_N']:.1f} N)")
    print(f"without the bumps the observation is the same up to control step {k_first - 1}; it differs from "
          f"{1e3 * (t_ev - k_first * dt_c):.0f} ms before the loss:")
    for s in seen:
        print(f"  {s['before_ms']:4.0f} ms before: " + ", ".join(f"{n} {v:.3g}" for n, v in s["largest"]))
    out = {"policy": args.policy, "seed": args.seed, "speed_kmh": args.speed, "t_loss_s": t_ev, "x_loss_m": x_ev,
           "policy_episode": base, "pulses": pulses, "offsets": offsets, "observation_differs": seen,
           "observation_scale_note": "differences in the observation's scaled units (F_t: per 100 N)"}
    if args.json:
        atomic_write_text(args.json, json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The vector environment's two ends of a step, A against B, interleaved step by step: the fused
step (pcenv.envs.fused_step: actuator, kernel and end of step in one compiled call per chunk of
copies, on the threads) against the numpy end of step (actuator and kernel compiled, the rest after
the kernel's call on the calling thread), on the same episodes and actions.

Usage: .venv/bin/python scripts/fused_step_ab.py [N] [THREADS] [--training]
  --training: the shipped PPO recipe's environment (speeds 250-400 km/h, uplift and three tension
  levels, running-surface bumps and profiles, head actuator, 20 Hz reward low-pass); otherwise the
  default Pantograph-v0. Prints the median time per vector step of each (600 steps of random
  actions, seed 0; the order of the two rotated every step) and the fused step's rate over numpy's.
"""
import sys
import time

import gymnasium as gym
import numpy as np

import pcenv  # noqa: F401

args = [a for a in sys.argv[1:] if not a.startswith("--")]
N = int(args[0]) if args else 16
threads = int(args[1]) if len(args) > 1 else 1
kw = {}
if "--training" in sys.argv:
    kw = dict(speed_kmh=[250.0, 400.0], uplift_scale=[0.9, 1.1], tension_scale=[0.95, 1.05], tension_scale_levels=3,
              surface_irregularity=dict(profile_rms_m=[0.0, 0.002], n_bumps=[0, 2], bump_height_m=[0.002, 0.008],
                                        bump_length_m=[0.5, 2.0]),
              actuator=dict(location="head"), reward_cutoff_hz=20)
envs = {}
for name in ("fused", "numpy"):
    v = gym.make_vec("pcenv/Pantograph-v0", num_envs=N, vectorization_mode="vector_entry_point", threads=threads, **kw)
    v.reset(seed=0)
    if name == "numpy":
        v.unwrapped._fusable = False
    envs[name] = v
rng = np.random.default_rng(0)
times = {k: [] for k in envs}
for i in range(600):
    a = rng.uniform(-1, 1, size=(N, 1)).astype(np.float32)
    order = list(envs.items())
    for k, v in order[i % 2:] + order[:i % 2]:
        t = time.perf_counter_ns()
        v.step(a)
        times[k].append(time.perf_counter_ns() - t)
med = {k: float(np.median(x)) / 1e3 for k, x in times.items()}
label = "training recipe" if kw else "default"
print(f"Pantograph-v0 ({label}), N={N}, threads={threads}: median us per vector step "
      f"fused {med['fused']:.0f}, numpy {med['numpy']:.0f}; fused / numpy rate {med['numpy'] / med['fused']:.3f}")

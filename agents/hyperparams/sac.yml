# SAC hyperparameters for the pcenv environments (rl-baselines3-zoo layout: one entry per Gymnasium id).
# Keys: the run keys of agents/config.py (n_timesteps, policy, policy_kwargs, n_envs, normalize,
# env_kwargs, eval_env_kwargs, eval_freq, n_eval_episodes, save_freq, torch_threads, ...) and the
# arguments of stable_baselines3.SAC (checked against its signature). Override any of them with
# `pcenv train --algo sac --env ID --set key=value` (dotted keys reach into mappings). docs/agents.md.
#
# Why these values:
# - control step 2 ms; an episode of Pantograph-v0 is ~1,900 control steps at 350 km/h (1,350 at
#   400 km/h, 2,150 at 250 km/h). The actuator acts within ~10 steps (5 ms delay + 5 ms lag) and the
#   contact force answers over one or two pantograph periods (0.1-0.2 s); gamma 0.99 (horizon
#   ~100 steps = 0.2 s, ~20 m at 350 km/h) covers that and a good part of a 50 m span without the
#   variance of a span-long horizon.
# - train_freq 8 / gradient_steps 4: half an update per environment step instead of SB3's 1:1. The
#   2-ms samples of one episode are strongly correlated, and on 2 CPU cores the learner costs more
#   than the simulator; this roughly doubles throughput (docs/agents.md has the measured figures).
# - n_envs 1 and torch_threads 1 (the default of agents/config.py): the learner is ~80 % of the time and
#   single-threaded is fastest on 2 cores (2 torch threads made it 15 times slower: OpenMP threads spin
#   against the simulator); a second environment process only parallelises the other ~20 %.
# - net_arch [256, 256], relu: SB3/zoo's default size for continuous control with 16-30 inputs.
# - learning_starts 10,000: ~5 episodes of uniform random actions fill the buffer and settle the
#   observation statistics first. buffer_size 300,000: the whole run (~60 MB of float32 transitions).
# - normalize obs only: the observations are already scaled to order one by the environment, but a few
#   entries (speed, span phase, frame displacement) have small or offset spreads. SB3 keeps raw
#   observations in the replay buffer and normalises at sampling time, so no stale statistics.
#   Rewards are not normalised (the replay buffer would store stale scales; SAC tunes its entropy
#   coefficient to the reward scale, ~-2 per step for the passive Pantograph-v0).
# - env_kwargs are the training conditions: speeds 250-400 km/h, uplift +/-10 %, contact-wire tension
#   +/-5 % on 3 levels (each level builds a catenary and its modal basis: 15-50 s the first time, then
#   from the disk cache), random running-surface irregularity, sensor noise at the defaults.
# - eval: 2 held-out episodes (fixed seeds) at the nominal speed, nominal uplift and tension, every
#   20,000 steps, deterministic actions; the best mean return is kept as best_model.zip.

pcenv/Pantograph-v0:
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: relu
  n_envs: 1
  normalize: {obs: true, reward: false}
  env_kwargs: &pantograph_train
    speed_kmh: [250.0, 400.0]
    uplift_scale: [0.9, 1.1]
    tension_scale: [0.95, 1.05]
    tension_scale_levels: 3
    surface_irregularity: &surface
      profile_rms_m: [0.0, 0.002]
      n_bumps: [0, 2]
      bump_height_m: [0.002, 0.008]
      bump_length_m: [0.5, 2.0]
  eval_env_kwargs: &pantograph_eval {speed_kmh: 350.0, uplift_scale: 1.0, tension_scale: 1.0}
  eval_freq: 20000
  n_eval_episodes: 2
  save_freq: 50000
  learning_rate: 3.0e-4
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 8
  gradient_steps: 4
  ent_coef: auto

pcenv/DoublePantograph-v0:
  # two actions (leading, trailing); episodes ~1,440 steps at 350 km/h
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: relu
  n_envs: 1
  normalize: {obs: true, reward: false}
  env_kwargs: *pantograph_train
  eval_env_kwargs: *pantograph_eval
  eval_freq: 20000
  n_eval_episodes: 2
  save_freq: 50000
  learning_rate: 3.0e-4
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 8
  gradient_steps: 4
  ent_coef: auto

pcenv/PantographLite-v0:
  # en50318 line: its contact-wire wave speed is ~437 km/h, so speeds stay at 200-320 km/h (a wave-speed
  # ratio up to 0.73); 2,376 steps per episode at 250 km/h.
  n_timesteps: 200000
  policy: MlpPolicy
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: relu
  n_envs: 1
  normalize: {obs: true, reward: false}
  env_kwargs: &lite_train
    speed_kmh: [200.0, 320.0]
    uplift_scale: [0.9, 1.1]
    tension_scale: [0.95, 1.05]
    tension_scale_levels: 3
    surface_irregularity: *surface
  eval_env_kwargs: &lite_eval {speed_kmh: 250.0, uplift_scale: 1.0, tension_scale: 1.0}
  eval_freq: 20000
  n_eval_episodes: 2
  save_freq: 50000
  learning_rate: 3.0e-4
  buffer_size: 200000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 8
  gradient_steps: 4
  ent_coef: auto

# PPO hyperparameters for the pcenv environments (rl-baselines3-zoo layout: one entry per Gymnasium id).
# Keys: the run keys of agents/config.py (n_timesteps, policy, policy_kwargs, n_envs, normalize,
# env_kwargs, eval_env_kwargs, eval_freq, n_eval_episodes, save_freq, torch_threads, ...) and the
# arguments of stable_baselines3.PPO (checked against its signature). Override any of them with
# `pcenv train --algo ppo --env ID --set key=value`. docs/agents.md.
#
# Why these values:
# - gamma 0.99 (horizon ~100 control steps of 2 ms = 0.2 s, one or two pantograph periods; see
#   sac.yml), gae_lambda 0.95, clip_range 0.2, n_epochs 10: the PPO defaults of SB3 and the zoo.
# - n_envs 16 on pcenv's native vector environment (vec_env: native: the 16 copies stepped in one
#   compiled call), n_steps 256: a rollout of 4,096 steps (~2 episodes' worth, ~1,900 steps each at
#   350 km/h) as with one environment and n_steps 4096; batch_size 256 -> 16 minibatches per epoch.
#   The simulator was most of PPO's cost (learner ~10 % on one environment); 16 native copies collect
#   6.2 times faster (docs/benchmarks.md, "Batched environments"). --set vec_env=dummy --set n_envs=1
#   --set n_steps=4096 gives the one-environment set-up of before.
# - torch_threads 1 (the default of agents/config.py): 2 threads made the learner 15-30 times slower
#   on 2 busy cores (OpenMP threads spin against the simulator).
# - policy: separate pi/vf networks [128, 128] with tanh (PPO's usual choice), log_std_init -1
#   (initial std 0.37 of the [-1, 1] action range: exploration without saturating the actuator).
# - normalize obs and reward: PPO's advantage and value targets profit from a unit reward scale
#   (the passive Pantograph-v0 earns ~-2 per step, varying with the speed draw).
# - env_kwargs: the training conditions, as in sac.yml; evaluation likewise.

pcenv/Pantograph-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  policy_kwargs:
    net_arch: {pi: [128, 128], vf: [128, 128]}
    activation_fn: tanh
    log_std_init: -1.0
  n_envs: 16
  vec_env: native
  normalize: {obs: true, reward: true, gamma: 0.99, clip_obs: 10.0}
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
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5

pcenv/DoublePantograph-v0:
  # two actions (leading, trailing); episodes ~1,440 steps at 350 km/h
  n_timesteps: 1000000
  policy: MlpPolicy
  policy_kwargs:
    net_arch: {pi: [128, 128], vf: [128, 128]}
    activation_fn: tanh
    log_std_init: -1.0
  n_envs: 16
  vec_env: native
  normalize: {obs: true, reward: true, gamma: 0.99, clip_obs: 10.0}
  env_kwargs: *pantograph_train
  eval_env_kwargs: *pantograph_eval
  eval_freq: 20000
  n_eval_episodes: 2
  save_freq: 50000
  learning_rate: 3.0e-4
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5

pcenv/PantographLite-v0:
  # en50318 line (wave speed ~437 km/h): speeds 200-320 km/h, as in sac.yml; 2,376 steps at 250 km/h
  n_timesteps: 1000000
  policy: MlpPolicy
  policy_kwargs:
    net_arch: {pi: [128, 128], vf: [128, 128]}
    activation_fn: tanh
    log_std_init: -1.0
  n_envs: 16
  vec_env: native
  normalize: {obs: true, reward: true, gamma: 0.99, clip_obs: 10.0}
  env_kwargs:
    speed_kmh: [200.0, 320.0]
    uplift_scale: [0.9, 1.1]
    tension_scale: [0.95, 1.05]
    tension_scale_levels: 3
    surface_irregularity: *surface
  eval_env_kwargs: {speed_kmh: 250.0, uplift_scale: 1.0, tension_scale: 1.0}
  eval_freq: 20000
  n_eval_episodes: 2
  save_freq: 50000
  learning_rate: 3.0e-4
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5

# TD3 hyperparameters for the pcenv environments (rl-baselines3-zoo layout: one entry per Gymnasium id).
# Keys: the run keys of agents/config.py and the arguments of stable_baselines3.TD3 (checked against
# its signature); override with `pcenv train --algo td3 --env ID --set key=value`. docs/agents.md.
#
# The run settings (gamma, train_freq/gradient_steps, net_arch, buffer, normalisation, env_kwargs,
# evaluation) follow sac.yml for the same reasons (see its comments). TD3's own:
# - action_noise {type: normal, sigma: 0.1}: Gaussian exploration, std 0.1 of the unit action
#   (15 N of the 150 N actuator), the TD3 paper's and zoo's value;
# - policy_delay 2, target_policy_noise 0.2, target_noise_clip 0.5: the TD3 defaults;
# - learning_rate 1e-3 (TD3 paper, zoo).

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
  learning_rate: 1.0e-3
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 8
  gradient_steps: 4
  action_noise: {type: normal, sigma: 0.1}
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5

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
  learning_rate: 1.0e-3
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 8
  gradient_steps: 4
  action_noise: {type: normal, sigma: 0.1}
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5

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
  learning_rate: 1.0e-3
  buffer_size: 200000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 8
  gradient_steps: 4
  action_noise: {type: normal, sigma: 0.1}
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5

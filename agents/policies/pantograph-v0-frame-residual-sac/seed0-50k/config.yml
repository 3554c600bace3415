algo: sac
env_id: pcenv/Pantograph-v0
seed: 0
hyperparams_file: /work/main/agents/hyperparams/sac.yml
hyperparams:
  n_timesteps: 50000
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
    - 256
    - 256
    activation_fn: relu
    features_extractor_class: phase_harmonics
    features_extractor_kwargs:
      phase_pairs:
      - - 8
        - 9
      harmonics: 12
  n_envs: 1
  vec_env: auto
  start_method: forkserver
  normalize:
    obs: true
    reward: false
    gamma: 0.99
    clip_obs: 10.0
    clip_reward: 10.0
    epsilon: 1.0e-08
  env_kwargs:
    speed_kmh:
    - 250.0
    - 400.0
    uplift_scale:
    - 0.9
    - 1.1
    tension_scale:
    - 0.95
    - 1.05
    tension_scale_levels: 3
    surface_irregularity:
      profile_rms_m:
      - 0.0
      - 0.002
      n_bumps:
      - 0
      - 2
      bump_height_m:
      - 0.002
      - 0.008
      bump_length_m:
      - 0.5
      - 2.0
    actuator:
      location: frame
    reward_cutoff_hz: 20
  eval_env_kwargs:
    speed_kmh: 350.0
    uplift_scale: 1.0
    tension_scale: 1.0
  eval_freq: 0
  n_eval_episodes: 2
  save_freq: 25000
  torch_threads: 1
  log_interval: 4
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 4
  ent_coef: auto
  residual:
    controller: skyhook
    scale: 0.5
    params:
      c_Ns_m: 1507.7644376573287
      k_N_m: 16.43100102088857

algo: ppo
env_id: pcenv/Pantograph-v0
seed: 2
hyperparams_file: /work/main/agents/hyperparams/ppo.yml
hyperparams:
  n_timesteps: 1000000
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
      pi:
      - 256
      - 256
      vf:
      - 256
      - 256
    activation_fn: tanh
    log_std_init: -1.0
    features_extractor_class: phase_harmonics
    features_extractor_kwargs:
      phase_pairs:
      - - 8
        - 9
      harmonics: 12
  n_envs: 16
  vec_env: native
  env_threads: 1
  start_method: forkserver
  normalize:
    obs: true
    reward: true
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
      location: head
    reward_cutoff_hz: 20
  eval_env_kwargs:
    speed_kmh: 350.0
    uplift_scale: 1.0
    tension_scale: 1.0
  eval_freq: 0
  n_eval_episodes: 2
  save_freq: 200000
  torch_threads: 1
  log_interval: 1
  learning_rate: lin_3e-4
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  residual:
    controller: repetitive
    scale: 1.0
    params:
      harmonics: 14
      mu: 0.0021114194378278038
      leak: 0.0
      max_hz: 41.90588990517679
      min_gain: 0.05
      kp: 0.07832380010563225
      cutoff_hz: 20.0
      adapt_s: null
      response_hz:
      - 0.5
      - 1.0
      - 1.5
      - 2.0
      - 3.0
      - 4.0
      - 5.0
      - 6.0
      - 7.0
      - 8.0
      - 9.0
      - 10.0
      - 11.0
      - 12.0
      - 13.0
      - 14.0
      - 16.0
      - 18.0
      - 20.0
      - 22.0
      - 25.0
      response_re:
      - - 1.031326868603477
        - 0.8103349889112663
        - 0.8188744065513897
        - 0.5649816084974323
        - 0.27471562122352533
        - 0.12268177690000329
        - 0.46834086639225503
        - 0.7984825451574542
        - 0.6763689756013106
        - 0.5034523345167371
        - 0.3026309984906235
        - 0.20843596387281296
        - -0.004884722133490217
        - 0.22539636757894624
        - 0.0747609031838123
        - -0.10392801468466689
        - -0.30203726275963594
        - -0.42841984018344503
        - -0.34087553257495495
        - -0.3769056025655002
        - -0.31996578314709073
      response_im:
      - - -0.2650997688472069
        - -0.3005852168668806
        - -0.43995988828692845
        - -0.559289743345798
        - -0.3962891478704945
        - -0.15213436482483428
        - 0.11833873349075422
        - -0.20383151024369353
        - -0.5124887454571503
        - -0.6971593812990515
        - -0.6408960763889133
        - -0.6428687492571156
        - -0.6278053019923826
        - -0.412809385901259
        - -0.7300559186646655
        - -0.7495149191030073
        - -0.6247712526558848
        - -0.29821368170144835
        - -0.20866249125298944
        - -0.12434094762678995
        - -0.04266792890497687

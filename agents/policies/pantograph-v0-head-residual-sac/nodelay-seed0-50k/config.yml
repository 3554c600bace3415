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
      location: head
      lag_s: 0.0
      delay_s: 0.0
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
    controller: repetitive
    scale: 0.5
    params:
      harmonics: 10
      mu: 0.005
      leak: 0.0
      max_hz: 20.0
      min_gain: 0.05
      kp: 0.0
      cutoff_hz: 20.0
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
      - - 1.0219499893474149
        - 0.8122758038757293
        - 0.8346667364804616
        - 0.6630961463817158
        - 0.3574703742321917
        - 0.12350508669322276
        - 0.41336994592901155
        - 0.8426342639088225
        - 0.8588544132169714
        - 0.786222357506781
        - 0.6533364444622638
        - 0.5863409103833449
        - 0.3479884192010664
        - 0.47258151589946407
        - 0.6169438148648559
        - 0.4288936212246973
        - 0.29839587587885746
        - 0.028673380906321135
        - 0.05000205849546051
        - -0.0015740786584821872
        - 0.012162604076587868
      response_im:
      - - -0.24442024371489773
        - -0.2648122836352919
        - -0.39123859144935613
        - -0.45127518528384203
        - -0.32817527464978313
        - -0.12218151095289606
        - 0.2631121040296023
        - 0.08920258202232834
        - -0.2011235152716612
        - -0.4265318089728541
        - -0.4286540120002581
        - -0.46438453122630513
        - -0.4634026099111138
        - -0.1862473038408508
        - -0.5488706389874081
        - -0.6604596928077751
        - -0.7465869774560409
        - -0.5851984910666266
        - -0.48232467298595283
        - -0.445456986386108
        - -0.4166097225250676

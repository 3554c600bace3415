# RLlib PPO (new API stack) on the pcenv environments: `pcenv train --algo rllib-ppo --env ID`
# (agents/rllib.py; needs `pip install "ray[rllib]"`, which pins Gymnasium 1.2.2: a second
# environment, as scripts/test_oldest_gymnasium.sh makes).
# Keys per env id: n_timesteps (environment steps, whole training iterations), env_kwargs (the
# environment's arguments, as env_config), training (PPOConfig.training keywords), env_runners
# (PPOConfig.env_runners keywords). A key outside these, or an argument RLlib does not know, is
# refused naming it. Untuned defaults: a starting point for RLlib users, not a shipped recipe.
pcenv/PantographLite-v0:
  n_timesteps: 100000
  env_kwargs: {}
  training: {train_batch_size_per_learner: 4000, minibatch_size: 500, num_epochs: 10, lr: 0.0003, gamma: 0.99}
  env_runners: {num_env_runners: 0}
pcenv/Pantograph-v0:
  n_timesteps: 1000000
  env_kwargs: {actuator: {location: head}, reward_cutoff_hz: 20}
  training: {train_batch_size_per_learner: 4000, minibatch_size: 500, num_epochs: 10, lr: 0.0003, gamma: 0.99}
  env_runners: {num_env_runners: 1}
pcenv/DoublePantograph-v0:
  n_timesteps: 1000000
  env_kwargs: {actuator: {location: head}, reward_cutoff_hz: 20}
  training: {train_batch_size_per_learner: 4000, minibatch_size: 500, num_epochs: 10, lr: 0.0003, gamma: 0.99}
  env_runners: {num_env_runners: 1}

# rl-baselines3-zoo layout: one file per algorithm, keyed by env id. Usable unchanged as
#   python -m rl_zoo3.train --algo ALGO --env InlineMooring-v0 --gym-packages mooring_gym -conf FILE
# and read by `python -m baselines.train --algo ALGO` (the same keys, nothing evaluated as code):
#   n_envs        vessels (baselines.train: in the batched env; rl-zoo: single envs in a DummyVecEnv)
#   n_timesteps   training budget (env steps, all vessels together)
#   normalize     VecNormalize options
#   env_kwargs    InlineMooring-v0 options as plain data; `start` is a StartDistribution mapping
#                 (heading in rad: 0.0872664626 = 5 deg). The training start is the curriculum
#                 start from the berth, anywhere on the 618 m route; evaluation always starts at
#                 the first way-point.
#   policy_kwargs the policy options (net_arch as a list, or a mapping with pi / qf / vf)
# Other keys go to the algorithm constructor as they are.
InlineMooring-v0:
  n_envs: 32
  n_timesteps: 10000000
  policy: MlpPolicy
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  normalize: {norm_obs: true, norm_reward: true}
  env_kwargs:
    start: {along_track: 700.0, cross_track: 2.0, heading: 0.08726646259971647, from_berth: true}
  policy_kwargs:
    log_std_init: -1.0
    net_arch: [64, 64]

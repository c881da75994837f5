# Hyperparameters of `python -m baselines.train`, keyed by env id and algorithm (rl-baselines3-zoo
# style). Keys other than the ones below are passed to the algorithm's constructor as they are.
#   n_envs          vessels in the batched env (InlineMooringSB3VecEnv)
#   n_timesteps     default training budget (env steps, all vessels together)
#   policy          stable-baselines3 policy name
#   normalize       VecNormalize options (null: no normalisation)
#   env_kwargs      InlineMooring-v0 options; `start` is a StartDistribution given as a mapping
#                   (angles in `heading_deg`), `reward_weights` a mapping of RewardWeights overrides
#   policy_kwargs   the policy's options (net_arch as a list or a dict with pi / qf / vf)
#
# The off-policy agents take 4 gradient steps per batch of 32 transitions: on one core the updates,
# not the env, bound their throughput (SAC: about 450 env steps/s on one core here).
#
# The training start is the curriculum option StartDistribution(from_berth=True): anywhere on the
# 618 m route, uniformly, so that the berth is seen from the first update on. Evaluation (the
# EvalCallback and `python -m baselines.evaluate`) always starts at the first way-point.
InlineMooring-v0:
  ppo:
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
      start: {along_track: 700.0, cross_track: 2.0, heading_deg: 5.0, from_berth: true}
    policy_kwargs:
      log_std_init: -1.0
      net_arch: [64, 64]
  sac:
    n_envs: 32
    n_timesteps: 1200000
    policy: MlpPolicy
    buffer_size: 1000000
    batch_size: 256
    learning_starts: 10000
    train_freq: 1
    gradient_steps: 4
    gamma: 0.99
    tau: 0.005
    learning_rate: 3.0e-4
    normalize: {norm_obs: true, norm_reward: false}
    env_kwargs:
      start: {along_track: 700.0, cross_track: 2.0, heading_deg: 5.0, from_berth: true}
    policy_kwargs:
      net_arch: [256, 256]
  td3:
    n_envs: 32
    n_timesteps: 1200000
    policy: MlpPolicy
    buffer_size: 1000000
    batch_size: 256
    learning_starts: 10000
    train_freq: 1
    gradient_steps: 4
    gamma: 0.99
    learning_rate: 1.0e-3
    action_noise: {type: normal, sigma: 0.1}
    normalize: {norm_obs: true, norm_reward: false}
    env_kwargs:
      start: {along_track: 700.0, cross_track: 2.0, heading_deg: 5.0, from_berth: true}
    policy_kwargs:
      net_arch: [256, 256]
  tqc:
    n_envs: 32
    n_timesteps: 1200000
    policy: MlpPolicy
    buffer_size: 1000000
    batch_size: 256
    learning_starts: 10000
    train_freq: 1
    gradient_steps: 4
    gamma: 0.99
    tau: 0.005
    learning_rate: 3.0e-4
    top_quantiles_to_drop_per_net: 2
    normalize: {norm_obs: true, norm_reward: false}
    env_kwargs:
      start: {along_track: 700.0, cross_track: 2.0, heading_deg: 5.0, from_berth: true}
    policy_kwargs:
      net_arch: [256, 256]
      n_critics: 2

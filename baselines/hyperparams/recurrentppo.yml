# rl-baselines3-zoo layout: one file per algorithm, keyed by env id. Usable unchanged as
#   python -m rl_zoo3.train --algo ppo_lstm --env InlineMooring-v0 --gym-packages mooring_gym -conf FILE
# (the zoo's name of sb3-contrib's RecurrentPPO) and read by
#   python -m baselines.train --algo recurrentppo
# with the keys of ppo.yml (see its header). The LSTM carries what one observation does not: the
# realistic world's thrust lag and dead time, the sensors' noise and delay, the unmeasured
# current. The same PPO settings as ppo.yml but for the recurrent policy's: n_steps 128 (the
# sequences it back-propagates through), batch_size 512 (whole sequences per minibatch), an LSTM
# of 64 units for actor and critic (enable_critic_lstm, sb3-contrib's default) behind the
# [64, 64] MLP's first layer.
InlineMooring-v0:
  n_envs: 32
  n_timesteps: 10000000
  policy: MlpLstmPolicy
  n_steps: 128
  batch_size: 512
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
    net_arch: [64]
    lstm_hidden_size: 64
    n_lstm_layers: 1

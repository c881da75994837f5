# The robustness study: every controller under each effect of the realistic world, alone and
# all together, with the paper's and the realistic thrusters (3 scenarios x 30 episodes each):
#   python -m baselines.sweep examples/sweeps/robustness.yaml --out runs/robustness --workers 2
# Controllers: the NMPC with the truth as in the paper (measured state, known disturbance); the
# NMPC with the EKF (estimated state, current and lumped force; anemometer on) predicting with
# the paper's model or with the plant's; the realistic preset (the reference controller of the
# realistic world, docs/nmpc.md); the PD tracker and the shipped PPO agent (both act on the
# sensor-reported observation).
policies:
  nmpc: nmpc
  pd: pd
  ppo: ppo:examples/models/ppo_heavy.zip
nmpc:
  - {}
  - {estimator: ekf}
  - {estimator: ekf, prediction_model: plant}
  - {preset: realistic}
actuators: [paper, realistic]
effects:
  paper: {}
  realistic: {plant: realistic}
  gusts: {gusts: standard}
  rtk: {sensors: rtk}
  dgps: {sensors: dgps}
  thrusters:
    plant: {thrust_time_constant: 2.0, dead_time_steps: 1, bow_half_speed: 1.25}
  all-rtk: {plant: realistic, gusts: standard, sensors: rtk}
  all-dgps: {plant: realistic, gusts: standard, sensors: dgps}
scenarios: [none, mild, heavy]
episodes: 30
seed: 0
start: paper

# The targets of the estimator issue, a first cut of the robustness study (the same cells as
# examples/sweeps/robustness.yaml has for them): the NMPC with the EKF, predicting with the
# paper's model or the plant's, the paper's thrusters, on the paper world and on every effect
# together with RTK sensors:
#   python -m baselines.sweep examples/sweeps/robustness-targets.yaml --out runs/robustness-targets --workers 2
policies:
  nmpc: nmpc
nmpc:
  - {estimator: ekf}
  - {estimator: ekf, prediction_model: plant}
actuators: [paper]
effects:
  paper: {}
  all-rtk: {plant: realistic, gusts: standard, sensors: rtk}
scenarios: [none, mild, heavy]
episodes: 30
seed: 0
start: paper

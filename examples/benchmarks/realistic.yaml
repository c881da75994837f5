# The learning benchmark on the realistic plant with gusts and RTK sensors (the paper's
# thrusters): PPO over 5 training seeds beside the offset-free NMPC (EKF, the plant's model),
# the NMPC with the truth and the PD tracker, on the protocol's episodes.
#   python -m baselines.train --algo ppo --scenario heavy --seeds 0 1 2 3 4 \
#       --total-timesteps 8000000 --workers 2 --backend local --no-progress --out runs/ppo-realistic \
#       --plant realistic --gusts standard --sensors rtk \
#       --set 'env_kwargs={start: {along_track: 700.0, cross_track: 2.0, heading: 0.08726646259971647, from_berth: true}}'
#   the distilled NMPC's runs: results/distilled-fourth/README.md (its recipe, seeds 1000-5000, and
#   the ensemble of the five)
#   python -m baselines.benchmark examples/benchmarks/realistic.yaml --out runs/benchmark-realistic --workers 2
agents:
  ppo: runs/ppo-realistic
  distilled:  # the NMPC distilled on the paper plant, five seeds of one recipe
    - results/distilled-fourth
    - results/distilled-fourth/seed_2000
    - results/distilled-fourth/seed_3000
    - results/distilled-fourth/seed_4000
    - results/distilled-fourth/seed_5000
controllers:
  nmpc_ekf_plant: {policy: nmpc, nmpc: {estimator: ekf, prediction_model: plant}}
  nmpc_truth: nmpc
  pd: pd
  distilled_realistic: distilled:results/distilled-realistic/policy.npz  # ... and on this plant
baseline: nmpc_ekf_plant
world: {actuators: paper, plant: realistic, gusts: standard, sensors: rtk}
scenarios: [none, mild, heavy]
episodes: 30
seed: 0
model: final

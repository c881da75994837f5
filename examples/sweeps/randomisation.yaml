# The paper protocol with the vessel drawn per episode (loading between ballast and loaded,
# factors on the added masses, damping, resistance, cross-flow drag and wind areas), on the
# paper plant and the realistic one, with the paper's thrusters; the NMPC keeps the nominal
# loaded vessel and predicts with the paper's model or the plant's hull terms:
#   python -m baselines.sweep examples/sweeps/randomisation.yaml --out runs/sweep-randomisation --workers 2
policies: [nmpc]
actuators: [paper]
plants: [paper, realistic]
randomisation: [standard]
nmpc:
  - {}
  - {prediction_model: plant}
scenarios: [none, mild, heavy]
episodes: 30
seed: 0
start: paper

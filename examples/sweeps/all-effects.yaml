# The paper protocol on every effect together: the realistic plant, standard gusts and RTK or
# DGPS sensors, with the paper's and the realistic thrusters; the NMPC predicts with the
# paper's model (model mismatch):
#   python -m baselines.sweep examples/sweeps/all-effects.yaml --out runs/sweep-all-effects --workers 2
policies: [nmpc]
actuators: [paper, realistic]
plants: [realistic]
gusts: [standard]
sensors: [rtk, dgps]
scenarios: [none, mild, heavy]
episodes: 30
seed: 0
start: paper

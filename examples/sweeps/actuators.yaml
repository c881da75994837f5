# The NMPC and the PD tracker with the paper's and realistic thrusters, in calm water and in the
# heavy scenario, 5 episodes each from the protocol start:
#   python -m baselines.sweep examples/sweeps/actuators.yaml --out runs/sweep-actuators --workers 2
policies: [nmpc, pd]
actuators: [paper, realistic]
scenarios: [none, heavy]
episodes: 5
seed: 0
start: paper

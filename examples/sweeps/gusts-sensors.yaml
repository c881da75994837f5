# The paper protocol (the NMPC with the paper's model, 3 scenarios x 30 episodes from the
# protocol start) with the gusts and the sensors alone and together, on the paper plant, with the
# paper's and the realistic thrusters. The NMPC reads the reported state (measurement()) and the
# wind and current acting at each step:
#   python -m baselines.sweep examples/sweeps/gusts-sensors.yaml --out runs/sweep-gusts-sensors --workers 2
policies: [nmpc]
actuators: [paper, realistic]
gusts: [none, standard]
sensors: [ideal, rtk, dgps]
scenarios: [none, mild, heavy]
episodes: 30
seed: 0
start: paper

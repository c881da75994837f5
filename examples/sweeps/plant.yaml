# The paper protocol (the NMPC, 3 scenarios x 30 episodes from the protocol start) on each plant
# effect group alone and all together, with the paper's and the realistic thrusters, the NMPC
# predicting with the paper's model (model mismatch) or with the plant's hull terms:
#   python -m baselines.sweep examples/sweeps/plant.yaml --out runs/sweep-plant --workers 2
policies: [nmpc]
actuators: [paper, realistic]
plants:
  paper: paper
  # Holtrop-Mennen resistance, Hoerner cross-flow drag, speed-scaled lift, 4 m of water with
  # Lackenby's shallow-water resistance, the Coriolis and centripetal terms.
  hydrodynamics:
    surge_resistance: holtrop_mennen
    cross_flow_drag: true
    speed_scaled_lift: true
    water_depth: 4.0
    shallow_water_resistance: true
    coriolis: true
  # 2 s thrust lag, one control step of dead time, bow thruster halving at 1.25 m/s.
  thrusters:
    thrust_time_constant: 2.0
    dead_time_steps: 1
    bow_half_speed: 1.25
  realistic: realistic
nmpc:
  - {}
  - {prediction_model: plant}
scenarios: [none, mild, heavy]
episodes: 30
seed: 0
start: paper

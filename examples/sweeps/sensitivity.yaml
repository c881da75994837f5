# Which assumptions matter: the NMPC with the EKF and the plant's model on every effect together
# (the realistic plant, standard gusts, RTK sensors, the paper's thrusters), with each assumed [A]
# number of that world at the low and the high end of its plausible range, one at a time, and the
# two model choices of the realistic plant switched off (docs/plant.md, "Which assumptions
# matter"). Mild and heavy scenarios, 4 episodes each, the same seeds in every cell:
#   python -m baselines.sweep examples/sweeps/sensitivity.yaml --out runs/sensitivity --workers 2
#   python -m studies.sensitivity_table runs/sensitivity --out results/sensitivity
# (the actuators' [A] numbers, the randomisation widths and DGPS's correlation time do not act in
# this world: the paper's thrusters have no power model, the plant no randomisation, RTK no
# correlated error.)
policies:
  nmpc: nmpc
nmpc:
- estimator: ekf
  prediction_model: plant
actuators:
- paper
effects:
  baseline:
    plant: realistic
    gusts: standard
    sensors: rtk
  thrust_lag-low:
    plant:
      name: thrust_lag-low
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 1.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  thrust_lag-high:
    plant:
      name: thrust_lag-high
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 4.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  dead_time-low:
    plant:
      name: dead_time-low
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 0
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  dead_time-high:
    plant:
      name: dead_time-high
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 2
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  bow_half_speed-low:
    plant:
      name: bow_half_speed-low
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.0
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  bow_half_speed-high:
    plant:
      name: bow_half_speed-high
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.5
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  water_depth-low:
    plant:
      name: water_depth-low
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 3.5
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  water_depth-high:
    plant:
      name: water_depth-high
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 5.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  midship_coefficient-low:
    plant:
      name: midship_coefficient-low
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.97
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  midship_coefficient-high:
    plant:
      name: midship_coefficient-high
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 1.0
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  waterplane_coefficient-low:
    plant:
      name: waterplane_coefficient-low
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.85
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  waterplane_coefficient-high:
    plant:
      name: waterplane_coefficient-high
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.95
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  lcb-low:
    plant:
      name: lcb-low
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: -2.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  lcb-high:
    plant:
      name: lcb-high
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 2.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  current_speed_ratio-low:
    plant: realistic
    gusts:
      name: current_speed_ratio-low
      turbulence_intensity: 0.145
      length_scale: 1800.0
      components: 64
      lowest_frequency: 0.0005
      highest_frequency: 0.5
      direction_ratio: 0.8
      direction_time_constant: null
      current_speed_ratio: 0.05
      current_direction_sigma: 5.0
      current_time_constant: 300.0
    sensors: rtk
  current_speed_ratio-high:
    plant: realistic
    gusts:
      name: current_speed_ratio-high
      turbulence_intensity: 0.145
      length_scale: 1800.0
      components: 64
      lowest_frequency: 0.0005
      highest_frequency: 0.5
      direction_ratio: 0.8
      direction_time_constant: null
      current_speed_ratio: 0.2
      current_direction_sigma: 5.0
      current_time_constant: 300.0
    sensors: rtk
  current_direction_sigma-low:
    plant: realistic
    gusts:
      name: current_direction_sigma-low
      turbulence_intensity: 0.145
      length_scale: 1800.0
      components: 64
      lowest_frequency: 0.0005
      highest_frequency: 0.5
      direction_ratio: 0.8
      direction_time_constant: null
      current_speed_ratio: 0.1
      current_direction_sigma: 2.5
      current_time_constant: 300.0
    sensors: rtk
  current_direction_sigma-high:
    plant: realistic
    gusts:
      name: current_direction_sigma-high
      turbulence_intensity: 0.145
      length_scale: 1800.0
      components: 64
      lowest_frequency: 0.0005
      highest_frequency: 0.5
      direction_ratio: 0.8
      direction_time_constant: null
      current_speed_ratio: 0.1
      current_direction_sigma: 10.0
      current_time_constant: 300.0
    sensors: rtk
  current_time_constant-low:
    plant: realistic
    gusts:
      name: current_time_constant-low
      turbulence_intensity: 0.145
      length_scale: 1800.0
      components: 64
      lowest_frequency: 0.0005
      highest_frequency: 0.5
      direction_ratio: 0.8
      direction_time_constant: null
      current_speed_ratio: 0.1
      current_direction_sigma: 5.0
      current_time_constant: 150.0
    sensors: rtk
  current_time_constant-high:
    plant: realistic
    gusts:
      name: current_time_constant-high
      turbulence_intensity: 0.145
      length_scale: 1800.0
      components: 64
      lowest_frequency: 0.0005
      highest_frequency: 0.5
      direction_ratio: 0.8
      direction_time_constant: null
      current_speed_ratio: 0.1
      current_direction_sigma: 5.0
      current_time_constant: 600.0
    sensors: rtk
  speed_sigma-low:
    plant: realistic
    gusts: standard
    sensors:
      name: speed_sigma-low
      position_sigma: 0.02
      position_time_constant: 0.0
      heading_sigma: 0.1
      speed_sigma: 0.01
      yaw_rate_sigma: 0.05
      delay_steps: 0
  speed_sigma-high:
    plant: realistic
    gusts: standard
    sensors:
      name: speed_sigma-high
      position_sigma: 0.02
      position_time_constant: 0.0
      heading_sigma: 0.1
      speed_sigma: 0.05
      yaw_rate_sigma: 0.05
      delay_steps: 0
  yaw_rate_sigma-low:
    plant: realistic
    gusts: standard
    sensors:
      name: yaw_rate_sigma-low
      position_sigma: 0.02
      position_time_constant: 0.0
      heading_sigma: 0.1
      speed_sigma: 0.02
      yaw_rate_sigma: 0.02
      delay_steps: 0
  yaw_rate_sigma-high:
    plant: realistic
    gusts: standard
    sensors:
      name: yaw_rate_sigma-high
      position_sigma: 0.02
      position_time_constant: 0.0
      heading_sigma: 0.1
      speed_sigma: 0.02
      yaw_rate_sigma: 0.1
      delay_steps: 0
  coriolis-off:
    plant:
      name: coriolis-off
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: true
      coriolis: false
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
  shallow_resistance-off:
    plant:
      name: shallow_resistance-off
      surge_resistance: holtrop_mennen
      cross_flow_drag: true
      speed_scaled_lift: true
      water_depth: 4.0
      shallow_water_resistance: false
      coriolis: true
      thrust_time_constant: 2.0
      dead_time_steps: 1
      bow_half_speed: 1.25
      hull_form:
        midship_coefficient: 0.99
        waterplane_coefficient: 0.9
        lcb: 0.0
        stern_shape: 0.0
        rho_water: 1000.0
        kinematic_viscosity: 1.1386e-06
    gusts: standard
    sensors: rtk
scenarios:
- mild
- heavy
episodes: 4
seed: 0
start: paper

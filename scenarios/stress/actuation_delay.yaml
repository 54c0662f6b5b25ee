name: actuation_delay
description: Delay (s) from the filter's output to the actuators, ground-truth perception.
perturbation: actuation.delay
levels: [0.0, 0.02, 0.05, 0.1]
fixed: {}
plant: kinematic
bases:
  diff_drive_4x4: [../unicycle_crossing.yaml, ../unicycle_overtaking.yaml, ../unicycle_reversing.yaml]
  ackermann_1_10: [../bicycle_overtaking.yaml, ../bicycle_multi_car.yaml, ../bicycle_reversing.yaml]
  point_mass: [../point_mass_overtaking.yaml, ../point_mass_turning.yaml, ../point_mass_braking.yaml]
runs: 100
policies: [fixed, uncertainty]
jitter: {initial.y: {normal: [0.0, 0.05]}}
seed: 0

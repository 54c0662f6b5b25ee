name: dropout
description: Probability that a tracker measurement is lost (20 Hz, 3 cm, 50 ms).
perturbation: perception.obstacles.dropout
levels: [0.0, 0.1, 0.25, 0.5]
fixed: {perception.obstacles.type: tracker, perception.obstacles.rate_hz: 20, perception.obstacles.position_std: 0.03, perception.obstacles.latency: 0.05}
plant: kinematic
bases:
  diff_drive_4x4: [../unicycle_crossing.yaml, ../unicycle_overtaking.yaml, ../unicycle_reversing.yaml]
  ackermann_1_10: [../bicycle_overtaking.yaml, ../bicycle_multi_car.yaml, ../bicycle_reversing.yaml]
  point_mass: [../point_mass_overtaking.yaml, ../point_mass_turning.yaml, ../point_mass_braking.yaml]
runs: 100
policies: [fixed, uncertainty]
jitter: {initial.y: {normal: [0.0, 0.05]}}
seed: 0

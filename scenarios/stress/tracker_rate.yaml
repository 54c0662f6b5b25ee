name: tracker_rate
description: Tracker measurement rate (Hz), 3 cm noise, 50 ms latency.
perturbation: perception.obstacles.rate_hz
levels: [5, 10, 20, 50]
fixed: {perception.obstacles.type: tracker, perception.obstacles.position_std: 0.03, perception.obstacles.latency: 0.05}
plant: kinematic
bases:
  diff_drive_4x4: [../unicycle_crossing.yaml, ../unicycle_overtaking.yaml, ../unicycle_reversing.yaml]
  ackermann_1_10: [../bicycle_overtaking.yaml, ../bicycle_multi_car.yaml, ../bicycle_reversing.yaml]
  point_mass: [../point_mass_overtaking.yaml, ../point_mass_turning.yaml, ../point_mass_braking.yaml]
runs: 100
policies: [fixed, uncertainty]
jitter: {initial.y: {normal: [0.0, 0.05]}}
seed: 0

name: tracker_std_pure
description: Tracker measurement noise (m per axis) at 20 Hz with 50 ms latency. The paper's pure C3BF (filter.backup none), for comparison with the backup.
perturbation: perception.obstacles.position_std
levels: [0.0, 0.025, 0.05, 0.1]
fixed: {perception.obstacles.type: tracker, perception.obstacles.rate_hz: 20, perception.obstacles.latency: 0.05, filter.backup: none}
plant: kinematic
bases:
  diff_drive_4x4: [../unicycle_crossing.yaml, ../unicycle_overtaking.yaml, ../unicycle_reversing.yaml]
  ackermann_1_10: [../bicycle_overtaking.yaml, ../bicycle_multi_car.yaml, ../bicycle_reversing.yaml]
  point_mass: [../point_mass_overtaking.yaml, ../point_mass_turning.yaml, ../point_mass_braking.yaml]
runs: 100
policies: [fixed, uncertainty]
jitter: {initial.y: {normal: [0.0, 0.05]}}
seed: 0

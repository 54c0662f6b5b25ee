name: robot_noise
description: Noise on the robot's position estimate (m), with 0.02 rad heading and 0.02 m/s velocity noise.
perturbation: perception.robot.position_std
levels: [0.0, 0.02, 0.05, 0.1]
fixed: {perception.robot.heading_std: 0.02, perception.robot.velocity_std: 0.02}
plant: kinematic
bases:
  diff_drive_4x4: [../unicycle_crossing.yaml, ../unicycle_overtaking.yaml, ../unicycle_reversing.yaml]
  ackermann_1_10: [../bicycle_overtaking.yaml, ../bicycle_multi_car.yaml, ../bicycle_reversing.yaml]
  point_mass: [../point_mass_overtaking.yaml, ../point_mass_turning.yaml, ../point_mass_braking.yaml]
runs: 100
policies: [fixed, uncertainty]
jitter: {initial.y: {normal: [0.0, 0.05]}}
seed: 0

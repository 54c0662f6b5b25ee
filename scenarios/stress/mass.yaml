name: mass
description: The MuJoCo robot's mass and inertia scaled (the filter keeps the nominal model), ground-truth perception.
perturbation: mismatch.mass_scale
levels: [0.5, 0.75, 1.0, 1.5, 2.0]
plant: mujoco
bases:
  diff_drive_4x4: [../unicycle_crossing.yaml, ../unicycle_overtaking.yaml, ../unicycle_reversing.yaml]
  ackermann_1_10: [../bicycle_overtaking.yaml, ../bicycle_multi_car.yaml, ../bicycle_reversing.yaml]
  point_mass: [../point_mass_overtaking.yaml, ../point_mass_turning.yaml, ../point_mass_braking.yaml]
runs: 100
policies: [fixed, uncertainty]
jitter: {initial.y: {normal: [0.0, 0.05]}}
seed: 0

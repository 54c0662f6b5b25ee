name: friction
description: Wheel-floor sliding friction of the MuJoCo robot scaled (the puck has no wheels), ground-truth perception.
perturbation: mismatch.friction_scale
levels: [0.5, 0.75, 1.0, 1.5, 2.0]
plant: mujoco
bases:
  diff_drive_4x4: [../unicycle_crossing.yaml, ../unicycle_overtaking.yaml, ../unicycle_reversing.yaml]
  ackermann_1_10: [../bicycle_overtaking.yaml, ../bicycle_multi_car.yaml, ../bicycle_reversing.yaml]
runs: 100
policies: [fixed, uncertainty]
jitter: {initial.y: {normal: [0.0, 0.05]}}
seed: 0

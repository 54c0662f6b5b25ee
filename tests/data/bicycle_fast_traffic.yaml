name: bicycle_fast_traffic
description: The car at 1 m/s through 15 seeded crossing and oncoming obstacles at up to 0.83 m/s, found
  by a random search on the MuJoCo plant. When the guard asked only half the margin (2.5 cm) of its plans,
  the car was struck at t = 3.78 s although braking from t = 0.25 s would have avoided it in the physics.
robot: ackermann_1_10
duration: 12.0
initial:
  v: 1.0
reference:
  type: velocity_p
  v_des: 1.0
obstacles:
- name: crossing_000
  shape:
    type: circle
    radius: 0.243662
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 4.077949
    - -3.401929
    velocity:
    - -6.6e-05
    - 0.821674
- name: crossing_001
  shape:
    type: circle
    radius: 0.185418
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 5.181879
    - -2.109918
    velocity:
    - 0.046311
    - 0.25276
- name: crossing_002
  shape:
    type: circle
    radius: 0.164143
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 1.750419
    - 2.629311
    velocity:
    - 0.01491
    - -0.543377
- name: crossing_003
  shape:
    type: circle
    radius: 0.233339
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 4.164394
    - 1.193022
    velocity:
    - 0.09944
    - -0.371395
- name: crossing_004
  shape:
    type: circle
    radius: 0.124012
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 3.812887
    - 0.093289
    velocity:
    - -0.047634
    - 0.377802
- name: crossing_005
  shape:
    type: circle
    radius: 0.29626
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 5.930608
    - 2.370376
    velocity:
    - -0.00095
    - -0.237435
- name: crossing_006
  shape:
    type: circle
    radius: 0.134789
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 4.085973
    - -1.751167
    velocity:
    - -0.028945
    - 0.27978
- name: crossing_007
  shape:
    type: circle
    radius: 0.190875
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 2.317261
    - -0.349866
    velocity:
    - 0.150754
    - 0.518235
- name: crossing_008
  shape:
    type: circle
    radius: 0.205445
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 2.803615
    - -2.499565
    velocity:
    - -0.07206
    - 0.548832
- name: crossing_009
  shape:
    type: circle
    radius: 0.25237
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 5.990034
    - 3.719421
    velocity:
    - 0.007121
    - -0.554293
- name: crossing_010
  shape:
    type: circle
    radius: 0.151083
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 5.981857
    - -2.367831
    velocity:
    - 0.054978
    - 0.573048
- name: crossing_011
  shape:
    type: circle
    radius: 0.221455
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 2.665741
    - 2.751014
    velocity:
    - 0.055791
    - -0.6056
- name: crossing_012
  shape:
    type: circle
    radius: 0.271422
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 2.207816
    - 0.205691
    velocity:
    - -0.047087
    - -0.82724
- name: crossing_013
  shape:
    type: circle
    radius: 0.150795
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 4.169495
    - -1.729037
    velocity:
    - -0.123885
    - 0.762979
- name: crossing_014
  shape:
    type: circle
    radius: 0.28921
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 3.353542
    - -2.565188
    velocity:
    - 0.162274
    - 0.571303
plant: mujoco

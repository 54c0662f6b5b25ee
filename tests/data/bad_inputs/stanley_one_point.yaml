# a spline needs two distinct points
name: bicycle_stanley_spline
description: Stanley tracks a cubic spline with an obstacle placed on it; the C3BF
  makes the car circumnavigate it and Stanley brings it back (paper Fig. python_sim2).
robot: ackermann_1_10
plant: mujoco
duration: 16.0
initial:
  x: 0.0
  y: 0.0
  theta: 0.0
  v: 0.8
reference:
  type: stanley
  path:
    type: spline
    points:
    - - 0.0
      - 0.0
  v_des: 0.8
  k: 1.5
  k_soft: 0.5
  k1: 1.0
filter:
  type: c3bf
  gamma: 1.0
  sensing_radius: 3.0
  margin: 0.03
obstacles:
- name: block
  shape:
    type: circle
    radius: 0.2
    height: 0.3
  motion:
    type: static
    position:
    - 9.0
    - -0.6
expect:
  behavior: turning
seed: 0

name: point_mass_overtaking_tracked
description: point_mass_overtaking with the obstacle tracked at 20 Hz, 3 cm noise, 50 ms latency, 10 % of measurements lost.
robot: point_mass
plant: mujoco
duration: 14.0
initial: {x: 0.0, y: 0.0, theta: 0.0, v: 1.0}
reference: {type: velocity_p, v_des: 1.0, k1: 1.0}
filter: {type: c3bf, gamma: 1.0, sensing_radius: 4.0, margin: 0.05, margin_policy: uncertainty}
obstacles:
  - name: slow
    shape: {type: circle, radius: 0.3, height: 0.5}
    motion: {type: constant_velocity, position: [3.0, 0.1], velocity: [0.3, 0.0]}
expect: {behavior: overtaking}
perception:
  obstacles: {type: tracker, rate_hz: 20, position_std: 0.03, latency: 0.05, dropout: 0.1}
seed: 0

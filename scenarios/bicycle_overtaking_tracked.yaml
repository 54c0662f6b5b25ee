name: bicycle_overtaking_tracked
description: bicycle_overtaking with the slow car tracked as the car's motion-capture logs give it (10 Hz, 1 cm noise, 50 ms latency); the uncertainty margin keeps it clear.
robot: ackermann_1_10
plant: mujoco
duration: 12.0
initial: {x: 0.0, y: 0.0, theta: 0.0, v: 1.0}
reference: {type: velocity_p, v_des: 1.0, k1: 1.0}
filter: {type: c3bf, gamma: 1.0, sensing_radius: 3.0, margin: 0.03, margin_policy: uncertainty}
obstacles:
  - name: slow_car
    shape: {type: ellipse, semi_axes: [0.2, 0.1], height: 0.15}
    motion: {type: constant_velocity, position: [2.0, 0.05], velocity: [0.3, 0.0]}
expect: {behavior: overtaking}
perception:
  obstacles: {type: tracker, rate_hz: 10, position_std: 0.01, latency: 0.05}
seed: 0

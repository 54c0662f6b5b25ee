name: unicycle_crossing_tracked
description: unicycle_crossing as the UGV would see it, the pedestrian tracked at the TurtleBot logs' 20 Hz with 3 cm noise and 50 ms latency (Kalman, constant velocity); the uncertainty margin keeps it clear.
robot: diff_drive_4x4
plant: mujoco
duration: 14.0
initial: {x: 0.0, y: 0.0, theta: 0.0, v: 1.0}
reference: {type: velocity_p, v_des: 1.0, k1: 1.0, k2: 1.0}
filter: {type: c3bf, gamma: 1.0, sensing_radius: 5.0, margin: 0.05, margin_policy: uncertainty}
obstacles:
  - name: pedestrian
    shape: {type: ellipse, semi_axes: [0.3, 0.25], height: 1.7}
    motion: {type: constant_velocity, position: [6.0, -3.0], velocity: [0.0, 0.5]}
expect: {behavior: passing}
perception:
  obstacles: {type: tracker, rate_hz: 20, position_std: 0.03, latency: 0.05}
seed: 0

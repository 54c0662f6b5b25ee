name: unicycle_pure_c3bf_collides
description: >-
  The failure shown on purpose. The UGV at 1 m/s, 0.7 m from a barrel dead ahead (braking at the
  1 m/s^2 bound needs 0.5 m). The paper's pure C3BF (backup none) recovers from h < 0 at first
  sensing only at the rate gamma allows, enters the cone's circle where the held square root lets
  it coast, and hits the barrel; the oracle calls the contact avoidable by braking. Compare
  unicycle_backup_stops.yaml, the same scene with the braking backup.
robot: diff_drive_4x4
plant: mujoco
duration: 6.0
initial: {x: 0.0, y: 0.0, theta: 0.0, v: 1.0}
reference: {type: velocity_p, v_des: 1.0}
filter: {type: c3bf, gamma: 1.0, sensing_radius: 5.0, margin: 0.05, backup: none}
obstacles:
  - name: barrel
    shape: {type: circle, radius: 0.3, height: 1.0}
    motion: {type: static, position: [1.43, 0.0]}

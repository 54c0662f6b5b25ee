name: unicycle_backup_stops
description: >-
  The scene of unicycle_pure_c3bf_collides.yaml with the braking backup (the default): the
  braking-distance row brakes at the bound from the first tick and the UGV stops short of the barrel.
robot: diff_drive_4x4
plant: mujoco
duration: 6.0
initial: {x: 0.0, y: 0.0, theta: 0.0, v: 1.0}
reference: {type: velocity_p, v_des: 1.0}
filter: {type: c3bf, gamma: 1.0, sensing_radius: 5.0, margin: 0.05, backup: braking}
obstacles:
  - name: barrel
    shape: {type: circle, radius: 0.3, height: 1.0}
    motion: {type: static, position: [1.43, 0.0]}

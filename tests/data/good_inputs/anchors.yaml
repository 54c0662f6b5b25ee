# an anchor and a merge key: the merged key is overridden, not duplicated
name: unicycle_turning
robot: diff_drive_4x4
plant: kinematic
duration: 3.0
initial: {x: 0.0, y: 0.0, theta: 0.0, v: 1.0}
reference: {type: velocity_p, v_des: 1.0}
filter: &filter {type: c3bf, gamma: 1.0, margin: 0.05}
obstacles:
  - name: barrel
    shape: &barrel {type: circle, radius: 0.3}
    motion: {type: static, position: [6.0, 0.25]}
  - name: second
    shape: {<<: *barrel, radius: 0.2}
    motion: {type: static, position: [9.0, -2.0]}

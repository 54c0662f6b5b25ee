# run 3 puts the barrel on the robot
name: bad_mc
base: ../../../scenarios/unicycle_turning.yaml
runs: 8
vary:
  obstacles[0].motion.position[0]:
    grid:
    - 6.0
    - 6.0
    - 6.0
    - 0.5

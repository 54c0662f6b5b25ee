name: bicycle_oncoming_traffic
description: 'Found by a random search: among 11 seeded obstacles the car slowed down and was struck by
  an oncoming one while backing away, on both plants, where a swerve seconds earlier escapes. The guard
  then verified swerve plans for a finite horizon only; with swerve-then-brake plans verified to rest
  for good it passes.'
robot: ackermann_1_10
duration: 12.0
initial:
  v: 1.0
reference:
  type: velocity_p
  v_des: 1.0
obstacles:
- name: oncoming_000
  shape:
    type: circle
    radius: 0.118748
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 6.438786
    - -0.99468
    velocity:
    - -0.59634
    - 0.138096
- name: oncoming_001
  shape:
    type: circle
    radius: 0.214966
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 6.169405
    - -1.661229
    velocity:
    - -0.496207
    - 0.149755
- name: oncoming_002
  shape:
    type: circle
    radius: 0.122031
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 3.521912
    - 0.725316
    velocity:
    - -0.550597
    - -0.038777
- name: oncoming_003
  shape:
    type: circle
    radius: 0.222769
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 6.232612
    - -0.371294
    velocity:
    - -0.381932
    - -0.060974
- name: oncoming_004
  shape:
    type: circle
    radius: 0.259855
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 6.68972
    - -1.33435
    velocity:
    - -0.475363
    - 0.13057
- name: oncoming_005
  shape:
    type: circle
    radius: 0.158838
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 5.239608
    - -0.365455
    velocity:
    - -0.418841
    - 0.114898
- name: oncoming_006
  shape:
    type: circle
    radius: 0.220981
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 7.156187
    - -0.438708
    velocity:
    - -0.364089
    - 0.105997
- name: oncoming_007
  shape:
    type: circle
    radius: 0.204628
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 7.565068
    - 0.835838
    velocity:
    - -0.571616
    - -0.087041
- name: oncoming_008
  shape:
    type: circle
    radius: 0.176859
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 8.818707
    - 0.246756
    velocity:
    - -0.333628
    - 0.069965
- name: oncoming_009
  shape:
    type: circle
    radius: 0.124042
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 11.360858
    - 1.840591
    velocity:
    - -0.603833
    - -0.126739
- name: oncoming_010
  shape:
    type: circle
    radius: 0.210963
    height: 0.15
  motion:
    type: constant_velocity
    position:
    - 3.704163
    - 0.04043
    velocity:
    - -0.543248
    - 0.062205

# 201 obstacles
name: unicycle_turning
description: A static obstacle slightly off the UGV's path; the robot steers around
  it (paper Fig. Python Unicycle Behaviours a).
robot: diff_drive_4x4
plant: mujoco
duration: 14.0
initial:
  x: 0.0
  y: 0.0
  theta: 0.0
  v: 1.0
reference:
  type: velocity_p
  v_des: 1.0
  k1: 1.0
  k2: 1.0
filter:
  type: c3bf
  gamma: 1.0
  sensing_radius: 5.0
  margin: 0.05
obstacles:
- name: o0
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 10.0
    - 5.0
- name: o1
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 11.0
    - 5.0
- name: o2
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 12.0
    - 5.0
- name: o3
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 13.0
    - 5.0
- name: o4
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 14.0
    - 5.0
- name: o5
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 15.0
    - 5.0
- name: o6
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 16.0
    - 5.0
- name: o7
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 17.0
    - 5.0
- name: o8
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 18.0
    - 5.0
- name: o9
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 19.0
    - 5.0
- name: o10
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 20.0
    - 5.0
- name: o11
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 21.0
    - 5.0
- name: o12
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 22.0
    - 5.0
- name: o13
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 23.0
    - 5.0
- name: o14
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 24.0
    - 5.0
- name: o15
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 25.0
    - 5.0
- name: o16
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 26.0
    - 5.0
- name: o17
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 27.0
    - 5.0
- name: o18
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 28.0
    - 5.0
- name: o19
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 29.0
    - 5.0
- name: o20
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 30.0
    - 5.0
- name: o21
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 31.0
    - 5.0
- name: o22
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 32.0
    - 5.0
- name: o23
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 33.0
    - 5.0
- name: o24
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 34.0
    - 5.0
- name: o25
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 35.0
    - 5.0
- name: o26
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 36.0
    - 5.0
- name: o27
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 37.0
    - 5.0
- name: o28
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 38.0
    - 5.0
- name: o29
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 39.0
    - 5.0
- name: o30
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 40.0
    - 5.0
- name: o31
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 41.0
    - 5.0
- name: o32
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 42.0
    - 5.0
- name: o33
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 43.0
    - 5.0
- name: o34
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 44.0
    - 5.0
- name: o35
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 45.0
    - 5.0
- name: o36
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 46.0
    - 5.0
- name: o37
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 47.0
    - 5.0
- name: o38
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 48.0
    - 5.0
- name: o39
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 49.0
    - 5.0
- name: o40
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 50.0
    - 5.0
- name: o41
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 51.0
    - 5.0
- name: o42
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 52.0
    - 5.0
- name: o43
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 53.0
    - 5.0
- name: o44
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 54.0
    - 5.0
- name: o45
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 55.0
    - 5.0
- name: o46
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 56.0
    - 5.0
- name: o47
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 57.0
    - 5.0
- name: o48
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 58.0
    - 5.0
- name: o49
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 59.0
    - 5.0
- name: o50
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 60.0
    - 5.0
- name: o51
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 61.0
    - 5.0
- name: o52
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 62.0
    - 5.0
- name: o53
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 63.0
    - 5.0
- name: o54
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 64.0
    - 5.0
- name: o55
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 65.0
    - 5.0
- name: o56
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 66.0
    - 5.0
- name: o57
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 67.0
    - 5.0
- name: o58
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 68.0
    - 5.0
- name: o59
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 69.0
    - 5.0
- name: o60
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 70.0
    - 5.0
- name: o61
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 71.0
    - 5.0
- name: o62
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 72.0
    - 5.0
- name: o63
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 73.0
    - 5.0
- name: o64
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 74.0
    - 5.0
- name: o65
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 75.0
    - 5.0
- name: o66
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 76.0
    - 5.0
- name: o67
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 77.0
    - 5.0
- name: o68
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 78.0
    - 5.0
- name: o69
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 79.0
    - 5.0
- name: o70
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 80.0
    - 5.0
- name: o71
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 81.0
    - 5.0
- name: o72
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 82.0
    - 5.0
- name: o73
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 83.0
    - 5.0
- name: o74
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 84.0
    - 5.0
- name: o75
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 85.0
    - 5.0
- name: o76
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 86.0
    - 5.0
- name: o77
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 87.0
    - 5.0
- name: o78
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 88.0
    - 5.0
- name: o79
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 89.0
    - 5.0
- name: o80
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 90.0
    - 5.0
- name: o81
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 91.0
    - 5.0
- name: o82
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 92.0
    - 5.0
- name: o83
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 93.0
    - 5.0
- name: o84
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 94.0
    - 5.0
- name: o85
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 95.0
    - 5.0
- name: o86
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 96.0
    - 5.0
- name: o87
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 97.0
    - 5.0
- name: o88
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 98.0
    - 5.0
- name: o89
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 99.0
    - 5.0
- name: o90
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 100.0
    - 5.0
- name: o91
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 101.0
    - 5.0
- name: o92
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 102.0
    - 5.0
- name: o93
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 103.0
    - 5.0
- name: o94
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 104.0
    - 5.0
- name: o95
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 105.0
    - 5.0
- name: o96
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 106.0
    - 5.0
- name: o97
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 107.0
    - 5.0
- name: o98
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 108.0
    - 5.0
- name: o99
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 109.0
    - 5.0
- name: o100
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 110.0
    - 5.0
- name: o101
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 111.0
    - 5.0
- name: o102
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 112.0
    - 5.0
- name: o103
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 113.0
    - 5.0
- name: o104
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 114.0
    - 5.0
- name: o105
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 115.0
    - 5.0
- name: o106
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 116.0
    - 5.0
- name: o107
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 117.0
    - 5.0
- name: o108
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 118.0
    - 5.0
- name: o109
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 119.0
    - 5.0
- name: o110
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 120.0
    - 5.0
- name: o111
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 121.0
    - 5.0
- name: o112
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 122.0
    - 5.0
- name: o113
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 123.0
    - 5.0
- name: o114
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 124.0
    - 5.0
- name: o115
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 125.0
    - 5.0
- name: o116
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 126.0
    - 5.0
- name: o117
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 127.0
    - 5.0
- name: o118
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 128.0
    - 5.0
- name: o119
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 129.0
    - 5.0
- name: o120
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 130.0
    - 5.0
- name: o121
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 131.0
    - 5.0
- name: o122
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 132.0
    - 5.0
- name: o123
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 133.0
    - 5.0
- name: o124
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 134.0
    - 5.0
- name: o125
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 135.0
    - 5.0
- name: o126
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 136.0
    - 5.0
- name: o127
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 137.0
    - 5.0
- name: o128
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 138.0
    - 5.0
- name: o129
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 139.0
    - 5.0
- name: o130
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 140.0
    - 5.0
- name: o131
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 141.0
    - 5.0
- name: o132
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 142.0
    - 5.0
- name: o133
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 143.0
    - 5.0
- name: o134
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 144.0
    - 5.0
- name: o135
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 145.0
    - 5.0
- name: o136
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 146.0
    - 5.0
- name: o137
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 147.0
    - 5.0
- name: o138
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 148.0
    - 5.0
- name: o139
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 149.0
    - 5.0
- name: o140
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 150.0
    - 5.0
- name: o141
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 151.0
    - 5.0
- name: o142
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 152.0
    - 5.0
- name: o143
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 153.0
    - 5.0
- name: o144
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 154.0
    - 5.0
- name: o145
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 155.0
    - 5.0
- name: o146
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 156.0
    - 5.0
- name: o147
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 157.0
    - 5.0
- name: o148
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 158.0
    - 5.0
- name: o149
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 159.0
    - 5.0
- name: o150
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 160.0
    - 5.0
- name: o151
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 161.0
    - 5.0
- name: o152
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 162.0
    - 5.0
- name: o153
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 163.0
    - 5.0
- name: o154
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 164.0
    - 5.0
- name: o155
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 165.0
    - 5.0
- name: o156
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 166.0
    - 5.0
- name: o157
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 167.0
    - 5.0
- name: o158
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 168.0
    - 5.0
- name: o159
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 169.0
    - 5.0
- name: o160
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 170.0
    - 5.0
- name: o161
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 171.0
    - 5.0
- name: o162
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 172.0
    - 5.0
- name: o163
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 173.0
    - 5.0
- name: o164
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 174.0
    - 5.0
- name: o165
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 175.0
    - 5.0
- name: o166
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 176.0
    - 5.0
- name: o167
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 177.0
    - 5.0
- name: o168
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 178.0
    - 5.0
- name: o169
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 179.0
    - 5.0
- name: o170
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 180.0
    - 5.0
- name: o171
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 181.0
    - 5.0
- name: o172
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 182.0
    - 5.0
- name: o173
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 183.0
    - 5.0
- name: o174
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 184.0
    - 5.0
- name: o175
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 185.0
    - 5.0
- name: o176
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 186.0
    - 5.0
- name: o177
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 187.0
    - 5.0
- name: o178
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 188.0
    - 5.0
- name: o179
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 189.0
    - 5.0
- name: o180
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 190.0
    - 5.0
- name: o181
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 191.0
    - 5.0
- name: o182
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 192.0
    - 5.0
- name: o183
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 193.0
    - 5.0
- name: o184
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 194.0
    - 5.0
- name: o185
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 195.0
    - 5.0
- name: o186
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 196.0
    - 5.0
- name: o187
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 197.0
    - 5.0
- name: o188
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 198.0
    - 5.0
- name: o189
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 199.0
    - 5.0
- name: o190
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 200.0
    - 5.0
- name: o191
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 201.0
    - 5.0
- name: o192
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 202.0
    - 5.0
- name: o193
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 203.0
    - 5.0
- name: o194
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 204.0
    - 5.0
- name: o195
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 205.0
    - 5.0
- name: o196
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 206.0
    - 5.0
- name: o197
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 207.0
    - 5.0
- name: o198
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 208.0
    - 5.0
- name: o199
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 209.0
    - 5.0
- name: o200
  shape:
    type: circle
    radius: 0.1
  motion:
    type: static
    position:
    - 210.0
    - 5.0
expect:
  behavior: turning
seed: 0

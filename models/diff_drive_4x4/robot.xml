<!--
  diff_drive_4x4: 4x4 skid-steer UGV of the Botsync Copernicus class.
  Overall 0.86 (x, forward) x 0.76 (y) x 0.59 (z) m. See README.md for the source
  (or "assumed") of every number.

  Frame: the root body `chassis` has its origin on the vertical through the
  geometric centre of the footprint, at wheel-axle height (z = wheel radius =
  0.15 m above the floor at qpos0). x forward, y left, z up.

  No <compiler> element on purpose: this file contains no angle-valued
  attributes, so it means the same whether it is <include>d or attached with
  dm_control.mjcf into a parent with any compiler/angle setting.

  Collision bits: wheels contype=conaffinity=3 (floor bit 1 + robot/obstacle
  bit 2); the chassis box contype=conaffinity=2 (never touches the floor, always
  touches obstacles).
-->
<mujoco model="diff_drive_4x4">
  <default>
    <default class="dd4_wheel">
      <!-- hinge about body +y: positive velocity rolls the robot toward +x -->
      <joint type="hinge" axis="0 1 0" damping="0.1" armature="0.5"/>
      <geom type="cylinder" size="0.15 0.05" zaxis="0 1 0" mass="4"
            contype="3" conaffinity="3" condim="3" friction="0.8 0.005 0.0001"
            rgba="0.15 0.15 0.15 1"/>
    </default>
    <default class="dd4_drive">
      <velocity kv="200" ctrlrange="-20 20" forcerange="-80 80" forcelimited="true"/>
    </default>
  </default>

  <worldbody>
    <body name="chassis" pos="0 0 0.15">
      <freejoint name="root"/>
      <!-- explicit inertial: 114 kg, CoM 0.08 m above the axle plane (0.23 m above
           floor: batteries/motors sit low); inertia of a uniform 0.86x0.54x0.51 m box -->
      <inertial pos="0 0 0.08" mass="114" diaginertia="5.24 9.50 9.80"/>
      <!-- chassis/bumper box: x +-0.43, y +-0.27, z from 0.08 m to 0.59 m above floor -->
      <geom name="chassis_box" type="box" size="0.43 0.27 0.255" pos="0 0 0.185"
            contype="2" conaffinity="2" condim="3" rgba="0.85 0.55 0.1 1"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <site name="reference_point" pos="0.15 0 0" size="0.015" rgba="1 0 0 1"/>

      <body name="wheel_fl" pos="0.28 0.33 0">
        <joint name="wheel_fl" class="dd4_wheel"/>
        <geom name="wheel_fl" class="dd4_wheel"/>
      </body>
      <body name="wheel_fr" pos="0.28 -0.33 0">
        <joint name="wheel_fr" class="dd4_wheel"/>
        <geom name="wheel_fr" class="dd4_wheel"/>
      </body>
      <body name="wheel_rl" pos="-0.28 0.33 0">
        <joint name="wheel_rl" class="dd4_wheel"/>
        <geom name="wheel_rl" class="dd4_wheel"/>
      </body>
      <body name="wheel_rr" pos="-0.28 -0.33 0">
        <joint name="wheel_rr" class="dd4_wheel"/>
        <geom name="wheel_rr" class="dd4_wheel"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="wheel_fl" joint="wheel_fl" class="dd4_drive"/>
    <velocity name="wheel_fr" joint="wheel_fr" class="dd4_drive"/>
    <velocity name="wheel_rl" joint="wheel_rl" class="dd4_drive"/>
    <velocity name="wheel_rr" joint="wheel_rr" class="dd4_drive"/>
  </actuator>

  <sensor>
    <framepos name="chassis_pos" objtype="site" objname="imu"/>
    <framequat name="chassis_quat" objtype="site" objname="imu"/>
    <velocimeter name="chassis_linvel" site="imu"/>
    <gyro name="chassis_gyro" site="imu"/>
  </sensor>

  <custom>
    <!-- the vehicle kind the filter plans with (c3bf_mj/vehicles/, a key of VEHICLES) -->
    <text name="c3bf_vehicle" data="unicycle"/>
    <!-- controller-level limits used by the safety filter -->
    <numeric name="c3bf_input_max" data="1.0 2.0"/>      <!-- a_max [m/s^2], alpha_max [rad/s^2] -->
    <numeric name="c3bf_speed_range" data="-0.5 1.5"/>   <!-- v_min, v_max [m/s] -->
    <numeric name="c3bf_yaw_rate_max" data="1.5"/>       <!-- omega_max [rad/s] -->
    <!-- 1: a and alpha share one traction budget, |a|/a_max + |alpha|/alpha_max <= 1 (the wheel
         sides cannot brake hard and differ hard at once; measured in README.md). 0 or absent: the box -->
    <numeric name="c3bf_coupled_inputs" data="1"/>
    <!-- calibrated effective-track factor: wheel speeds (v -+ omega * B/2) / r with
         B = c3bf_skid_factor * track give the commanded yaw rate within about -17..+22 % (steady state)
         over v in [0, 1.5] m/s, omega in [0.5, 1.5] rad/s (README.md) -->
    <numeric name="c3bf_skid_factor" data="2.2"/>
  </custom>
</mujoco>

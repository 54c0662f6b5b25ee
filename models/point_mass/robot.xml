<!--
  point_mass: a puck (cylinder radius 0.15 m, height 0.10 m, mass 1 kg) on two
  slide joints (world x, world y). No freejoint: the puck stays at a constant
  height (centre 0.05 m above the floor) and never rotates. The puck geom has
  contype=conaffinity=2, so it never touches the floor (bit 1) but always
  collides with obstacles (bit 2). See README.md.
-->
<mujoco model="point_mass">
  <default>
    <default class="pm_slide">
      <!-- small viscous damping (0.05 N s/m): 0.05 N drag at 1 m/s, 2.5 % of F_max -->
      <joint type="slide" damping="0.05"/>
    </default>
    <default class="pm_force">
      <motor gear="1" ctrlrange="-2 2" ctrllimited="true"/>
    </default>
  </default>

  <worldbody>
    <body name="chassis" pos="0 0 0.05">
      <joint name="slide_x" class="pm_slide" axis="1 0 0"/>
      <joint name="slide_y" class="pm_slide" axis="0 1 0"/>
      <geom name="puck" type="cylinder" size="0.15 0.05" mass="1"
            contype="2" conaffinity="2" condim="3" rgba="0.1 0.6 0.3 1"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <site name="reference_point" pos="0 0 0" size="0.015" rgba="1 0 0 1"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="force_x" joint="slide_x" class="pm_force"/>
    <motor name="force_y" joint="slide_y" class="pm_force"/>
  </actuator>

  <sensor>
    <framepos name="chassis_pos" objtype="site" objname="imu"/>
    <framequat name="chassis_quat" objtype="site" objname="imu"/>
    <velocimeter name="chassis_linvel" site="imu"/>
    <gyro name="chassis_gyro" site="imu"/>
  </sensor>

  <custom>
    <!-- the vehicle kind the filter plans with (c3bf_mj/vehicles/, a key of VEHICLES) -->
    <text name="c3bf_vehicle" data="point_mass"/>
    <!-- controller-level limits used by the safety filter (per axis) -->
    <numeric name="c3bf_input_max" data="1.0 1.0"/>      <!-- a_max_x, a_max_y [m/s^2] -->
    <numeric name="c3bf_speed_range" data="-1.0 1.0"/>   <!-- v_min, v_max per axis [m/s] -->
  </custom>
</mujoco>

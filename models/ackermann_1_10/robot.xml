<!--
  ackermann_1_10: 1/10 scale rear-drive car of the FOCAS-Car class (Traxxas-like chassis).
  Wheelbase 0.26 m, track 0.16 m, wheel radius 0.033 m, total mass 2.0 kg,
  overall 0.40 (x) x 0.19 (y) x 0.13 (z) m. See README.md for sources / "assumed".

  Frame: the root body `chassis` has its origin at the centre of mass, midway
  between the axles (l_f = l_r = 0.13 m), 0.05 m above the floor at qpos0.
  x forward, y left, z up.

  Steering: each front wheel hangs from a steering body with a hinge about +z
  (steer_fl / steer_fr, positive = wheel heading turned to the left, i.e. a
  left turn), driven by a position servo. The Python side maps the virtual
  bicycle angle delta to the exact Ackermann inner/outer angles (README.md).

  No <compiler> element on purpose: the joint ranges below are written in
  DEGREES (MJCF default, +-28.6479 deg = +-0.5 rad), so the file means the same
  whether it is <include>d into scene.xml or attached with dm_control.mjcf into
  a parent that uses the default angle unit. Actuator ctrlrange is never
  converted by MuJoCo and is therefore written in radians.

  Collision bits: wheels contype=conaffinity=3; chassis/body boxes 2.
-->
<mujoco model="ackermann_1_10">
  <default>
    <default class="ack_wheel">
      <!-- hinge about body +y: positive velocity rolls the car toward +x -->
      <joint type="hinge" axis="0 1 0" damping="0.0001" armature="0.00001"/>
      <geom type="cylinder" size="0.033 0.015" zaxis="0 1 0" mass="0.05"
            contype="3" conaffinity="3" condim="3" friction="0.8 0.005 0.0001"
            rgba="0.1 0.1 0.1 1"/>
    </default>
    <default class="ack_steer">
      <!-- MG995-like servo. armature: reflected inertia of servo gear train + linkage
           (assumed). damping 0.17 N m s/rad = stall torque / no-load speed
           (0.9 N m / 5.24 rad/s, i.e. 60 deg in 0.2 s): the back-EMF speed limit,
           which stays active while the actuator force is saturated. -->
      <joint type="hinge" axis="0 0 1" range="-28.64788976 28.64788976" armature="0.002" damping="0.17"/>
      <!-- kp: servo stiffness (0.09 rad error saturates it); forcerange: stall torque -->
      <position kp="10" kv="0.15" ctrlrange="-0.5 0.5" forcerange="-0.9 0.9" forcelimited="true"/>
    </default>
    <default class="ack_drive">
      <joint type="hinge" axis="0 1 0" damping="0.0001" armature="0.0001"/>
      <velocity kv="0.05" ctrlrange="-80 80" forcerange="-0.25 0.25" forcelimited="true"/>
    </default>
    <default class="ack_body">
      <geom type="box" contype="2" conaffinity="2" condim="3" rgba="0.2 0.35 0.8 1"/>
    </default>
  </default>

  <worldbody>
    <body name="chassis" pos="0 0 0.05">
      <freejoint name="root"/>
      <!-- chassis + battery + computer: 1.76 kg; inertia of a uniform 0.40 x 0.09 x 0.08 m
           box. Its CoM is offset by (-0.0052, 0, +0.00408) kg m / 1.76 kg so that the CoM of
           the whole car (incl. steering knuckles and wheels) is exactly at the chassis origin. -->
      <inertial pos="-0.00295455 0 0.00231818" mass="1.76" diaginertia="0.00213 0.0244 0.0247"/>
      <!-- chassis plate incl. bumpers: x +-0.20, y +-0.045, 0.015..0.045 m above floor -->
      <geom name="chassis_plate" class="ack_body" size="0.20 0.045 0.015" pos="0 0 -0.02"/>
      <!-- electronics deck (computer, battery cover): 0.045..0.13 m above floor -->
      <geom name="electronics" class="ack_body" size="0.09 0.06 0.0425" pos="0 0 0.0375"
            rgba="0.3 0.3 0.3 1"/>
      <site name="imu" pos="0 0 0" size="0.005"/>
      <site name="reference_point" pos="0 0 0" size="0.008" rgba="1 0 0 1"/>

      <body name="steer_fl" pos="0.13 0.08 -0.017">
        <inertial pos="0 0 0" mass="0.02" diaginertia="2e-6 2e-6 2e-6"/>
        <joint name="steer_fl" class="ack_steer"/>
        <body name="wheel_fl">
          <joint name="wheel_fl" class="ack_wheel"/>
          <geom name="wheel_fl" class="ack_wheel"/>
        </body>
      </body>
      <body name="steer_fr" pos="0.13 -0.08 -0.017">
        <inertial pos="0 0 0" mass="0.02" diaginertia="2e-6 2e-6 2e-6"/>
        <joint name="steer_fr" class="ack_steer"/>
        <body name="wheel_fr">
          <joint name="wheel_fr" class="ack_wheel"/>
          <geom name="wheel_fr" class="ack_wheel"/>
        </body>
      </body>
      <body name="wheel_rl" pos="-0.13 0.08 -0.017">
        <joint name="wheel_rl" class="ack_drive"/>
        <geom name="wheel_rl" class="ack_wheel"/>
      </body>
      <body name="wheel_rr" pos="-0.13 -0.08 -0.017">
        <joint name="wheel_rr" class="ack_drive"/>
        <geom name="wheel_rr" class="ack_wheel"/>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- steered wheels swing under the chassis plate; the chassis never collides with its own wheels -->
    <exclude body1="chassis" body2="wheel_fl"/>
    <exclude body1="chassis" body2="wheel_fr"/>
  </contact>

  <actuator>
    <position name="steer_fl" joint="steer_fl" class="ack_steer"/>
    <position name="steer_fr" joint="steer_fr" class="ack_steer"/>
    <velocity name="wheel_rl" joint="wheel_rl" class="ack_drive"/>
    <velocity name="wheel_rr" joint="wheel_rr" class="ack_drive"/>
  </actuator>

  <sensor>
    <framepos name="chassis_pos" objtype="site" objname="imu"/>
    <framequat name="chassis_quat" objtype="site" objname="imu"/>
    <velocimeter name="chassis_linvel" site="imu"/>
    <gyro name="chassis_gyro" site="imu"/>
  </sensor>

  <custom>
    <!-- the vehicle kind the filter plans with (c3bf_mj/vehicles/, a key of VEHICLES) -->
    <text name="c3bf_vehicle" data="bicycle"/>
    <!-- controller-level limits used by the safety filter -->
    <numeric name="c3bf_input_max" data="2.0 0.40"/>     <!-- a_max [m/s^2], delta_max [rad] (virtual bicycle angle) -->
    <numeric name="c3bf_speed_range" data="-1.0 2.0"/>   <!-- v_min, v_max [m/s] -->
  </custom>
</mujoco>

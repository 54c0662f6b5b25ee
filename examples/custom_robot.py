"""Your own MJCF robot and a scene built in Python: a wide, heavy hover sled among two posts.

The sled follows the models/ conventions of a ``point_mass`` robot (docs/api.md, "Your own
robot"): a body ``chassis`` on slide joints ``slide_x``, ``slide_y`` with motors ``force_x``,
``force_y``; a site ``reference_point``; the sensors ``chassis_pos``, ``chassis_quat``,
``chassis_linvel``, ``chassis_gyro``; collision geoms on bit 2 (contype = conaffinity = 2); the
filter's limits as ``c3bf_*`` custom numerics and the vehicle kind as the custom text
``c3bf_vehicle``. ``register_robot`` reads the kind, the footprint and the limits from the model,
so the cone radius covers the sled's 0.3 m radius without being typed.

    python examples/custom_robot.py [--duration 12] [--plant mujoco|kinematic] [--folder DIR]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import c3bf_mj

ROBOT_XML = """<mujoco model="sled">
  <worldbody>
    <body name="chassis" pos="0 0 0.06">
      <joint name="slide_x" type="slide" axis="1 0 0" damping="0.5"/>
      <joint name="slide_y" type="slide" axis="0 1 0" damping="0.5"/>
      <geom name="hull" type="cylinder" size="0.3 0.06" mass="8" contype="2" conaffinity="2" condim="3"
            rgba="0.8 0.5 0.1 1"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <site name="reference_point" pos="0 0 0" size="0.015"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="force_x" joint="slide_x" gear="1" ctrlrange="-12 12" ctrllimited="true"/>
    <motor name="force_y" joint="slide_y" gear="1" ctrlrange="-12 12" ctrllimited="true"/>
  </actuator>
  <sensor>
    <framepos name="chassis_pos" objtype="site" objname="imu"/>
    <framequat name="chassis_quat" objtype="site" objname="imu"/>
    <velocimeter name="chassis_linvel" site="imu"/>
    <gyro name="chassis_gyro" site="imu"/>
  </sensor>
  <custom>
    <text name="c3bf_vehicle" data="point_mass"/>
    <numeric name="c3bf_input_max" data="1.2 1.2"/>     <!-- m/s^2 per axis: 8 kg x 1.2 + drag < 12 N -->
    <numeric name="c3bf_speed_range" data="-1.2 1.2"/>  <!-- m/s per axis -->
  </custom>
</mujoco>
"""

SCENE_XML = """<mujoco model="sled scene">
  <include file="robot.xml"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="1"/>
  </worldbody>
</mujoco>
"""

#: a scene built in Python: the same fields as a scenario file, validated the same way
SCENE = {
    "name": "sled_between_posts",
    "description": "A wide sled drives between a static post and a slower one ahead.",
    "robot": "sled",
    "duration": 12.0,
    "initial": {"x": 0.0, "y": 0.0, "theta": 0.0, "v": 0.8},
    "reference": {"type": "velocity_p", "v_des": 1.0, "k1": 1.0},
    "filter": {"type": "c3bf", "gamma": 1.0, "sensing_radius": 4.0, "margin": 0.05},
    "obstacles": [
        {"name": "post", "shape": {"type": "circle", "radius": 0.25, "height": 0.5},
         "motion": {"type": "static", "position": [4.0, 0.35]}},
        {"name": "walker", "shape": {"type": "ellipse", "semi_axes": [0.3, 0.2], "height": 1.0},
         "motion": {"type": "constant_velocity", "position": [2.0, -0.2], "velocity": [0.3, 0.0]}},
    ],
}


def write_robot(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "robot.xml").write_text(ROBOT_XML)
    (folder / "scene.xml").write_text(SCENE_XML)
    return folder


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=12.0, help="simulated seconds")
    p.add_argument("--plant", choices=("kinematic", "mujoco"), default="mujoco")
    p.add_argument("--folder", type=Path, default=None, help="where to write the robot (default: a temporary folder)")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = write_robot(args.folder or Path(tmp) / "sled")
        spec = c3bf_mj.register_robot("sled", folder)  # a point_mass: robot.xml declares its vehicle kind
        print(f"sled: radius {spec.robot_radius:.2f} m, input bounds {spec.u_max.tolist()} m/s^2")
        result = c3bf_mj.run_scenario({**SCENE, "duration": args.duration, "plant": args.plant})
    s = result.summary
    print(f"{s['outcome']}: contacts={s['contacts']} min_clearance={s['min_clearance']:.3f} m "
          f"active={s['filter_active_fraction']:.2f} behavior={s['behavior']}")
    return 1 if s["contacts"] else 0


if __name__ == "__main__":
    raise SystemExit(main())

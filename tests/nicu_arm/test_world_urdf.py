"""The simulated world's URDF: the joints no servo drives are welded, the arm's are not."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nicu_arm.kinematics import Kinematics
from nicu_arm.robot_config import load_robot
from nicu_arm.sim_port import SimSpec
from nicu_arm.virtual_hardware import open_simulator
from nicu_arm.world_urdf import write_world_urdf


def test_only_the_servo_joints_stay_movable(tmp_path: Path) -> None:
    robot = load_robot("nicu")
    path = write_world_urdf(robot, None, tmp_path)
    world_joints = Kinematics.from_robot(robot, urdf=path)
    nominal = Kinematics.from_robot(robot)
    q = np.zeros((1, nominal.n_joints))
    assert np.allclose(world_joints.forward(q), nominal.forward(q), atol=1e-12)
    with open_simulator(SimSpec(robot.name)) as hardware:
        movable = set(hardware.pybullet_world().joint_names)
    assert movable == {joint.urdf_joint for joint in robot.joints}
    assert not any(name.startswith("l_") for name in movable)

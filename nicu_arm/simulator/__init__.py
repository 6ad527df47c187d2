"""The simulator: the world the virtual servos move, and everything in it.

One home for what simulates a robot, beside the servo emulator of :mod:`hal.virtual` (memory
image, firmware, dispatch, virtual bus, pty, faults), which sees the world only through the joint
interface of :mod:`hal.virtual.joint_model`:

- :mod:`~nicu_arm.simulator.world`: the PyBullet world (URDF, gravity, contacts, time steps);
- :mod:`~nicu_arm.simulator.motor`: the servo's motor on a PyBullet joint (ideal or DC), and
  :mod:`~nicu_arm.simulator.dc_motor`: the DC motor's laws (BAM's friction budget);
- :mod:`~nicu_arm.simulator.world_urdf` and :mod:`~nicu_arm.simulator.reality_gap`: a robot's
  world built from its URDF, perturbed if asked;
- :mod:`~nicu_arm.simulator.hardware`: a robot config's virtual servos on a bus and their world;
- :mod:`~nicu_arm.simulator.spec` and :mod:`~nicu_arm.simulator.scheme`: the ``sim:`` port string;
- :mod:`~nicu_arm.simulator.person`: the person who moves the limp arm during calibration;
- :mod:`~nicu_arm.simulator.camera` and :mod:`~nicu_arm.simulator.pictures`: cameras and pictures.

Import what you need from here. Names are loaded when first used, so ``import nicu_arm`` does
not load PyBullet or OpenCV. The simulator imports :mod:`hal` and the foundation modules of
``nicu_arm`` (errors, robot config, kinematics) and nothing above them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from nicu_arm.simulator.camera import CameraIntrinsics, ImageDegradation, SimulatedCamera
    from nicu_arm.simulator.hardware import (
        SimPort,
        VirtualHardware,
        build_kinematic_bus,
        build_virtual_hardware,
        create_simulator,
        create_virtual_hardware,
        open_sim_port,
        open_simulator,
    )
    from nicu_arm.simulator.motor import DCMotorJoint, PyBulletJoint
    from nicu_arm.simulator.person import SimulatedPerson
    from nicu_arm.simulator.pictures import (
        CameraView,
        camera_image,
        render_png,
        render_pose,
        render_world,
    )
    from nicu_arm.simulator.reality_gap import RealityGap, parse_reality_gap
    from nicu_arm.simulator.spec import (
        SERVOS,
        SIM_SCHEME,
        Physics,
        Servo,
        SimSpec,
        is_sim_port,
        parse_voltage,
    )
    from nicu_arm.simulator.world import PyBulletWorld

_HOMES = {
    "CameraIntrinsics": "camera",
    "ImageDegradation": "camera",
    "SimulatedCamera": "camera",
    "SimPort": "hardware",
    "VirtualHardware": "hardware",
    "build_kinematic_bus": "hardware",
    "build_virtual_hardware": "hardware",
    "create_simulator": "hardware",
    "create_virtual_hardware": "hardware",
    "open_sim_port": "hardware",
    "open_simulator": "hardware",
    "DCMotorJoint": "motor",
    "PyBulletJoint": "motor",
    "SimulatedPerson": "person",
    "CameraView": "pictures",
    "camera_image": "pictures",
    "render_png": "pictures",
    "render_pose": "pictures",
    "render_world": "pictures",
    "RealityGap": "reality_gap",
    "parse_reality_gap": "reality_gap",
    "SERVOS": "spec",
    "SIM_SCHEME": "spec",
    "Physics": "spec",
    "Servo": "spec",
    "SimSpec": "spec",
    "is_sim_port": "spec",
    "parse_voltage": "spec",
    "PyBulletWorld": "world",
}

__all__ = [
    "SERVOS",
    "SIM_SCHEME",
    "CameraIntrinsics",
    "CameraView",
    "DCMotorJoint",
    "ImageDegradation",
    "Physics",
    "PyBulletJoint",
    "PyBulletWorld",
    "RealityGap",
    "Servo",
    "SimPort",
    "SimSpec",
    "SimulatedCamera",
    "SimulatedPerson",
    "VirtualHardware",
    "build_kinematic_bus",
    "build_virtual_hardware",
    "camera_image",
    "create_simulator",
    "create_virtual_hardware",
    "is_sim_port",
    "open_sim_port",
    "open_simulator",
    "parse_reality_gap",
    "parse_voltage",
    "render_png",
    "render_pose",
    "render_world",
]


def __getattr__(name: str) -> Any:
    """Load ``name`` from its module on first use (PEP 562)."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{home}"), name)

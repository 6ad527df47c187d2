"""Hand sensors: where the hand is, in metres in the robot's base frame (the URDF root link).

A sensor is asked after every move, with the measured joint angles (radians, robot config
order). :class:`KinematicHandSensor` computes the hand from them with the URDF's forward
kinematics: all a real arm without a camera can know. :class:`WorldHandSensor` asks the
simulator for the truth (the hand link where the simulated world has it).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from nicu_arm.kinematics import HandKinematics

__all__ = ["HandSensor", "KinematicHandSensor", "TruthSource", "WorldHandSensor"]


class HandSensor(Protocol):
    """Senses the hand position (metres, robot base frame) given the measured joint angles."""

    def hand_position(self, joints: np.ndarray) -> np.ndarray: ...


class KinematicHandSensor(HandKinematics):
    """Hand position by forward kinematics of the measured joints (radians, robot config
    order): :class:`~nicu_arm.kinematics.HandKinematics` as a sensor."""


class TruthSource(Protocol):
    """Something that knows where the hand really is (the simulator)."""

    def hand_position(self) -> np.ndarray: ...


class WorldHandSensor:
    """Hand position from the simulator's ground truth; the measured joints are not used."""

    def __init__(self, truth: TruthSource) -> None:
        self._truth = truth

    def hand_position(self, joints: np.ndarray) -> np.ndarray:
        return self._truth.hand_position()

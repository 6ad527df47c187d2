"""What reaches the servos: never a goal outside the limits; the same commands, the same arm."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hal import protocol1, protocol2
from hal.control_table import control_table
from hal.packet_stream import PacketStream
from hal.virtual.bus import VirtualBus
from nicu_arm.backends import Session, open_session
from nicu_arm.errors import NicuArmError
from nicu_arm.robot_config import load_robot


class GoalSpy:
    """Records every Goal Position a packet on the virtual bus carries: {servo ID: [ticks]}
    (WRITE and SYNC_WRITE, Protocol 1.0 or 2.0 as the bus speaks)."""

    def __init__(self, bus: VirtualBus, goal_address: int, goal_size: int) -> None:
        self.goals: dict[int, list[int]] = {}
        self._protocol = bus.protocol
        self._parser: PacketStream = (
            protocol2.InstructionParser() if bus.protocol == 2.0 else protocol1.InstructionParser()
        )
        self._address, self._size = goal_address, goal_size
        original = bus.write

        def write(data: bytes, baudrate: int) -> None:
            for parsed in self._parser.feed(bytes(data)):
                self._record(
                    parsed.packet.instruction, parsed.packet.servo_id, parsed.packet.params
                )
            original(data, baudrate)

        bus.write = write  # type: ignore[method-assign]

    def _record(self, instruction: int, servo_id: int, params: bytes) -> None:
        width = 2 if self._protocol == 2.0 else 1  # bytes of the address field
        if int.from_bytes(params[:width], "little") != self._address or len(params) < width:
            return
        if instruction == protocol1.WRITE:  # the same code on both protocols
            value = int.from_bytes(params[width : width + self._size], "little", signed=True)
            self.goals.setdefault(servo_id, []).append(value)
        elif instruction == protocol1.SYNC_WRITE and self._protocol == 1.0:
            size = params[1]
            for start in range(2, len(params), size + 1):
                servo = params[start]
                value = int.from_bytes(params[start + 1 : start + 1 + size], "little")
                self.goals.setdefault(servo, []).append(value)
        elif instruction == protocol2.SYNC_WRITE and self._protocol == 2.0:
            for entry in protocol2.sync_write_entries(params) or ():
                value = int.from_bytes(entry.data, "little", signed=True)
                self.goals.setdefault(entry.servo_id, []).append(value)


@pytest.fixture(scope="module", params=["nicu", "nicu-mx2"])
def spied_session(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[tuple[Session, GoalSpy]]:
    monkeypatch = pytest.MonkeyPatch()
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path_factory.mktemp("home")))
    robot = load_robot(request.param)
    goal = control_table(robot.joints[0].model)["goal_position"]
    with open_session(robot, f"sim:{robot.name}") as session:
        assert session.simulator is not None
        yield session, GoalSpy(session.simulator.bus, goal.address, goal.size)
    monkeypatch.undo()


angles = st.one_of(
    st.floats(-math.pi, math.pi),
    st.sampled_from([math.nan, math.inf, -math.inf, 3.0, -3.0]),
)


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    commands=st.lists(
        st.tuples(
            st.lists(angles, min_size=6, max_size=6), st.sampled_from(["reject", "saturate"])
        ),
        min_size=1,
        max_size=4,
    )
)
def test_no_goal_outside_the_limits_ever_reaches_a_servo(
    spied_session: tuple[Session, GoalSpy], commands: list[tuple[list[float], str]]
) -> None:
    session, spy = spied_session
    arm = session.arm
    for target, mode in commands:
        # rejected (limits, collision) or stopped is fine, as long as nothing unsafe was sent
        with contextlib.suppress(NicuArmError):
            arm.move(np.array(target), limits=mode)  # type: ignore[arg-type]
    robot = arm.robot
    for joint, (low, high) in zip(robot.joints, arm.policy.limits, strict=True):
        calibration = session.calibration.joint(joint.name)
        ends = sorted((calibration.to_ticks(low), calibration.to_ticks(high)))
        for ticks in spy.goals.get(joint.servo_id, []):
            assert ends[0] <= ticks <= ends[1], (joint.name, ticks, ends)


def test_the_spy_sees_the_goals_of_a_move(spied_session: tuple[Session, GoalSpy]) -> None:
    session, spy = spied_session
    robot = session.arm.robot
    before = {sid: len(goals) for sid, goals in spy.goals.items()}
    session.arm.move(np.array([robot.home[j.name] for j in robot.joints]))
    for joint in robot.joints:
        assert len(spy.goals.get(joint.servo_id, [])) > before.get(joint.servo_id, 0)


def trajectory(home: Path) -> list[np.ndarray]:
    monkeypatch = pytest.MonkeyPatch()
    monkeypatch.setenv("NICU_ARM_HOME", str(home))
    robot = load_robot("nicu")
    rng = np.random.default_rng(42)
    states = []
    with open_session(robot, f"sim:{robot.name}") as session:
        limits = session.arm.policy.limits
        for _ in range(5):
            result = session.arm.move(rng.uniform(limits[:, 0], limits[:, 1]), limits="saturate")
            states.append(np.concatenate([result.joints, result.position]))
    monkeypatch.undo()
    return states


def test_same_commands_give_bit_identical_arms(tmp_path: Path) -> None:
    first = trajectory(tmp_path / "a")
    second = trajectory(tmp_path / "b")
    for a, b in zip(first, second, strict=True):
        assert np.array_equal(a, b)

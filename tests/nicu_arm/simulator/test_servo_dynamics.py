"""Servo firmware dynamics on the simulated clock: overload of a blocked joint, heat, voltage.

One firmware runs both layouts: the same dynamics on Protocol 1.0 (MX-64: Torque Limit, Present
Load, shutdown by a zero Torque Limit until one is written) and 2.0 (XM430-W350: Goal PWM and
Current Limit, Present Current, shutdown by Torque Enable off with Hardware Error Status latched
and the alert bit until REBOOT). Seen through the real dynamixel_sdk of each protocol over
hal.ports.VirtualPortHandler.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from dynamixel_sdk import COMM_SUCCESS, PacketHandler
from protocols import over_protocols
from pushing_joint import PushingJoint

from hal.control_table import ControlTable, control_table
from hal.register_roles import RegisterRoles, roles_for
from hal.units import encode_signed_magnitude
from hal.virtual import KinematicJoint, KinematicWorld, VirtualBus, VirtualServo
from hal.virtual.joint_model import DriveCommand
from hal.virtual.port import VirtualPortHandler
from hal.virtual.thermal import ThermalModel

BAUD = 1_000_000
TORQUE_ENABLE, GOAL_POSITION, TORQUE_LIMIT, PRESENT_LOAD = 24, 30, 34, 40
PRESENT_VOLTAGE, PRESENT_TEMPERATURE = 42, 43
VOLTAGE, OVERHEAT, OVERLOAD = 0x01, 0x04, 0x20  # error bits (1.0), Hardware Error Status (2.0)
CW = 0x400  # direction bit of Present Load
ALERT = 0x80  # the 2.0 status packet's hardware alert bit

ph = PacketHandler(1.0)


def _sign_magnitude(units: int) -> int:
    return encode_signed_magnitude(abs(units), units < 0)


def _twos_complement16(units: int) -> int:
    return units & 0xFFFF


@dataclass(frozen=True)
class Layout:
    """One protocol's servo in these tests and how it reports a shutdown."""

    model: str
    encode_load: Callable[[int], int]
    """Present Load / Current as the SDK reads it of signed load units (CCW positive)."""
    latched: Callable[[int], int]
    """The error field of every status packet while a shutdown of that cause is latched."""

    @property
    def table(self) -> ControlTable:
        return control_table(self.model)

    @property
    def roles(self) -> RegisterRoles:
        return roles_for(self.table)

    @property
    def ph(self) -> Any:
        return PacketHandler(self.table.protocol)

    def read(self, port: VirtualPortHandler, name: str) -> tuple[int, int, int]:
        """(value, result, error) of a READ of register ``name`` of servo 1."""
        register = self.table[name]
        reader = getattr(self.ph, f"read{register.size}ByteTxRx")
        value, result, error = reader(port, 1, register.address)
        return value, result, error

    def write(self, port: VirtualPortHandler, name: str, value: int) -> tuple[int, int]:
        """(result, error) of a WRITE of ``value`` to register ``name`` of servo 1."""
        register = self.table[name]
        writer = getattr(self.ph, f"write{register.size}ByteTxRx")
        result, error = writer(port, 1, register.address, value)
        return result, error

    def assert_load(self, port: VirtualPortHandler, units: int, error: int = 0) -> None:
        """Servo 1 reports ``units`` signed load units (CCW positive) with ``error``."""
        expected = (self.encode_load(units), COMM_SUCCESS, error)
        assert self.read(port, self.roles.present_load) == expected

    def assert_shut_down(self, port: VirtualPortHandler, cause: int) -> None:
        """Servo 1 has shut down for ``cause`` (1.0: Torque Limit 0; 2.0: Torque Enable 0)."""
        flag = self.latched(cause)
        if self.table.protocol == 1.0:
            assert self.read(port, "torque_limit") == (0, COMM_SUCCESS, flag)
        else:
            assert self.read(port, "torque_enable") == (0, COMM_SUCCESS, flag)
            assert self.read(port, "hardware_error_status") == (cause, COMM_SUCCESS, flag)


LAYOUTS = {
    1.0: Layout("MX-64", _sign_magnitude, lambda cause: cause),
    2.0: Layout("XM430-W350", _twos_complement16, lambda cause: ALERT),
}


def make_port(servo: VirtualServo) -> VirtualPortHandler:
    port = VirtualPortHandler(VirtualBus([servo]))
    assert port.openPort() and port.setBaudRate(BAUD)
    return port


def pushing_servo(
    reaches_goal: bool = False,
    overrides: dict[str, int] | None = None,
    overload_time: float = 1.0,
    thermal: ThermalModel | None = None,
    protocol: float = 1.0,
) -> tuple[VirtualServo, VirtualPortHandler]:
    """A servo of ``protocol``'s layout on a PushingJoint, torque on and heading for tick 3000."""
    layout = LAYOUTS[protocol]
    servo = VirtualServo(
        layout.model,
        servo_id=1,
        baudrate=BAUD,
        joint=PushingJoint(reaches_goal),
        overrides=overrides,
        thermal=thermal,
        overload_time=overload_time,
    )
    port = make_port(servo)
    assert layout.write(port, "goal_position", 3000) == (COMM_SUCCESS, 0)
    assert layout.write(port, "torque_enable", 1) == (COMM_SUCCESS, 0)
    return servo, port


# -- overload ---------------------------------------------------------------------------------


@over_protocols
def test_a_blocked_joint_shows_load_at_the_torque_cap_then_overloads_and_shuts_down(
    protocol: float,
) -> None:
    layout = LAYOUTS[protocol]
    _, port = pushing_servo(protocol=protocol)
    port.bus.wait(0.9)
    full_load = -layout.roles.load_units_at_stall  # clockwise, at the whole stall torque
    layout.assert_load(port, full_load)
    port.bus.wait(0.2)  # stalled for more than DEFAULT_OVERLOAD_TIME_S = 1.0 s
    layout.assert_shut_down(port, OVERLOAD)
    # The shutdown drops the load, but the overload stays latched in every status packet.
    port.bus.wait(5.0)
    latched = layout.latched(OVERLOAD)
    layout.assert_load(port, 0, latched)
    assert layout.ph.ping(port, 1) == (layout.table.model_number, COMM_SUCCESS, latched)


@over_protocols
def test_a_lower_torque_cap_lowers_the_load_at_stall(protocol: float) -> None:
    layout, roles = LAYOUTS[protocol], LAYOUTS[protocol].roles
    _, port = pushing_servo(protocol=protocol)
    half = roles.torque_full_scale // 2
    assert layout.write(port, roles.torque_cap, half) == (COMM_SUCCESS, 0)
    port.bus.wait(0.5)
    expected = round(-roles.load_units_at_stall * half / roles.torque_full_scale)
    layout.assert_load(port, expected)


def test_writing_a_torque_limit_clears_the_overload_and_rearms_the_detector() -> None:
    """Protocol 1.0: a Torque Limit write recovers from the shutdown (2.0 needs a REBOOT)."""
    _, port = pushing_servo()
    port.bus.wait(1.1)
    assert ph.read2ByteTxRx(port, 1, TORQUE_LIMIT) == (0, COMM_SUCCESS, OVERLOAD)
    assert ph.write2ByteTxRx(port, 1, TORQUE_LIMIT, 512) == (COMM_SUCCESS, 0)
    port.bus.wait(0.9)  # still blocked, at the new, lower cap
    assert ph.read2ByteTxRx(port, 1, PRESENT_LOAD) == (500 | CW, COMM_SUCCESS, 0)
    port.bus.wait(0.2)
    assert ph.read2ByteTxRx(port, 1, TORQUE_LIMIT) == (0, COMM_SUCCESS, OVERLOAD)


def test_a_reboot_clears_the_latched_overload() -> None:
    """Protocol 2.0: Hardware Error Status holds the cause until REBOOT."""
    layout = LAYOUTS[2.0]
    _, port = pushing_servo(protocol=2.0)
    port.bus.wait(1.1)
    layout.assert_shut_down(port, OVERLOAD)
    assert layout.ph.reboot(port, 1) == (COMM_SUCCESS, ALERT)
    assert layout.read(port, "hardware_error_status") == (0, COMM_SUCCESS, 0)


def test_current_limit_caps_the_torque_too() -> None:
    """Protocol 2.0, current-reporting models: Current Limit (EEPROM) caps the torque."""
    layout = LAYOUTS[2.0]
    at_stall = layout.roles.load_units_at_stall  # 1193: the Current Limit's maximum
    _, port = pushing_servo(protocol=2.0)
    assert layout.write(port, "torque_enable", 0) == (COMM_SUCCESS, 0)
    assert layout.write(port, "current_limit", at_stall // 4) == (COMM_SUCCESS, 0)
    assert layout.write(port, "torque_enable", 1) == (COMM_SUCCESS, 0)
    port.bus.wait(0.5)
    layout.assert_load(port, -(at_stall // 4))


def test_overload_outside_the_shutdown_mask_is_reported_but_keeps_the_torque() -> None:
    _, port = pushing_servo(overrides={"shutdown": OVERHEAT})
    port.bus.wait(1.1)
    assert ph.read2ByteTxRx(port, 1, TORQUE_LIMIT) == (1023, COMM_SUCCESS, OVERLOAD)
    assert ph.read2ByteTxRx(port, 1, PRESENT_LOAD) == (1000 | CW, COMM_SUCCESS, OVERLOAD)


def test_the_hold_time_is_configurable_and_a_short_stall_is_forgiven() -> None:
    servo, port = pushing_servo(overload_time=0.3)
    port.bus.wait(0.2)
    assert ph.write1ByteTxRx(port, 1, TORQUE_ENABLE, 0) == (COMM_SUCCESS, 0)  # limp: not stalled
    assert ph.write1ByteTxRx(port, 1, TORQUE_ENABLE, 1) == (COMM_SUCCESS, 0)
    port.bus.wait(0.2)  # 0.2 s + 0.2 s, but not in one stall
    assert ph.ping(port, 1)[2] == 0
    port.bus.wait(0.2)
    assert ph.ping(port, 1)[2] == OVERLOAD
    assert servo.register_value("torque_limit") == 0


def test_a_loaded_joint_that_reaches_its_goal_does_not_overload() -> None:
    _, port = pushing_servo(reaches_goal=True)
    port.bus.wait(10.0)
    assert ph.read2ByteTxRx(port, 1, PRESENT_LOAD) == (1000 | CW, COMM_SUCCESS, 0)


def test_explicit_overload_injection_still_latches_until_torque_limit_is_written() -> None:
    servo = VirtualServo("MX-64", servo_id=1, baudrate=BAUD)
    port = make_port(servo)
    servo.set_overload(True)
    port.bus.wait(1.0)
    assert ph.read2ByteTxRx(port, 1, TORQUE_LIMIT) == (0, COMM_SUCCESS, OVERLOAD)
    assert ph.write2ByteTxRx(port, 1, TORQUE_LIMIT, 1023) == (COMM_SUCCESS, 0)
    assert ph.read2ByteTxRx(port, 1, TORQUE_LIMIT) == (1023, COMM_SUCCESS, 0)


def test_an_unloaded_kinematic_joint_neither_overloads_nor_heats() -> None:
    joint = KinematicJoint(control_table("MX-64").physical, initial_angle=math.pi)
    servo = VirtualServo("MX-64", servo_id=1, baudrate=BAUD, joint=joint)
    port = VirtualPortHandler(VirtualBus([servo], KinematicWorld([joint])))
    assert port.openPort() and port.setBaudRate(BAUD)
    assert ph.write1ByteTxRx(port, 1, TORQUE_ENABLE, 1) == (COMM_SUCCESS, 0)
    assert ph.write2ByteTxRx(port, 1, GOAL_POSITION, 4000) == (COMM_SUCCESS, 0)
    port.bus.wait(60.0)
    assert ph.read1ByteTxRx(port, 1, PRESENT_TEMPERATURE) == (30, COMM_SUCCESS, 0)


# -- heat -------------------------------------------------------------------------------------


@over_protocols
def test_sustained_load_heats_the_servo_until_it_overheats_and_shuts_down(
    protocol: float,
) -> None:
    layout = LAYOUTS[protocol]
    servo, port = pushing_servo(reaches_goal=True, protocol=protocol)
    temperatures = []
    for _ in range(24):  # 2 minutes, polled every 5 s
        port.bus.wait(5.0)
        temperature, result, error = layout.read(port, "present_temperature")
        assert (result, error) == (COMM_SUCCESS, 0)
        temperatures.append(temperature)
    assert temperatures == sorted(temperatures) and temperatures[0] > 30
    # Held at stall: T(t) = 30 + 100 * (1 - exp(-t / 180 s)) degC, above 80 after ~125 s.
    assert temperatures[11] == round(30 + 100 * (1 - math.exp(-60 / 180)))
    port.bus.wait(10.0)
    temperature, result, error = layout.read(port, "present_temperature")
    expected = round(30 + 100 * (1 - math.exp(-130 / 180)))
    assert (temperature, error) == (expected, layout.latched(OVERHEAT))
    layout.assert_shut_down(port, OVERHEAT)  # the default Shutdown mask
    if protocol == 1.0:
        assert servo.register_value("torque_limit") == 0
        # Limp, it cools toward ambient; once below the limit a Torque Limit write sticks again.
        port.bus.wait(30.0)
        assert ph.write2ByteTxRx(port, 1, TORQUE_LIMIT, 1023) == (COMM_SUCCESS, 0)
        assert servo.register_value("torque_limit") == 1023
    else:
        assert servo.register_value("torque_enable") == 0
        port.bus.wait(60.0)  # limp, it cools; the latch holds until a reboot
        layout.assert_shut_down(port, OVERHEAT)
        assert layout.ph.reboot(port, 1)[0] == COMM_SUCCESS
        assert layout.write(port, "torque_enable", 1) == (COMM_SUCCESS, 0)


def test_ambient_and_model_parameters_are_configurable() -> None:
    thermal = ThermalModel(ambient_c=20.0, time_constant_s=10.0, rise_at_stall_c=50.0)
    servo, port = pushing_servo(reaches_goal=True, thermal=thermal)
    assert servo.register_value("present_temperature") == 20
    port.bus.wait(100.0)  # ten time constants: settled
    assert ph.read1ByteTxRx(port, 1, PRESENT_TEMPERATURE) == (70, COMM_SUCCESS, 0)


def test_set_temperature_is_a_starting_point_for_the_model() -> None:
    servo = VirtualServo("MX-28", servo_id=1, baudrate=BAUD)
    port = make_port(servo)
    servo.set_temperature(90)
    assert ph.read1ByteTxRx(port, 1, PRESENT_TEMPERATURE) == (90, COMM_SUCCESS, OVERHEAT)
    port.bus.wait(180.0)  # one time constant: 30 + 60 / e
    assert servo.temperature == pytest.approx(30 + 60 / math.e, abs=0.01)
    assert ph.read1ByteTxRx(port, 1, PRESENT_TEMPERATURE) == (52, COMM_SUCCESS, 0)


def test_thermal_steps_compose_exactly() -> None:
    model = ThermalModel()
    once = model.step(40.0, 0.5, 30.0)
    twice = model.step(model.step(40.0, 0.5, 10.0), 0.5, 20.0)
    assert once == pytest.approx(twice)
    assert model.step(40.0, 0.5, 1e6) == pytest.approx(model.steady_state(0.5)) == 55.0
    with pytest.raises(ValueError, match="time_constant_s"):
        ThermalModel(time_constant_s=0.0)


# -- supply voltage ---------------------------------------------------------------------------


def test_a_sagging_supply_sets_the_input_voltage_bit_on_every_servo() -> None:
    servos = [VirtualServo("MX-64", servo_id=i, baudrate=BAUD) for i in (1, 2)]
    port = VirtualPortHandler(VirtualBus(servos))
    assert port.openPort() and port.setBaudRate(BAUD)
    port.bus.set_supply_voltage(5.5)  # below Min Voltage Limit (6.0 V)
    for servo_id in (1, 2):
        assert ph.read1ByteTxRx(port, servo_id, PRESENT_VOLTAGE) == (55, COMM_SUCCESS, VOLTAGE)
        # Input Voltage is not in the default Shutdown mask: the torque stays.
        assert ph.read2ByteTxRx(port, servo_id, TORQUE_LIMIT) == (1023, COMM_SUCCESS, VOLTAGE)
    port.bus.set_supply_voltage(11.1)
    assert ph.read1ByteTxRx(port, 2, PRESENT_VOLTAGE) == (111, COMM_SUCCESS, 0)
    assert [servo.supply_voltage for servo in servos] == [pytest.approx(11.1)] * 2


# -- with the PyBullet world ------------------------------------------------------------------

ONE_LINK = """<?xml version="1.0"?>
<robot name="one_link">
  <link name="base_link">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
    <collision><origin xyz="0.1 0 0"/><geometry><box size="0.2 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="base_link"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="6" velocity="6.6"/><dynamics damping="0.1"/>
  </joint>
</robot>
"""


def test_a_pybullet_joint_blocked_by_an_obstacle_overloads(tmp_path: Path) -> None:
    physics_module = pytest.importorskip("nicu_arm.simulator.world")
    urdf = tmp_path / "one_link.urdf"
    urdf.write_text(ONE_LINK)
    with physics_module.PyBulletWorld(urdf) as world:
        joint = world.add_joint("yaw", 1, 2048, control_table("MX-64").physical, math.pi)
        # A post in the arm's way at 0.5 rad, 0.15 m out; the arm turns about z (no gravity load).
        world.add_obstacle((0.15 * math.cos(0.5), 0.15 * math.sin(0.5), 0.0), (0.01, 0.01, 0.05))
        servo = VirtualServo("MX-64", servo_id=1, baudrate=BAUD, joint=joint)
        port = VirtualPortHandler(VirtualBus([servo], world))
        assert port.openPort() and port.setBaudRate(BAUD)
        assert ph.write1ByteTxRx(port, 1, TORQUE_ENABLE, 1) == (COMM_SUCCESS, 0)
        assert ph.write2ByteTxRx(port, 1, GOAL_POSITION, 2048 + 521) == (COMM_SUCCESS, 0)  # 0.8 rad
        port.bus.wait(0.5)  # against the post after ~0.1 s, pushing with all it has
        load, result, error = ph.read2ByteTxRx(port, 1, PRESENT_LOAD)
        assert (result, error) == (COMM_SUCCESS, 0) and load & 0x3FF >= 950
        port.bus.wait(1.0)
        assert ph.read2ByteTxRx(port, 1, TORQUE_LIMIT) == (0, COMM_SUCCESS, OVERLOAD)


class RecordingJoint(KinematicJoint):
    """A kinematic joint that shows the drive it runs and keeps every command it was given."""

    def __init__(self) -> None:
        super().__init__(control_table("MX-64").physical, initial_angle=math.pi)
        self.commands: list[DriveCommand] = []

    @property
    def drive(self) -> DriveCommand:
        return self._drive

    def command(self, drive: DriveCommand) -> None:
        self.commands.append(drive)
        super().command(drive)


def test_each_write_of_drive_registers_sends_the_whole_drive_command() -> None:
    joint = RecordingJoint()
    servo = VirtualServo("MX-64", servo_id=1, baudrate=BAUD, joint=joint)
    port = make_port(servo)
    moving_speed = control_table("MX-64")["moving_speed"].address
    writes = [
        (TORQUE_ENABLE, [1]),
        (GOAL_POSITION, [0x00, 0x09]),  # 2304: only the goal changes
        (GOAL_POSITION, [0x00, 0x09]),  # unchanged: nothing is sent
        (moving_speed, [100, 0]),
        (GOAL_POSITION, [0x00, 0x0A]),
        (TORQUE_LIMIT, [0, 2]),
    ]
    for address, data in writes:
        assert ph.writeTxRx(port, 1, address, len(data), data)[0] == COMM_SUCCESS
    *_, enabled, first_goal, speed, second_goal, limit = joint.commands
    assert enabled.torque_enabled and first_goal.torque_enabled
    assert first_goal == enabled._replace(goal_angle=2304 * 2 * math.pi / 4096)
    assert speed == first_goal._replace(max_speed=speed.max_speed) != first_goal
    assert second_goal == speed._replace(goal_angle=2560 * 2 * math.pi / 4096)
    assert limit == second_goal._replace(max_torque=limit.max_torque)
    assert limit.max_torque == pytest.approx(second_goal.max_torque * 512 / 1023)
    assert len(joint.commands) == 6  # power-on and the five writes that changed something

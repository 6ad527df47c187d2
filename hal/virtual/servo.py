"""A virtual Dynamixel servo (Protocol 1.0 or 2.0): memory image, firmware, instruction dispatch.

A :class:`VirtualServo` is three parts, each in its own module with the rules it follows:

- :mod:`hal.virtual.memory`: the control table's memory image (``firmware_config/
  control_tables``): which reads and writes the firmware takes (range and angle-limit rules,
  Lock, EEPROM and RAM);
- :mod:`hal.virtual.firmware`: the dynamics, the same for every protocol: the drive command to
  the joint, Present values from the shaft, conditions, overload, heat, the Shutdown mask, power;
- :mod:`hal.virtual.protocol1_dispatch` or :mod:`hal.virtual.protocol2_dispatch`, chosen by the
  control table's protocol: what each instruction does and answers (Status Return Level,
  broadcast, error bits or error field).

The memory image and the firmware know nothing of packets; the firmware finds the registers it
drives and reports through :mod:`hal.register_roles`, so both dispatches sit on the same parts.

Its shaft is a :class:`~hal.virtual.joint_model.JointModel`; without one the shaft stays at tick
2048. A :class:`~hal.virtual.bus.VirtualBus` delivers the packets (:meth:`VirtualServo.handle`),
schedules the replies after :attr:`VirtualServo.return_delay` and steps the firmware's time
(:meth:`VirtualServo.advance`).
"""

from __future__ import annotations

from hal.baud import baudrate_from_register, register_from_baudrate
from hal.control_table import ControlTable, ServoPhysics, control_table
from hal.packet_stream import InstructionPacket, ParsedPacket
from hal.units import volts_from_register
from hal.virtual.firmware import DEFAULT_OVERLOAD_TIME_S, OVERLOAD_TORQUE_FRACTION, Firmware
from hal.virtual.joint_model import JointModel
from hal.virtual.memory import MemoryImage
from hal.virtual.protocol1_dispatch import Protocol1Dispatch
from hal.virtual.protocol2_dispatch import Protocol2Dispatch
from hal.virtual.thermal import ThermalModel

__all__ = [
    "DEFAULT_OVERLOAD_TIME_S",
    "OVERLOAD_TORQUE_FRACTION",
    "VirtualServo",
]


class VirtualServo:
    """One virtual MX servo on a virtual bus.

    ``model`` names a packaged control table ("MX-64", "XM430-W350", ...); ``servo_id`` and
    ``baudrate`` (bps, mapped to the nearest Baud Rate register value) override the factory EEPROM
    values,
    and ``overrides`` sets any register by name (EEPROM ones persist across power cycles, RAM ones
    are applied at every power-on). ``thermal`` is the motor's heat model (its ambient is also the
    power-on temperature); ``overload_time`` the seconds a stall lasts before Overload.
    ``physics`` is the motor behind the registers (default: the model's own): its stall torque
    scales the torque cap and Present Load, its no-load speed caps the speed cap (Moving Speed,
    Profile Velocity).
    """

    def __init__(
        self,
        model: str,
        servo_id: int = 1,
        baudrate: int | None = None,
        joint: JointModel | None = None,
        overrides: dict[str, int] | None = None,
        thermal: ThermalModel | None = None,
        overload_time: float = DEFAULT_OVERLOAD_TIME_S,
        physics: ServoPhysics | None = None,
    ) -> None:
        self.table: ControlTable = control_table(model)
        self.physics: ServoPhysics = physics or self.table.physical
        image = MemoryImage(self.table)
        settings: dict[str, int] = {"id": servo_id}
        if baudrate is not None:
            settings["baud_rate"] = register_from_baudrate(baudrate, self.table.protocol)
        settings.update(overrides or {})
        for name, value in settings.items():
            image.check_fits(name, value)
        image.load_eeprom_defaults()
        for name, value in settings.items():
            if self.table[name].area == "eeprom":
                image.set(name, value)
        self._image = image
        self._memory = image.data
        self._id_at = image.unsigned_at("id", 1)
        self._firmware = Firmware(
            image,
            joint,
            thermal=thermal,
            overload_time=overload_time,
            ram_overrides={n: v for n, v in settings.items() if self.table[n].area == "ram"},
            physics=self.physics,
        )
        dispatch = Protocol2Dispatch if self.table.protocol == 2.0 else Protocol1Dispatch
        self._dispatch: Protocol1Dispatch | Protocol2Dispatch = dispatch(self._firmware)

    # -- properties the bus uses -------------------------------------------------------------

    @property
    def model(self) -> str:
        return self.table.model

    @property
    def protocol(self) -> float:
        """The protocol the servo speaks (its control table's: 1.0 or 2.0)."""
        return self.table.protocol

    @property
    def hardware_error(self) -> int:
        """Hardware Error Status (Protocol 2.0; 0 on 1.0): the conditions latched by a
        shutdown."""
        return self._firmware.hardware_error

    @property
    def servo_id(self) -> int:
        """The current ID register."""
        return self._memory[self._id_at]

    @property
    def baudrate(self) -> int:
        """The bits per second the servo listens and answers at (from the Baud Rate register)."""
        return baudrate_from_register(self._image.get("baud_rate"), self.table.protocol)

    @property
    def return_delay(self) -> float:
        """Seconds between an instruction's last byte and the reply (2 us x Return Delay Time)."""
        return 2e-6 * self._image.get("return_delay_time")

    @property
    def memory(self) -> bytes:
        """A copy of the control-table memory image."""
        return bytes(self._memory)

    @property
    def thermal(self) -> ThermalModel:
        """The motor's heat model."""
        return self._firmware.thermal

    @property
    def overload_time(self) -> float:
        """Seconds (simulated) a stall lasts before the Overload bit is raised."""
        return self._firmware.overload_time

    @property
    def powered(self) -> bool:
        """Whether the servo has power (False after :meth:`power_off`)."""
        return self._firmware.powered

    @property
    def supply_voltage(self) -> float:
        """The supply voltage (V) the servo measures, as Present Voltage reports it."""
        return volts_from_register(self._firmware.voltage_register)

    @property
    def temperature(self) -> float:
        """The motor's temperature (degC, unrounded; Present Temperature is it rounded)."""
        return self._firmware.temperature

    def register_value(self, name: str) -> int:
        """The value of register ``name`` now (Present values refreshed from the joint)."""
        self.table[name]  # KeyError naming the known registers
        self._firmware.refresh_present()
        return self._image.get(name)

    # -- conditions from Python (physics, fault injection) -----------------------------------

    def set_supply_voltage(self, volts: float) -> None:
        """Set the supply voltage (V); outside the voltage limits raises the Input Voltage bit."""
        self._firmware.set_supply_voltage(volts)

    def set_temperature(self, celsius: float) -> None:
        """Set the internal temperature (degC); above Temperature Limit: Overheating bit.

        The thermal model goes on from this temperature (a hot servo cools toward ambient).
        """
        self._firmware.set_temperature(celsius)

    def set_overload(self, overloaded: bool) -> None:
        """Set or clear the overload latch (Overload bit), as if the firmware had detected it."""
        self._firmware.set_overload(overloaded)

    def condition_bits(self) -> int:
        """Error bits of the conditions active now (input voltage, overheating, overload)."""
        return self._firmware.condition_bits()

    # -- simulated time, power, packets ------------------------------------------------------

    def advance(self, seconds: float) -> None:
        """Let ``seconds`` of simulated time pass: overload detection and heating
        (:meth:`Firmware.advance <hal.virtual.firmware.Firmware.advance>`)."""
        self._firmware.advance(seconds)

    def power_off(self) -> None:
        """Cut the power (an unplugged cable): the servo neither executes nor answers anything,
        its motor goes limp, and RAM is lost until :meth:`power_cycle` powers it on again."""
        self._firmware.power_off()

    def power_cycle(self) -> None:
        """Switch the servo off and on: RAM back to power-on values, EEPROM kept."""
        self._firmware.power_cycle()

    def factory_reset(self) -> None:
        """Restore every EEPROM value (ID 1 and the factory baud rate included), then power
        on."""
        self._firmware.factory_reset()

    def handle(self, packet: ParsedPacket | InstructionPacket, now: float) -> bytes | None:
        """Execute an instruction packet received at simulated time ``now`` (s).

        Returns the status packet's bytes, or None when the servo stays silent (another ID,
        broadcast, Status Return Level, no power). Never raises for any packet content.
        """
        return self._dispatch.handle(packet, now)

"""The memory image of a virtual servo: its control table's bytes, read and write rules.

A :class:`MemoryImage` holds one byte per control-table address (``firmware_config/
control_tables``), little-endian registers, signed ones as two's complement. It knows which bytes
belong to a register and which writes the firmware takes; it knows nothing of packets (the
instruction dispatch of a protocol turns its verdicts into error bits) nor of the shaft (the
firmware, :mod:`hal.virtual.firmware`, keeps the Present values up to date).

Reads (:meth:`MemoryImage.readable`) are refused when ``length`` is 0, when ``address`` belongs
to no register (a gap such as 52..67, 68..72 on the MX-28, or past the table's end), or when
``address + length`` lies past the table's end. Otherwise a read may start or end inside a
register and may span reserved bytes (such as 45 between Registered and Moving), which read as 0.

Writes (:meth:`MemoryImage.check_write`) are refused, and change nothing, when there is no data,
or the data covers a byte that belongs to no register or starts or ends inside a register
(:attr:`WriteCheck.NO_REGISTER`), covers a read-only register (:attr:`WriteCheck.READ_ONLY`),
gives a register a value outside its ``valid_range``, signed registers decoded as two's
complement (:attr:`WriteCheck.OUT_OF_RANGE`), or covers an EEPROM register while the EEPROM is
locked (:attr:`WriteCheck.LOCKED`): on Protocol 1.0 while Lock = 1 (and Lock = 0 cannot be
written then), on Protocol 2.0 while Torque Enable = 1 (a write that turns the torque off in the
same data still finds it on). A Goal Position outside the goal limits
(:class:`~hal.register_roles.RegisterRoles`: CW / CCW Angle Limit in joint mode, not wheel mode
0/0 nor multi-turn 4095/4095, on 1.0; Min / Max Position Limit in Operating Mode 3 on 2.0), using
the limits written in the same data if any, is :attr:`WriteCheck.ANGLE_LIMIT`. Checks run in
that order, the first failing one gives the verdict. Writes are atomic: all or nothing.

A REG_WRITE's data waits in :attr:`MemoryImage.registered` until ACTION; like RAM, it is lost at
power-on (:meth:`MemoryImage.load_ram_defaults`).
"""

from __future__ import annotations

import enum

from hal.control_table import ControlTable, Register
from hal.register_roles import POSITION_MODE, roles_for

__all__ = ["MemoryImage", "WriteCheck"]

_FREE_RUNNING = ((0, 0), (4095, 4095))  # (CW, CCW Angle Limit) of wheel and multi-turn mode


class WriteCheck(enum.IntEnum):
    """The verdict on a write: ``OK`` (0) or why the firmware refuses it."""

    OK = 0
    NO_REGISTER = 1
    """No data, a byte of no register, or half a register."""
    READ_ONLY = 2
    """A read-only register."""
    OUT_OF_RANGE = 3
    """A value outside its register's valid range."""
    LOCKED = 4
    """An EEPROM register (or Lock = 0) while the EEPROM is locked."""
    ANGLE_LIMIT = 5
    """Goal Position outside the goal limits (CW/CCW Angle Limit, Min/Max Position Limit)."""


class MemoryImage:
    """The control-table memory of one servo of ``table``'s model (see the module docstring).

    All bytes start at 0; :meth:`load_eeprom_defaults` and :meth:`load_ram_defaults` give them the
    table's initial values. :attr:`data` is the image itself, for the firmware's hot paths.
    """

    def __init__(self, table: ControlTable) -> None:
        self.table = table
        self.size = table.size
        self.data = bytearray(table.size)
        """The bytes, address 0 first."""
        self._roles = roles_for(table)
        self._torque_enable_at = table["torque_enable"].address
        self._lock_at = table["lock"].address if "lock" in table else None
        self.registered: tuple[int, bytes] | None = None
        """A REG_WRITE waiting for ACTION: (address, data), already checked."""
        # name -> (address, end, signed): the hot path decodes registers without table look-ups
        self._slots: dict[str, tuple[int, int, bool]] = {
            r.name: (r.address, r.end, r.signed) for r in table.registers
        }
        self._covered = bytearray(table.size)
        for register in table.registers:
            self._covered[register.address : register.end] = b"\x01" * register.size
        self._blocks: dict[tuple[int, int], list[Register] | None] = {}  # (address, length) ->
        self._block_names: dict[tuple[int, int], frozenset[str]] = {}

    # -- registers by name -------------------------------------------------------------------

    def get(self, name: str) -> int:
        """The value of register ``name`` (signed registers decoded)."""
        address, end, signed = self._slots[name]
        if end - address == 1:
            value = self.data[address]
            return value - 256 if signed and value > 127 else value
        return int.from_bytes(self.data[address:end], "little", signed=signed)

    def set(self, name: str, value: int) -> None:
        """Store ``value`` in register ``name``, unchecked (the firmware's own writes)."""
        address, end, signed = self._slots[name]
        self.data[address:end] = value.to_bytes(end - address, "little", signed=signed)

    def unsigned_at(self, name: str, size: int) -> int:
        """The address of register ``name``, which must be unsigned and ``size`` bytes long."""
        address, end, signed = self._slots[name]
        if end - address != size or signed:
            raise ValueError(f"{self.table.model}: {name} is not an unsigned {size}-byte register")
        return address

    def check_fits(self, name: str, value: int) -> None:
        """Raise ``ValueError`` unless ``value`` fits register ``name``'s bytes."""
        register = self.table[name]
        try:
            value.to_bytes(register.size, "little", signed=register.signed)
        except OverflowError:
            raise ValueError(
                f"{register.name} holds {register.size} byte(s); {value} does not fit"
            ) from None

    def load_eeprom_defaults(self) -> None:
        """Every EEPROM register to its factory value (ID 1 and Baud Rate 34 on the MX)."""
        for register in self.table.registers:
            if register.area == "eeprom":
                self.set(register.name, register.initial or 0)

    def load_ram_defaults(self) -> None:
        """Every RAM register to its power-on value; no REG_WRITE waits any more."""
        for register in self.table.registers:
            if register.area == "ram":
                self.set(register.name, register.initial or 0)
        self.registered = None

    # -- reads and writes by address ---------------------------------------------------------

    def readable(self, address: int, length: int) -> bool:
        """Whether the firmware takes a read of ``length`` bytes from ``address`` (then they are
        ``data[address : address + length]``, once the firmware has refreshed them)."""
        return length > 0 and address + length <= self.size and self._covered[address] == 1

    def check_write(self, address: int, data: bytes) -> WriteCheck:
        """Whether the firmware takes a write of ``data`` at ``address`` (nothing is changed)."""
        registers = self.registers_in(address, len(data)) if data else None
        if registers is None:
            return WriteCheck.NO_REGISTER
        values: dict[str, int] = {}
        for register in registers:
            raw = data[register.address - address : register.end - address]
            values[register.name] = int.from_bytes(raw, "little", signed=register.signed)
        if not all(register.writable for register in registers):
            return WriteCheck.READ_ONLY
        for register in registers:
            low, high = register.valid_range or (1, 0)
            if not low <= values[register.name] <= high:
                return WriteCheck.OUT_OF_RANGE
        if any(r.area == "eeprom" for r in registers) and self._eeprom_locked(values):
            return WriteCheck.LOCKED
        if self._lock_at is not None and values.get("lock") == 0 and self.get("lock") == 1:
            return WriteCheck.LOCKED
        if "goal_position" in values:  # inside the goal limits where they apply
            roles = self._roles
            low = self._written_or_present(values, roles.goal_low)
            high = self._written_or_present(values, roles.goal_high)
            if roles.has_operating_mode:
                limited = self._written_or_present(values, "operating_mode") == POSITION_MODE
            else:
                limited = (low, high) not in _FREE_RUNNING
            if limited and not low <= values["goal_position"] <= high:
                return WriteCheck.ANGLE_LIMIT
        return WriteCheck.OK

    def _written_or_present(self, values: dict[str, int], name: str) -> int:
        """Register ``name``'s value in the write ``values``, else its present value."""
        return values[name] if name in values else self.get(name)

    def _eeprom_locked(self, values: dict[str, int]) -> bool:
        if self._roles.eeprom_locked_by_torque:
            return self.data[self._torque_enable_at] == 1
        return self.get("lock") == 1

    def write(self, address: int, data: bytes) -> frozenset[str]:
        """Store ``data`` at ``address`` (checked by :meth:`check_write` first); the names of the
        registers written."""
        self.data[address : address + len(data)] = data
        return self.names_in(address, len(data))

    def names_in(self, address: int, length: int) -> frozenset[str]:
        """The names of :meth:`registers_in` (empty if None), cached per block."""
        key = (address, length)
        names = self._block_names.get(key)
        if names is None:
            names = frozenset(r.name for r in self.registers_in(address, length) or ())
            self._block_names[key] = names
        return names

    def registers_in(self, address: int, length: int) -> list[Register] | None:
        """The registers exactly covered by ``address .. address+length-1``, or None (cached per
        block: the table never changes)."""
        key = (address, length)
        if key in self._blocks:
            return self._blocks[key]
        found = self._find_registers(address, length)
        self._blocks[key] = found
        return found

    def _find_registers(self, address: int, length: int) -> list[Register] | None:
        registers: list[Register] = []
        position, end = address, address + length
        while position < end:
            register = self.table.register_at(position)
            if register is None or register.end > end:
                return None
            registers.append(register)
            position = register.end
        return registers

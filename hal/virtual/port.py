"""The in-process port of a :class:`~hal.virtual.bus.VirtualBus`, for ``dynamixel_sdk``.

:class:`VirtualPortHandler` is a ``dynamixel_sdk.PortHandler`` backed by a virtual bus in the same
process. The SDK measures its packet timeouts with :meth:`getCurrentTime`; here that is the bus's
simulated clock, and a read that finds no byte lets simulated time pass up to the next reply byte
(or the packet timeout). So an absent servo costs a few simulated milliseconds and microseconds of
wall time.
"""

from __future__ import annotations

from dynamixel_sdk import PortHandler

from hal.virtual.bus import VirtualBus, byte_time

__all__ = ["VirtualPortHandler", "open_virtual_port"]

_TIMEOUT_MARGIN = 1e-7  # s past the SDK's packet timeout, so its '>' test fires


class VirtualPortHandler(PortHandler):  # type: ignore[misc]
    """An SDK port whose bytes go to a :class:`VirtualBus` at the port's baud rate (bps).

    Any positive baud rate is accepted (also 2.25 Mbps, which the SDK's serial port refuses).
    Times returned to the SDK are the bus's simulated clock in milliseconds.
    """

    def __init__(self, bus: VirtualBus, port_name: str = "virtual") -> None:
        super().__init__(port_name)
        self.bus = bus

    def openPort(self) -> bool:  # noqa: N802 (SDK API)
        return self.setBaudRate(self.baudrate)

    def closePort(self) -> None:  # noqa: N802 (SDK API)
        self.is_open = False

    def setBaudRate(self, baudrate: int) -> bool:  # noqa: N802 (SDK API)
        if baudrate <= 0:
            return False
        self.baudrate = baudrate
        return self.setupPort(baudrate)

    def setupPort(self, cflag_baud: int) -> bool:  # noqa: N802 (SDK API)
        self.is_open = True
        self.tx_time_per_byte = byte_time(self.baudrate) * 1000.0
        self.clearPort()
        return True

    def clearPort(self) -> None:  # noqa: N802 (SDK API)
        self.bus.clear()

    def getBytesAvailable(self) -> int:  # noqa: N802 (SDK API)
        return self.bus.available()

    def writePort(self, packet: bytes | list[int]) -> int:  # noqa: N802 (SDK API)
        if not self.is_open:
            return 0
        self.bus.write(bytes(packet), self.baudrate)
        return len(packet)

    def readPort(self, length: int) -> bytes:  # noqa: N802 (SDK API)
        if not self.is_open:
            self._let_time_pass(length)  # so the SDK's timeout still elapses
            return b""
        bus = self.bus
        # what has arrived; then wait for the rest, as the SDK expects
        data = bus.read(length) if bus.has_arrivals() else b""
        if len(data) < length:
            self._let_time_pass(length - len(data))
            data += bus.read(length - len(data))
        return data

    def getCurrentTime(self) -> float:  # noqa: N802 (SDK API)
        return self.bus.now * 1000.0

    def _let_time_pass(self, wanted: int) -> None:
        """Advance the clock until ``wanted`` unread reply bytes have arrived (or all that are in
        flight), but never past the packet timeout."""
        now = self.bus.now
        deadline = (self.packet_start_time + self.packet_timeout) / 1000.0 + _TIMEOUT_MARGIN
        arrival = self.bus.arrival_of(wanted)
        target = deadline if arrival is None else min(arrival, deadline)
        if target <= now:
            target = now + byte_time(self.baudrate)
        self.bus.elapse(target - now)


def open_virtual_port(bus: VirtualBus, baudrate: int) -> VirtualPortHandler:
    """An open port on ``bus`` at ``baudrate`` bps."""
    port = VirtualPortHandler(bus)
    port.setBaudRate(baudrate)
    return port

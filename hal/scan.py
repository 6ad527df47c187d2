"""Finding the servos on a bus: every ID pinged at every baud rate in every protocol.

A servo answers only at its own baud rate and in its own protocol (a 1.0 servo ignores 2.0
packets and the other way round), so each is found once, at the rate and protocol it speaks.
Each silent ID costs one packet timeout (about 35 ms on a real adapter; simulated time on the
virtual bus).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from hal.bus import Bus, check_unicast
from hal.control_table import control_table_for_model_number
from hal.errors import BusError
from hal.protocol1 import BROADCAST_ID
from hal.wire import PROTOCOLS

__all__ = ["DEFAULT_SCAN_BAUDRATES", "ScanHit", "scan"]

_log = logging.getLogger(__name__)

DEFAULT_SCAN_BAUDRATES: tuple[int, ...] = (
    1000000,
    57600,
    115200,
    2000000,
    3000000,
    9600,
    500000,
    2500000,
)
"""Baud rates the SDK can set, likeliest first (on 1.0 Baud Rate register 1, 34, 16, 0, 252, 207,
3, 251; on 2.0 the same rates where the servos have them)."""


@dataclass(frozen=True)
class ScanHit:
    """A servo found by :func:`scan`.

    ``model`` is the packaged control table's model name, or None for an unknown model number;
    ``firmware`` is the Firmware Version register, or None when it could not be read.
    ``baudrate`` in bps, ``protocol`` the protocol it answered in (1.0 or 2.0).
    """

    servo_id: int
    model_number: int
    model: str | None
    firmware: int | None
    baudrate: int
    protocol: float = 1.0


def scan(
    bus: Bus,
    ids: Iterable[int] = range(BROADCAST_ID),
    baudrates: Iterable[int] = DEFAULT_SCAN_BAUDRATES,
    progress: Callable[[int, int], None] | None = None,
    protocols: Iterable[float] = PROTOCOLS,
) -> list[ScanHit]:
    """Ping every ID at every baud rate (bps) in every protocol; the servos found, in probe
    order (baud rate, then protocol, then ID).

    Changes the port's baud rate while scanning and restores it afterwards. ``progress`` is
    called after each probe with ``(servo_id, baudrate)``. Each ID is pinged once per baud rate
    and protocol, through a bus of that protocol on ``bus``'s port (they share its lock).
    """
    id_list = list(ids)
    rates = list(baudrates)
    for servo_id in id_list:
        check_unicast(servo_id, "scan")
    original = bus.baudrate
    speakers = [
        bus if protocol == bus.protocol else Bus(bus.port, original, protocol=protocol)
        for protocol in protocols
    ]
    hits: list[ScanHit] = []
    try:
        for rate in rates:
            bus.set_baudrate(rate)
            for speaker in speakers:
                for servo_id in id_list:
                    model_number = speaker.ping(servo_id, tries=1)
                    if model_number is not None:
                        hits.append(_hit(speaker, servo_id, model_number, rate))
                    if progress is not None:
                        progress(servo_id, rate)
    finally:
        bus.set_baudrate(original)
    return hits


def _hit(bus: Bus, servo_id: int, model_number: int, rate: int) -> ScanHit:
    table = control_table_for_model_number(model_number, bus.protocol)
    try:
        firmware: int | None = bus.read_firmware_version(servo_id)
    except BusError as error:
        _log.warning("servo %d at %d bps: cannot read Firmware Version: %s", servo_id, rate, error)
        firmware = None
    _log.info("found servo %d (model number %d) at %d bps", servo_id, model_number, rate)
    model = table.model if table else None
    return ScanHit(servo_id, model_number, model, firmware, rate, bus.protocol)

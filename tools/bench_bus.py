"""Bus throughput for one control cycle: SYNC_WRITE of the goals + a group read of the positions.

Protocol 1.0 (``nicu``): SYNC_WRITE of 6 two-byte goals + BULK_READ of 6 positions. Protocol 2.0
(``nicu-mx2``, ``omx``): SYNC_WRITE of four-byte goals + SYNC_READ of four-byte positions, and
again with FAST_SYNC_READ (one status packet for all servos). Runs the
cycle through hal.bus and the real dynamixel_sdk against the robot's virtual bus, in-process
(``sim:ROBOT``) and over a pseudo-terminal with the SDK's own serial PortHandler. Prints cycles
and transactions per second beside the wire-time limit (every byte of the request and reply
packets at 10 bits per byte, Return Delay Time 0) and the in-process cycle's wall time as a
multiple of its wire time.

    python tools/bench_bus.py [--robots nicu nicu-mx2 omx] [--cycles 2000]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

from hal.bus import Bus
from hal.control_table import control_table
from hal.virtual.port import open_virtual_port
from nicu_arm.robot_config import RobotConfig, load_robot
from nicu_arm.simulator import build_kinematic_bus
from tools.help_text import description

TRANSACTIONS_PER_CYCLE = 2  # one SYNC_WRITE, one BULK_READ
BITS_PER_BYTE = 10


def cycle_bytes(servos: int, protocol: float = 1.0, fast: bool = False) -> dict[str, int]:
    """Bytes on the wire of one cycle (the protocol's packet layouts, no stuffing needed);
    ``fast``: FAST_SYNC_READ's one status packet instead of one per servo."""
    if protocol == 2.0:  # FF FF FD 00 ID LEN_L LEN_H INST ... CRC_L CRC_H; 4-byte positions
        sync_write = 7 + 1 + 4 + servos * (1 + 4) + 2  # addr 2, len 2, [id data..]
        read_request = 7 + 1 + 4 + servos + 2  # addr 2, len 2, ids
        one_packet = 7 + 1 + servos * (1 + 1 + 4 + 2)  # header, 0x55, [ERR ID data CRC]..
        per_servo = servos * (7 + 1 + 1 + 4 + 2)  # header, 0x55, ERR, data, CRC each
        replies = one_packet if fast else per_servo
        return {"sync_write": sync_write, "read_request": read_request, "replies": replies}
    sync_write = 2 + 1 + 1 + 1 + 2 + servos * (1 + 2) + 1  # FF FF ID LEN INST addr L .. CHK
    read_request = 2 + 1 + 1 + 1 + 1 + 3 * servos + 1  # FF FF ID LEN INST 00 [L id addr].. CHK
    replies = servos * (2 + 1 + 1 + 1 + 2 + 1)  # FF FF ID LEN ERR data CHK
    return {"sync_write": sync_write, "read_request": read_request, "replies": replies}


def make_cycle(bus: Bus, robot: RobotConfig) -> Callable[[int], None]:
    """One control cycle on ``bus``; the goals alternate so that the joints keep moving."""
    tables = {j.servo_id: control_table(j.model) for j in robot.joints}
    goal_table = next(iter(tables.values()))
    request = {sid: (table, ["present_position"]) for sid, table in tables.items()}
    offsets = {j.servo_id: j.sim_mounting_offset for j in robot.joints}

    def cycle(index: int) -> None:
        step = 20 if index % 2 else -20
        bus.sync_write(goal_table, "goal_position", {s: o + step for s, o in offsets.items()})
        positions = bus.bulk_read(request)
        assert len(positions) == len(tables)

    return cycle


def measure(cycle: Callable[[int], None], cycles: int) -> float:
    """Cycles per second of wall time."""
    for index in range(min(50, cycles)):  # warm up
        cycle(index)
    start = time.perf_counter()
    for index in range(cycles):
        cycle(index)
    return cycles / (time.perf_counter() - start)


def bench_in_process(robot: RobotConfig, cycles: int, fast: bool = False) -> tuple[float, float]:
    """(cycles/s wall time, simulated seconds per cycle) on the in-process virtual port."""
    virtual = build_kinematic_bus(robot)
    port = open_virtual_port(virtual, robot.bus.baudrate)
    bus = Bus(port, robot.bus.baudrate, protocol=robot.bus.protocol, fast_sync_read=fast)
    cycle = make_cycle(bus, robot)
    rate = measure(cycle, cycles)
    before = virtual.now
    cycle(0)
    return rate, virtual.now - before


def bench_pty(robot: RobotConfig, cycles: int, fast: bool = False) -> float | None:
    """Cycles/s over a pseudo-terminal, or None when there is no PtyServer."""
    try:
        from hal.virtual.pty_server import PtyServer
    except ImportError:
        return None
    server = PtyServer(build_kinematic_bus(robot), baudrate=robot.bus.baudrate)
    server.start()
    try:
        bus = Bus.open(
            server.path, robot.bus.baudrate, protocol=robot.bus.protocol, fast_sync_read=fast
        )
        try:
            return measure(make_cycle(bus, robot), cycles)
        finally:
            bus.close()
    finally:
        server.stop()


def report(robot: RobotConfig, cycles: int, fast: bool = False) -> None:
    """Print the figures of one robot's control cycle (``fast``: with FAST_SYNC_READ)."""
    baud = robot.bus.baudrate
    protocol = robot.bus.protocol
    sizes = cycle_bytes(len(robot.joints), protocol, fast)
    total = sum(sizes.values())
    wire_s = total * BITS_PER_BYTE / baud
    group_read = "bulk read" if protocol == 1.0 else "fast sync read" if fast else "sync read"
    print(
        f"robot {robot.name}: {len(robot.joints)} servos at {baud} bps, Protocol {protocol:.1f}"
        f"{', FAST_SYNC_READ' if fast else ''}, Return Delay Time {robot.bus.return_delay_time}"
        " (x 2 us)"
    )
    print(
        f"bytes per cycle: {sizes['sync_write']} sync write + {sizes['read_request']} "
        f"{group_read} request + {sizes['replies']} replies = {total} -> "
        f"{wire_s * 1e6:.0f} us on the wire"
    )
    print(f"{'backend':<28} {'cycles/s':>9} {'transactions/s':>15} {'% of wire limit':>16}")

    def row(name: str, rate: float) -> None:
        print(
            f"{name:<28} {rate:>9.0f} {rate * TRANSACTIONS_PER_CYCLE:>15.0f} "
            f"{100 * rate * wire_s:>15.1f}%"
        )

    row("wire-time limit", 1 / wire_s)
    in_process, simulated = bench_in_process(robot, cycles, fast)
    row(f"in-process (sim:{robot.name})", in_process)
    pty = bench_pty(robot, cycles, fast)
    if pty is None:
        print("pseudo-terminal: hal.virtual.pty_server.PtyServer not available")
    else:
        row("pseudo-terminal (PtyServer)", pty)
    print(
        f"in-process cycle: {1e6 / in_process:.0f} us of wall time = "
        f"{1 / (in_process * wire_s):.2f} x its wire time; simulated bus time "
        f"{simulated * 1e6:.0f} us"
    )
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=description(__doc__))
    parser.add_argument(
        "--robots",
        nargs="+",
        default=["nicu", "nicu-mx2", "omx"],
        help="robots whose bus cycle is timed (default: nicu nicu-mx2 omx)",
    )
    parser.add_argument(
        "--cycles", type=int, default=2000, help="timed cycles per robot and path (default: 2000)"
    )
    args = parser.parse_args()
    for name in args.robots:
        robot = load_robot(name)
        report(robot, args.cycles)
        if robot.bus.protocol == 2.0:
            report(robot, args.cycles, fast=True)


if __name__ == "__main__":
    main()

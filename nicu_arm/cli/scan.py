"""``nicu-arm scan``: find the servos on a bus by pinging every ID at every baud rate."""

from __future__ import annotations

import argparse
import sys

from hal.bus import BROADCAST_ID, Bus
from hal.scan import DEFAULT_SCAN_BAUDRATES, ScanHit, scan
from hal.wire import PROTOCOLS
from nicu_arm.cli.options import add_port_arguments, add_robot_argument, robot_and_port
from nicu_arm.cli.progress import ProgressReporter, add_progress_argument

__all__ = ["format_hits", "parse_ids", "parse_protocols", "register", "run"]


def parse_ids(text: str) -> list[int]:
    """IDs from ``"0-253"``, ``"11-16"`` or ``"1,3,10-12"`` (inclusive ranges), in order."""
    ids: list[int] = []
    try:
        for part in text.split(","):
            low, _, high = part.strip().partition("-")
            first = int(low)
            last = int(high) if high else first
            ids.extend(range(first, last + 1))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected IDs like 0-253 or 1,3,10-12, got {text!r}"
        ) from None
    if not ids or not all(0 <= i < BROADCAST_ID for i in ids):
        raise argparse.ArgumentTypeError(f"IDs must be in 0..253, got {text!r}")
    return list(dict.fromkeys(ids))


def format_hits(hits: list[ScanHit]) -> str:
    """The scan result as a text table: ID, model, model number, firmware, baud rate (bps),
    protocol."""
    lines = [
        f"{'ID':>3}  {'model':<10} {'model no.':>9}  {'firmware':>8}  {'baud (bps)':>10}  protocol"
    ]
    for hit in hits:
        firmware = "?" if hit.firmware is None else str(hit.firmware)
        lines.append(
            f"{hit.servo_id:>3}  {hit.model or 'unknown':<10} {hit.model_number:>9}  "
            f"{firmware:>8}  {hit.baudrate:>10}  {hit.protocol:.1f}"
        )
    return "\n".join(lines)


def parse_protocols(text: str) -> tuple[float, ...]:
    """``"1.0"``, ``"2.0"`` or ``"both"`` as the protocols to scan."""
    choices = {"1.0": (1.0,), "1": (1.0,), "2.0": (2.0,), "2": (2.0,), "both": PROTOCOLS}
    try:
        return choices[text]
    except KeyError:
        raise argparse.ArgumentTypeError(f"expected 1.0, 2.0 or both, got {text!r}") from None


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "scan",
        help="find the servos on a bus (every ID at every baud rate, in both protocols)",
        description=(
            "Ping every ID at every baud rate in Dynamixel Protocol 1.0 and 2.0 and list the "
            "servos that answer: ID, model, firmware, baud rate and protocol. Each silent ID "
            "costs one packet timeout (~35 ms on a real adapter) per protocol, so narrow --ids, "
            "--baud and --protocol when you can. Without --port it scans the simulated --robot."
        ),
    )
    add_port_arguments(parser)
    add_robot_argument(parser)
    parser.add_argument(
        "--baud",
        type=int,
        nargs="+",
        default=list(DEFAULT_SCAN_BAUDRATES),
        metavar="B",
        help="baud rates to try, bps (default: "
        + " ".join(str(b) for b in DEFAULT_SCAN_BAUDRATES)
        + ")",
    )
    parser.add_argument(
        "--ids",
        type=parse_ids,
        default=list(range(BROADCAST_ID)),
        metavar="RANGES",
        help="IDs to ping, e.g. 0-253 (default) or 11-16 or 1,3,10-12",
    )
    parser.add_argument(
        "--protocol",
        type=parse_protocols,
        default=PROTOCOLS,
        metavar="P",
        help="protocols to try: 1.0, 2.0 or both (default: both)",
    )
    add_progress_argument(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    ids: list[int] = args.ids
    rates: list[int] = args.baud
    protocols: tuple[float, ...] = args.protocol
    _, port = robot_and_port(args)
    bus = Bus.open(port, rates[0], protocol=protocols[0])
    try:
        pings = len(ids) * len(rates) * len(protocols)
        with ProgressReporter(args.progress, pings, description="scan", unit="ping") as bar:
            done = [0]

            def progress(servo_id: int, baudrate: int) -> None:
                done[0] += 1
                bar.update(done[0], f"{baudrate} bps, ID {servo_id}")

            hits = scan(bus, ids, rates, progress=progress, protocols=protocols)
    finally:
        bus.close()
    if not hits:
        print(
            f"no servo answered on {port} (IDs {ids[0]}..{ids[-1]}, "
            f"{', '.join(map(str, rates))} bps, Protocol "
            f"{' and '.join(f'{p:.1f}' for p in protocols)}): check power, cabling and the adapter",
            file=sys.stderr,
        )
        return 1
    print(format_hits(hits))
    return 0

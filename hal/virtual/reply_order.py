"""Who answers a broadcast packet, and in what order: each protocol's dispatch says, the
virtual bus schedules."""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["ReplyOrder"]


class ReplyOrder(NamedTuple):
    """The answer order of a broadcast packet that servos answer.

    ``ids``: the servos in answer order (None: every servo that answers, by ID).
    ``stop_at_gap``: the chain stops at the first listed servo that does not answer (each waits
    for the previous one's status packet). ``fast_data_length``: the answers form one fast status
    packet (Protocol 2.0 FAST_SYNC_READ) of this many data bytes per servo; None: one status
    packet per servo.
    """

    ids: list[int] | None
    stop_at_gap: bool
    fast_data_length: int | None = None

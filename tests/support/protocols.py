"""The Dynamixel protocols the suite checks each behaviour on, and the models of each."""

from __future__ import annotations

import pytest

from hal.control_table import control_table, known_models

__all__ = ["PROTOCOLS", "models_of", "over_protocols"]

PROTOCOLS = (1.0, 2.0)

over_protocols = pytest.mark.parametrize("protocol", PROTOCOLS)
"""Run a test once per protocol, with the protocol as its ``protocol`` argument."""


def models_of(protocol: float) -> list[str]:
    """The packaged models (control tables) that speak ``protocol``, in name order."""
    return [model for model in known_models() if control_table(model).protocol == protocol]

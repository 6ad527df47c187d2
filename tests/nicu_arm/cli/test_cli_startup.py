"""The command line starts without the heavy libraries: each loads only in a command that needs
it (OpenCV to see, Optuna to sweep, matplotlib to draw)."""

from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.mark.parametrize("library", ["cv2", "optuna", "matplotlib"])
def test_building_the_command_line_loads_no_heavy_library(library: str) -> None:
    code = (
        "import sys, nicu_arm.backends, nicu_arm.cli, nicu_arm.robot_config; "
        f"nicu_arm.cli.build_parser(); print({library!r} in sys.modules)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"

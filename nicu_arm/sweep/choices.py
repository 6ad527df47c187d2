"""What a sweep runs on, what it can minimise and how it picks trials (no Optuna needed to list
them)."""

from __future__ import annotations

__all__ = ["BACKENDS", "DEFAULT_BACKEND", "OBJECTIVES", "SAMPLERS"]

BACKENDS = ("kinematic", "sim")
"""What a run moves (``sweep --backend``): the robot's URDF forward kinematics, or the
in-process simulator behind the virtual bus."""
DEFAULT_BACKEND = "kinematic"

OBJECTIVES = {"final": "final_mm", "mean-over-tests": "mean_over_tests_mm", "dense": "dense_mm"}
"""Objective name -> the trial result it reads (mm, lower is better)."""
SAMPLERS = ("tpe", "random")
"""Optuna samplers of a range search."""

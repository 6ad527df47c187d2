"""What a sweep can be asked to minimise and how it picks trials (no Optuna needed to list them)."""

from __future__ import annotations

__all__ = ["OBJECTIVES", "SAMPLERS"]

OBJECTIVES = {"final": "final_mm", "mean-over-tests": "mean_over_tests_mm", "dense": "dense_mm"}
"""Objective name -> the trial result it reads (mm, lower is better)."""
SAMPLERS = ("tpe", "random")
"""Optuna samplers of a range search."""

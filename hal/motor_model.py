"""Servo motor models, loaded from the YAML files in ``firmware_config/motors``.

A :class:`MotorModel` says how one Dynamixel model's motor turns its output shaft, as BAM models
it (Duclusaud, Passault, Padois, Ly, "Extended Friction Models for the Physics Simulation of
Servo Actuators", ICRA 2025, arXiv 2410.08650): the firmware's position law gives a PWM duty
(:class:`PositionLaw`), the duty times the supply voltage drives a DC motor through its gearbox
(:class:`MotorParameters`: torque constant, winding resistance, the rotor's reflected inertia),
and the gearbox's friction (:class:`Friction`, BAM's models m1 to m6) resists the motion.

Units are SI at the **output shaft**: N*m, rad/s, A, ohm, V, kg*m^2. A file may carry several
variants (BAM's m4 and m6 identifications of the same servo, each with its own kt, R and
armature); ``default`` names the one the simulator uses. Each file says where its numbers come
from. The loader rejects a bad field with a :class:`~hal.errors.ConfigError` naming it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Literal

from firmware_config import MOTORS_DIR
from hal.errors import ConfigError
from hal.yaml_documents import load_document

__all__ = [
    "Friction",
    "FrictionModel",
    "MotorModel",
    "MotorParameters",
    "PositionLaw",
    "known_motor_models",
    "load_motor_model",
    "motor_model",
]

FrictionModel = Literal["m1", "m2", "m3", "m4", "m5", "m6"]

_STRIBECK = ("friction_stribeck", "dtheta_stribeck", "alpha")
_FIELDS_OF_MODEL: dict[str, frozenset[str]] = {
    "m1": frozenset({"friction_base", "friction_viscous"}),
    "m2": frozenset({"friction_base", "friction_viscous", *_STRIBECK}),
    "m3": frozenset({"friction_base", "friction_viscous", "load_friction_base"}),
    "m4": frozenset(
        {
            "friction_base",
            "friction_viscous",
            *_STRIBECK,
            "load_friction_base",
            "load_friction_stribeck",
        }
    ),
    "m5": frozenset(
        {
            "friction_base",
            "friction_viscous",
            *_STRIBECK,
            "load_friction_motor",
            "load_friction_external",
            "load_friction_motor_stribeck",
            "load_friction_external_stribeck",
        }
    ),
}
_FIELDS_OF_MODEL["m6"] = _FIELDS_OF_MODEL["m5"] | {
    "load_friction_motor_quad",
    "load_friction_external_quad",
}


@dataclass(frozen=True)
class Friction:
    """The gearbox friction of BAM's model ``model`` (the names are BAM's parameters).

    The friction budget (the largest torque friction can oppose, N*m) is
    ``friction_base + friction_viscous * |w|`` plus, with Stribeck (m2, m4-m6),
    ``s * friction_stribeck`` where ``s = exp(-|w / dtheta_stribeck| ** alpha)`` (1 at rest,
    towards 0 when moving, ``dtheta_stribeck`` in rad/s); load-dependent (m3, m4):
    ``(load_friction_base + s * load_friction_stribeck) * |tau_m - tau_e|``; directional (m5,
    m6): ``|load_friction_motor * tau_m - load_friction_external * tau_e|`` and its Stribeck twin;
    quadratic (m6): the ``*_quad`` terms (N*m per (N*m)^2). ``tau_m`` is the motor's torque,
    ``tau_e`` the external (gravity, load) torque on the shaft. Fields a model does not use are 0.
    """

    model: FrictionModel
    friction_base: float = 0.0
    friction_viscous: float = 0.0
    friction_stribeck: float = 0.0
    dtheta_stribeck: float = 1.0
    alpha: float = 1.0
    load_friction_base: float = 0.0
    load_friction_stribeck: float = 0.0
    load_friction_motor: float = 0.0
    load_friction_external: float = 0.0
    load_friction_motor_stribeck: float = 0.0
    load_friction_external_stribeck: float = 0.0
    load_friction_motor_quad: float = 0.0
    load_friction_external_quad: float = 0.0

    @property
    def stribeck(self) -> bool:
        """Whether the model has the Stribeck terms (m2, m4, m5, m6)."""
        return self.model in ("m2", "m4", "m5", "m6")

    @property
    def directional(self) -> bool:
        """Whether the load-dependent part tells motor from external torque (m5, m6)."""
        return self.model in ("m5", "m6")


@dataclass(frozen=True)
class MotorParameters:
    """The DC motor seen at the output shaft.

    ``kt_nm_per_a``: torque constant (N*m/A, also the back-EMF constant in V per rad/s);
    ``resistance_ohm``: winding resistance; ``armature_kg_m2``: the rotor's inertia reflected
    through the gearbox. Motor torque at duty ``u`` and supply ``V``:
    ``kt / R * (u * V - kt * w)``.
    """

    kt_nm_per_a: float
    resistance_ohm: float
    armature_kg_m2: float
    friction: Friction

    def torque(self, volts: float, velocity: float) -> float:
        """The motor's torque (N*m) at ``volts`` across its winding and shaft speed ``velocity``
        (rad/s)."""
        kt = self.kt_nm_per_a
        return kt * (volts - kt * velocity) / self.resistance_ohm

    def current(self, volts: float, velocity: float) -> float:
        """The winding current (A) at ``volts`` and shaft speed ``velocity`` (rad/s)."""
        return (volts - self.kt_nm_per_a * velocity) / self.resistance_ohm


@dataclass(frozen=True)
class PositionLaw:
    """The firmware's position loop: ``duty = clip(error_gain * P * error, -max_duty, max_duty)``.

    ``error`` in shaft radians, ``P`` the P Gain in the Protocol 1.0 firmware's register units
    (2.0 gains converted by :meth:`hal.register_roles.RegisterRoles.drive_gains`), duty as a
    fraction of the supply voltage.
    """

    error_gain: float
    max_duty: float


@dataclass(frozen=True)
class MotorModel:
    """One servo's motor: the control-table ``models`` it stands for, its firmware law, the
    supply voltages it is rated for (V, inclusive), and its ``variants`` by name."""

    models: tuple[str, ...]
    firmware: PositionLaw
    voltage_range_v: tuple[float, float]
    default: str
    variants: dict[str, MotorParameters]
    source: str = ""

    def parameters(self, variant: str | None = None) -> MotorParameters:
        """The motor of ``variant`` (default: :attr:`default`); KeyError naming the known ones."""
        name = self.default if variant is None else variant
        try:
            return self.variants[name]
        except KeyError:
            known = ", ".join(sorted(self.variants))
            raise KeyError(
                f"{self.models[0]} has no motor variant {name!r}; known: {known}"
            ) from None


def _positive(path: str, where: str, value: float) -> None:
    if not value > 0:
        raise ConfigError(path, where, f"expected > 0, got {value}")


def _check_friction(friction: Friction, path: str, where: str) -> None:
    used = _FIELDS_OF_MODEL[friction.model]
    defaults = Friction(model=friction.model)
    for item in dataclasses.fields(Friction):
        name = item.name
        if name == "model":
            continue
        value = getattr(friction, name)
        if name not in used and value != getattr(defaults, name):
            raise ConfigError(path, f"{where}.{name}", f"BAM's {friction.model} has no {name}")
        if value < 0:
            raise ConfigError(path, f"{where}.{name}", f"expected >= 0, got {value}")
    if friction.stribeck:
        _positive(path, f"{where}.dtheta_stribeck", friction.dtheta_stribeck)
        _positive(path, f"{where}.alpha", friction.alpha)


def _check(model: MotorModel, path: str) -> MotorModel:
    if not model.models:
        raise ConfigError(path, "models", "expected at least one control-table model name")
    _positive(path, "firmware.error_gain", model.firmware.error_gain)
    if not 0 < model.firmware.max_duty <= 1:
        raise ConfigError(
            path, "firmware.max_duty", f"expected in (0, 1], got {model.firmware.max_duty}"
        )
    low, high = model.voltage_range_v
    if not 0 < low <= high:
        raise ConfigError(path, "voltage_range_v", f"expected 0 < min <= max, got {[low, high]}")
    if model.default not in model.variants:
        known = ", ".join(sorted(model.variants)) or "none"
        raise ConfigError(path, "default", f"no variant {model.default!r}; variants: {known}")
    for name, motor in model.variants.items():
        where = f"variants.{name}"
        _positive(path, f"{where}.kt_nm_per_a", motor.kt_nm_per_a)
        _positive(path, f"{where}.resistance_ohm", motor.resistance_ohm)
        _positive(path, f"{where}.armature_kg_m2", motor.armature_kg_m2)
        _check_friction(motor.friction, path, f"{where}.friction")
    return model


def load_motor_model(path: str | Path) -> MotorModel:
    """Read and check the motor model file at ``path``."""
    text = str(path)
    model = load_document(MotorModel, path)
    return _check(dataclasses.replace(model, source=text), text)


@cache
def _packaged() -> dict[str, MotorModel]:
    by_model: dict[str, MotorModel] = {}
    for file in sorted(MOTORS_DIR.glob("*.yaml")):
        model = load_motor_model(file)
        for name in model.models:
            if name in by_model:
                raise ConfigError(
                    str(file), "models", f"{name} already has a motor in {by_model[name].source}"
                )
            by_model[name] = model
    return by_model


def known_motor_models() -> list[str]:
    """Control-table model names that have a packaged motor model."""
    return sorted(_packaged())


def motor_model(model: str) -> MotorModel:
    """The packaged motor model of the control-table model ``model`` (``"MX-64"``)."""
    models = _packaged()
    try:
        return models[model]
    except KeyError:
        known = ", ".join(sorted(models))
        raise KeyError(f"no motor model for {model!r}; known: {known}") from None

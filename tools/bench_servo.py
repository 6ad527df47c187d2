"""How close the simulated MX-64 is to BAM's model identified on real ones, on BAM's own bench.

The bench (``sim:pendulum-mx64``): one MX-64 swinging a point-like mass (0.567 kg at 0.105 m by
default) about a horizontal axis, 0 = hanging down, the geometry of BAM's test bench (Duclusaud,
Passault, Padois, Ly, "Extended Friction Models for the Physics Simulation of Servo Actuators",
ICRA 2025, arXiv 2410.08650; Rhoban/bam). Each run plays one of BAM's identification trajectories
(``bam/trajectory.py``, 6 s each: ``sin_time_square``, ``up_and_down``, ``lift_and_drop``) at a P
Gain (32 and 8) through the real ``dynamixel_sdk`` against the in-process virtual bus: every
1/130 s of simulated time (the rate of BAM's logs) a WRITE of Goal Position (and of Torque Enable
where the trajectory drops the arm), then a READ of Present Position.

The reference is the identified model (``firmware_config/motors/mx64.yaml``, BAM's MX-64 m6)
rolled out on the same goals, at the same moments, by the small semi-implicit Euler integrator
below, written from the paper's equations and independent of PyBullet and of the simulator's
code: duty = clip(0.158 * P * error, +-0.9625), V = duty * supply, motor torque
kt / R * (V - kt * w), gravity -m g L sin(q), inertia m L^2 + the mass's own + armature, and
BAM's friction budget applied as a clip of the stopping torque (friction can stop the arm, never
reverse it). Each measured position is compared with the reference at the simulated world's time
of the read (the world steps in whole physics steps). Printed per run: the mean absolute
difference (rad) for the DC motor (``servo=dc``) and for the ideal one (``servo=ideal``).

The hold: the arm raised to horizontal (a cubic 0 -> pi/2 over 2 s at P 32), then held for 3 s;
its sag (goal - mean position over the last 0.5 s, rad) on both motors and on the reference,
beside the model's static prediction: raised slowly from below, the arm stops at the largest
error at which the friction budget at rest holds the motor's torque against gravity.

    python -m tools.bench_servo [--json] [--load 0.567@0.105] [--voltage 12]

``--json`` prints one object: ``{"runs": [{"trajectory", "p_gain", "mae_rad", "ideal_mae_rad"},
...], "hold": {"static_sag_rad", "reference_sag_rad", "sag_rad", "ideal_sag_rad"}}``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass

from dynamixel_sdk import COMM_SUCCESS, PacketHandler

from hal.motor_model import Friction, MotorModel, motor_model
from hal.ports import parse_port
from nicu_arm.simulator.hardware import SimPort, open_sim_port
from nicu_arm.simulator.spec import SimSpec
from nicu_arm.simulator.world_urdf import parse_hand_load

ROBOT = "pendulum-mx64"
SERVO_ID = 1
BAUDRATE = 1_000_000
RATE_HZ = 130.0
"""Goal writes and position reads per second of simulated time (BAM's logs)."""
DURATION_S = 6.0
TRAJECTORY_NAMES = ("sin_time_square", "up_and_down", "lift_and_drop")
P_GAINS = (32, 8)
GRAVITY = 9.81
"""m/s^2: the simulated world's gravity (BAM's bench code uses 9.80665)."""
POINT_INERTIA_KG_M2 = 2.268e-5
"""The mass's own inertia about its centre in urdf/pendulum.urdf (a 1 cm solid sphere of 0.567 kg,
kept when ``load=`` changes the mass, as the URDF option does)."""
REFERENCE_STEP_S = 2.5e-4
TICKS = 4096
CENTRE_TICK = 2048  # the bench's sim_mounting_offset: the arm hangs down at tick 2048

# MX Protocol 1.0 addresses (firmware_config/control_tables/mx64.yaml)
TORQUE_ENABLE, P_GAIN, GOAL_POSITION, PRESENT_POSITION = 24, 28, 30, 36

Goal = tuple[float, bool]  # (goal angle rad, torque enabled)


def _cubic(keyframes: list[tuple[float, float]], t: float) -> float:
    """A cubic through ``(time s, angle rad)`` keyframes with zero speed at each keyframe."""
    if t <= keyframes[0][0]:
        return keyframes[0][1]
    for (t0, x0), (t1, x1) in itertools.pairwise(keyframes):
        if t <= t1:
            s = (t - t0) / (t1 - t0)
            return x0 + (x1 - x0) * (3 * s * s - 2 * s * s * s)
    return keyframes[-1][1]


def sin_time_square(t: float) -> Goal:
    """BAM's SinusTimeSquare: goal sin(t^2), torque on."""
    return math.sin(t * t), True


def up_and_down(t: float) -> Goal:
    """BAM's UpAndDown: cubic 0 -> pi/2 at 3 s -> 0.8 pi/2 at 6 s, torque on."""
    return _cubic([(0.0, 0.0), (3.0, math.pi / 2), (6.0, 0.8 * math.pi / 2)], t), True


def lift_and_drop(t: float) -> Goal:
    """BAM's LiftAndDrop: cubic to -pi/2 over 2 s, then torque off."""
    return _cubic([(0.0, 0.0), (2.0, -math.pi / 2)], t), t < 2.0


def raise_and_hold(t: float) -> Goal:
    """The hold: cubic 0 -> pi/2 over 2 s, then held there."""
    return _cubic([(0.0, 0.0), (2.0, HOLD_GOAL)], t), True


HOLD_GOAL = math.pi / 2
HOLD_DURATION_S = 5.0
HOLD_SETTLED_S = 0.5
"""The last seconds of the hold over which the sag is averaged."""
HOLD_P_GAIN = 32

TRAJECTORIES: dict[str, Callable[[float], Goal]] = {
    "sin_time_square": sin_time_square,
    "up_and_down": up_and_down,
    "lift_and_drop": lift_and_drop,
}


@dataclass(frozen=True)
class Command:
    """What the servo was told at ``time`` (s): goal (rad, as sent in ticks), torque on."""

    time: float
    goal: float
    enabled: bool


@dataclass(frozen=True)
class Run:
    """One run on the bus: the commands sent and the positions read at world times (s, rad)."""

    commands: list[Command]
    samples: list[tuple[float, float]]


def _ticks(angle: float) -> int:
    return CENTRE_TICK + round(angle * TICKS / (2 * math.pi))


def _angle(ticks: int) -> float:
    return (ticks - CENTRE_TICK) * 2 * math.pi / TICKS


def _checked(result: tuple[int, ...] | tuple[int, int, int], packets: PacketHandler) -> None:
    comm, error = result[-2], result[-1]
    if comm != COMM_SUCCESS or error:
        raise RuntimeError(
            f"bus: {packets.getTxRxResult(comm)} {packets.getRxPacketError(error)}".strip()
        )


def run_on_bus(
    spec: SimSpec,
    trajectory: Callable[[float], Goal],
    p_gain: int,
    duration: float = DURATION_S,
) -> Run:
    """Play ``trajectory`` at ``p_gain`` for ``duration`` s on the simulated bench ``spec``
    through the SDK."""
    port: SimPort = open_sim_port(spec, BAUDRATE)
    try:
        hardware = port.hardware
        world = hardware.pybullet_world()
        bus = hardware.bus
        packets = PacketHandler(1.0)
        _checked(packets.write1ByteTxRx(port, SERVO_ID, P_GAIN, p_gain), packets)
        enabled = False
        commands: list[Command] = []
        samples: list[tuple[float, float]] = []
        for k in range(round(duration * RATE_HZ)):
            start = k / RATE_HZ
            if bus.now < start:
                bus.wait(start - bus.now)
            goal, enable = trajectory(start)
            ticks = _ticks(goal)
            _checked(packets.write2ByteTxRx(port, SERVO_ID, GOAL_POSITION, ticks), packets)
            if enable != enabled:
                _checked(
                    packets.write1ByteTxRx(port, SERVO_ID, TORQUE_ENABLE, int(enable)), packets
                )
                enabled = enable
            commands.append(Command(bus.now, _angle(ticks), enabled))
            position = packets.read2ByteTxRx(port, SERVO_ID, PRESENT_POSITION)
            _checked(position, packets)
            samples.append((world.time, _angle(position[0])))
        return Run(commands, samples)
    finally:
        port.closePort()


class ReferenceServo:
    """BAM's identified servo on the pendulum, integrated with semi-implicit Euler.

    State: ``angle`` (rad, 0 = hanging), ``velocity`` (rad/s). Written from the paper's equations
    (see the module docstring), not from the simulator's code.
    """

    def __init__(
        self,
        model: MotorModel,
        variant: str,
        *,
        p_gain: int,
        volts: float,
        mass: float,
        length: float,
    ) -> None:
        motor = model.parameters(variant)
        self.p_gain = p_gain
        self.law = model.firmware
        self.kt = motor.kt_nm_per_a
        self.resistance = motor.resistance_ohm
        self.friction: Friction = motor.friction
        self.volts = volts
        self.weight_torque = mass * GRAVITY * length  # N*m at sin(q) = 1
        self.inertia = mass * length**2 + POINT_INERTIA_KG_M2 + motor.armature_kg_m2
        self.angle = 0.0
        self.velocity = 0.0
        self.time = 0.0

    def budget(self, motor: float, external: float, speed: float) -> float:
        """BAM's friction budget (N*m, viscous part included) for model m1..m6."""
        f = self.friction
        budget = f.friction_base + f.friction_viscous * abs(speed)
        stribeck = math.exp(-(abs(speed / f.dtheta_stribeck) ** f.alpha)) if f.stribeck else 0.0
        budget += stribeck * f.friction_stribeck
        if f.model in ("m3", "m4"):
            gearbox = abs(external - motor)
            budget += (f.load_friction_base + stribeck * f.load_friction_stribeck) * gearbox
        elif f.directional:
            budget += abs(f.load_friction_external * external - f.load_friction_motor * motor)
            budget += stribeck * abs(
                f.load_friction_external_stribeck * external
                - f.load_friction_motor_stribeck * motor
            )
            if f.model == "m6" and math.copysign(1, external) != math.copysign(1, motor):
                if abs(external) < abs(motor):
                    budget += stribeck * f.load_friction_external_quad * external**2
                elif abs(external) > abs(motor):
                    budget += stribeck * f.load_friction_motor_quad * motor**2
        return budget

    def step(self, goal: float, enabled: bool, dt: float) -> None:
        """Advance ``dt`` seconds with the firmware tracking ``goal`` (rad)."""
        motor = 0.0
        if enabled:
            duty = self.law.error_gain * self.p_gain * (goal - self.angle)
            duty = max(-self.law.max_duty, min(self.law.max_duty, duty))
            motor = self.kt * (duty * self.volts - self.kt * self.velocity) / self.resistance
        external = -self.weight_torque * math.sin(self.angle)
        net = motor + external
        stopping = self.inertia / dt * self.velocity + net
        limit = self.budget(motor, external, self.velocity)
        net -= math.copysign(min(abs(stopping), limit), stopping)
        self.velocity += net / self.inertia * dt
        self.angle += self.velocity * dt
        self.time += dt

    def static_sag(self, goal: float) -> float:
        """The error (rad) at which the arm raised slowly from below to ``goal`` comes to rest:
        where the motor's torque at rest minus gravity first fits the friction budget."""

        def surplus(error: float) -> float:
            duty = min(self.law.max_duty, self.law.error_gain * self.p_gain * error)
            motor = self.kt * duty * self.volts / self.resistance
            external = -self.weight_torque * math.sin(goal - error)
            return motor + external - self.budget(motor, external, 0.0)

        low, high = 0.0, 1.0
        if surplus(high) <= 0:
            raise ValueError(f"the motor cannot lift the load to {goal:.3f} rad")
        for _ in range(60):
            middle = (low + high) / 2
            low, high = (middle, high) if surplus(middle) <= 0 else (low, middle)
        return high

    def advance_to(self, moment: float, goal: float, enabled: bool) -> None:
        """Integrate up to ``moment`` (s) in steps of at most :data:`REFERENCE_STEP_S`."""
        while self.time < moment - 1e-12:
            self.step(goal, enabled, min(REFERENCE_STEP_S, moment - self.time))


def reference_servo(p_gain: int, volts: float, mass: float, length: float) -> ReferenceServo:
    """BAM's identified MX-64 (the motor file's default variant, m6) on the bench, at rest."""
    model = motor_model("MX-64")
    return ReferenceServo(
        model, model.default, p_gain=p_gain, volts=volts, mass=mass, length=length
    )


def reference_positions(
    run: Run, p_gain: int, volts: float, mass: float, length: float
) -> list[float]:
    """The identified model's angle (rad) at each of ``run``'s sample times."""
    servo = reference_servo(p_gain, volts, mass, length)
    events = sorted(
        [(c.time, 0, i) for i, c in enumerate(run.commands)]
        + [(t, 1, i) for i, (t, _) in enumerate(run.samples)]
    )
    goal, enabled = 0.0, False
    positions = [0.0] * len(run.samples)
    for moment, kind, index in events:
        servo.advance_to(moment, goal, enabled)
        if kind == 0:
            goal, enabled = run.commands[index].goal, run.commands[index].enabled
        else:
            positions[index] = servo.angle
    return positions


def mean_abs_difference(run: Run, reference: list[float]) -> float:
    """Mean |measured - reference| (rad) over a run's samples."""
    errors = [abs(q - r) for (_, q), r in zip(run.samples, reference, strict=True)]
    return sum(errors) / len(errors)


def _sag(samples: list[tuple[float, float]], end: float) -> float:
    """Goal minus the mean angle over the hold's settled end (rad)."""
    settled = [q for t, q in samples if t >= end - HOLD_SETTLED_S]
    return HOLD_GOAL - sum(settled) / len(settled)


def _spec(servo: str, load: str | None, volts: float) -> SimSpec:
    options = [f"servo={servo}"]
    if load is not None:
        options.append(f"load={load}")
    if volts != 12.0:
        options.append(f"voltage={volts:g}")
    return SimSpec.from_address(parse_port(f"sim:{ROBOT}?{'&'.join(options)}"))


def _mass_and_length(load: str | None) -> tuple[float, float]:
    hand = parse_hand_load(load) if load is not None else None
    return (0.567, 0.105) if hand is None else (hand.mass_kg, hand.distance_m)


def hold(load: str | None, volts: float) -> dict[str, float]:
    """The horizontal hold's sag (rad): static prediction, reference, both motors."""
    mass, length = _mass_and_length(load)
    result = {
        "static_sag_rad": reference_servo(HOLD_P_GAIN, volts, mass, length).static_sag(HOLD_GOAL)
    }
    for servo, key in (("dc", "sag_rad"), ("ideal", "ideal_sag_rad")):
        run = run_on_bus(_spec(servo, load, volts), raise_and_hold, HOLD_P_GAIN, HOLD_DURATION_S)
        result[key] = _sag(run.samples, run.samples[-1][0])
        if servo == "dc":
            reference = reference_positions(run, HOLD_P_GAIN, volts, mass, length)
            times = [t for t, _ in run.samples]
            result["reference_sag_rad"] = _sag(list(zip(times, reference, strict=True)), times[-1])
    return {key: round(value, 4) for key, value in result.items()}


def bench(load: str | None, volts: float) -> list[dict[str, float | int | str]]:
    """Every trajectory at every P gain, on ``servo=dc`` and on ``servo=ideal``."""
    mass, length = _mass_and_length(load)
    rows: list[dict[str, float | int | str]] = []
    for name in TRAJECTORY_NAMES:
        for p_gain in P_GAINS:
            row: dict[str, float | int | str] = {"trajectory": name, "p_gain": p_gain}
            for servo, key in (("dc", "mae_rad"), ("ideal", "ideal_mae_rad")):
                run = run_on_bus(_spec(servo, load, volts), TRAJECTORIES[name], p_gain)
                reference = reference_positions(run, p_gain, volts, mass, length)
                row[key] = round(mean_abs_difference(run, reference), 4)
            rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tools.bench_servo", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--load", metavar="KG@M", help="the bench's mass (default 0.567@0.105)")
    parser.add_argument("--voltage", type=float, default=12.0, help="supply, V (default 12)")
    args = parser.parse_args(argv)
    rows = bench(args.load, args.voltage)
    held = hold(args.load, args.voltage)
    if args.json:
        print(json.dumps({"runs": rows, "hold": held}))
        return 0
    print(f"simulated MX-64 vs BAM's identified m6 (mean abs, rad), {args.voltage:g} V")
    print(f"{'trajectory':<16} {'P':>3} {'dc':>8} {'ideal':>8}")
    for row in rows:
        print(
            f"{row['trajectory']:<16} {row['p_gain']:>3} {row['mae_rad']:>8.4f}"
            f" {row['ideal_mae_rad']:>8.4f}"
        )
    print(
        f"hold at pi/2, P {HOLD_P_GAIN}: sag (rad) static prediction {held['static_sag_rad']:.4f},"
        f" reference {held['reference_sag_rad']:.4f}, dc {held['sag_rad']:.4f},"
        f" ideal {held['ideal_sag_rad']:.4f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

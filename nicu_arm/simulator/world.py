"""A PyBullet world behind the virtual servos: the arm's URDF, gravity, contacts and the MX motor.

:class:`PyBulletWorld` is a :class:`~hal.virtual.joint_model.World`: it owns one PyBullet client
(``p.DIRECT`` unless ``gui=True``), one URDF with a fixed base, gravity along the world's -z and
self-collision between links that are not parent and child (PyBullet's
``URDF_USE_SELF_COLLISION`` rule; pairs of links welded to the fixed base are skipped too).
Each servo's output shaft becomes a :class:`~nicu_arm.simulator.motor.PyBulletJoint` (a
:class:`~hal.virtual.joint_model.JointModel`, driven like the MX motor: see that module) through
:meth:`PyBulletWorld.add_joint`.

Time. The world steps PyBullet in whole steps of ``time_step`` seconds (4 ms by default). The bus
calls :meth:`PyBulletWorld.advance` with whatever simulated time has passed (0.1 ms of bus
traffic, 50 ms of waiting); the world adds it up in integer nanoseconds and steps once per whole
``time_step`` accumulated, so the same sequence of calls always gives the same, bit-identical
states. The remainder waits for the next call.

Frames and units. World frame = the URDF root link's frame (the base is fixed at the origin),
metres and radians. Shaft angles are ``ticks * 2*pi / ticks_per_revolution`` (4096 on the MX; see
:mod:`hal.virtual.joint_model` and :mod:`hal.units`); a joint maps them to its URDF angle with
``q = direction * (shaft - mounting_offset_ticks * 2*pi / ticks_per_revolution)``.

Solver. The constraints (motors, joint limits, contacts) are solved by Bullet's MLCP solver with
Dantzig's direct method, not the default iterative (PGS) one. With 20 PGS iterations the coupled
motors of the NICU arm were solved inexactly: after a 1 degree goal step the arm rang for tens of
milliseconds with an error of a few ticks (mean 0.36, max 0.99 ticks left when all servos had
stopped, 46 ms mean settling at 2 ms steps; at 4 ms, 50 ms and 0.53 ticks). The direct solve
costs about the same per step and settles the same moves in 28 ms with 0.01 ticks mean error at
4 ms, so the step could be doubled (about 7 instead of 23 steps per babbling sample). Trade-off of
the 4 ms step: motion is resolved at 250 Hz (a 1 degree move is ~7 steps), contacts are detected
every 4 ms (a fast link may penetrate ~twice as deep before the contact acts), and the MX-28's P
gain saturates at P >= 17 instead of P >= 34 (``positionGain`` capped at 1).

Joints without a servo (the left arm, say) are held at the angle they have when the URDF is
loaded (zero) by a stiff motor of :data:`HOLD_TORQUE_NM`; :meth:`PyBulletWorld.set_joint_angles`
moves where they are held.

Not here: stall and overload detection, Present Load scaling, temperature — those belong to the
servo firmware, which reads ``ShaftState.torque`` (the motor torque PyBullet applied during the
last step, ``getJointState(...)[3]``).
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import TracebackType

import numpy as np

from hal.control_table import ServoPhysics
from hal.errors import NotConnectedError
from hal.quiet_output import quiet_output
from nicu_arm.simulator.contacts import ignore_welded_pairs
from nicu_arm.simulator.dc_motor import DCServo
from nicu_arm.simulator.motor import DCMotorJoint, JointInfo, PyBulletJoint
from nicu_arm.simulator.motor_group import DCMotorGroup

with quiet_output():  # its build banner
    import pybullet as p

__all__ = [
    "DEFAULT_SOLVER_ITERATIONS",
    "DEFAULT_TIME_STEP",
    "HOLD_TORQUE_NM",
    "PyBulletWorld",
]

_log = logging.getLogger(__name__)

DEFAULT_TIME_STEP = 4e-3
"""Physics time step in seconds (250 Hz): the MX-64's error closes in one step at P = 32."""

DEFAULT_SOLVER_ITERATIONS = 20
"""PyBullet's ``numSolverIterations`` (the MLCP solver's fallback when Dantzig fails)."""


HOLD_TORQUE_NM = 50.0
"""Torque (N*m) of the motor that holds a URDF joint without a servo."""

_NS_PER_S = 1_000_000_000
_MOVABLE = (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC)


class PyBulletWorld:
    """One URDF in one PyBullet client, stepped in fixed time steps (see the module docstring).

    ``urdf_path`` is a real file path (``urdf.URDF_DIR / "nicu.urdf"``). ``time_step`` in seconds
    must be a whole number of nanoseconds. ``gui=True`` opens PyBullet's window and needs an X
    display. ``realtime=True`` makes :meth:`advance` also wait until wall-clock time has caught
    up with simulated time; the bus remains the only source of time (it calls :meth:`advance`),
    the world only paces it, and when the simulation is slower than real time it falls behind
    rather than skipping steps. ``solver_iterations`` is PyBullet's ``numSolverIterations``.
    """

    def __init__(
        self,
        urdf_path: str | Path,
        *,
        time_step: float = DEFAULT_TIME_STEP,
        gui: bool = False,
        realtime: bool = False,
        gravity: float = 9.81,
        solver_iterations: int = DEFAULT_SOLVER_ITERATIONS,
    ) -> None:
        path = Path(urdf_path).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"no URDF at {path}")
        step_ns = round(time_step * _NS_PER_S)
        if step_ns <= 0 or abs(step_ns / _NS_PER_S - time_step) > 1e-15:
            raise ValueError(f"time_step {time_step!r} s is not a positive whole number of ns")
        if gui and not os.environ.get("DISPLAY"):
            raise NotConnectedError(
                "gui=True needs an X display and DISPLAY is not set: "
                "run with gui=False and take pictures with nicu_arm.simulator.pictures"
            )
        self.urdf_path = path
        self.time_step = step_ns / _NS_PER_S
        self.realtime = realtime
        self._step_ns = step_ns
        self._pending_ns = 0
        self._steps = 0
        self.revision = 0
        self._cache_revision = -1
        self._cache: dict[int, tuple[float, float, float]] = {}
        self._wall_start: float | None = None
        self.before_access: Callable[[], None] | None = None
        """Called before the world is read or changed from outside :meth:`advance`; a
        :class:`~hal.virtual.bus.VirtualBus` whose clock runs ahead lazily sets it to catch up."""
        self._joints: dict[str, PyBulletJoint] = {}
        self._with_play: list[PyBulletJoint] = []  # servo joints with backlash
        self._held: dict[int, float] = {}
        self.client_id: int = p.connect(p.GUI if gui else p.DIRECT)
        if self.client_id < 0:
            raise NotConnectedError("PyBullet could not start a physics client")
        try:
            self._setup(gravity, solver_iterations)
        except BaseException:
            self.close()
            raise

    def _setup(self, gravity: float, solver_iterations: int) -> None:
        cid = self.client_id
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.time_step,
            numSubSteps=0,
            numSolverIterations=solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=cid,
        )
        with quiet_output():  # Bullet printf()s "Constraint Solver: MLCP + Dantzig"
            p.setPhysicsEngineParameter(
                constraintSolverType=p.CONSTRAINT_SOLVER_LCP_DANTZIG, physicsClientId=cid
            )
        p.setGravity(0.0, 0.0, -gravity, physicsClientId=cid)
        self.body_id: int = p.loadURDF(
            str(self.urdf_path),
            useFixedBase=True,
            flags=p.URDF_USE_SELF_COLLISION | p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=cid,
        )
        self.base_link: str = p.getBodyInfo(self.body_id, physicsClientId=cid)[0].decode()
        self._info: dict[str, JointInfo] = {}
        self._info_by_index: dict[int, JointInfo] = {}
        self._link_index: dict[str, int] = {self.base_link: -1}
        for index in range(p.getNumJoints(self.body_id, physicsClientId=cid)):
            raw = p.getJointInfo(self.body_id, index, physicsClientId=cid)
            info = JointInfo(
                index=index,
                name=raw[1].decode(),
                child_link=raw[12].decode(),
                lower=float(raw[8]),
                upper=float(raw[9]),
                movable=raw[2] in _MOVABLE,
            )
            self._info[info.name] = info
            self._info_by_index[index] = info
            self._link_index[info.child_link] = index
            if info.movable:
                self._held[index] = 0.0
                self._hold(index)
        self._movable_indices = [info.index for info in self._info.values() if info.movable]
        self._motors = DCMotorGroup(self.client_id, self.body_id, self._movable_indices)
        ignore_welded_pairs(cid, self.body_id, list(self._info.values()))

    # -- World -------------------------------------------------------------------------------

    def advance(self, seconds: float) -> None:
        """Move simulated time forward by ``seconds`` (>= 0), stepping in whole time steps."""
        if seconds < 0:
            raise ValueError(f"cannot advance by {seconds} s: time only moves forward")
        self._pending_ns += round(seconds * _NS_PER_S)
        steps, self._pending_ns = divmod(self._pending_ns, self._step_ns)
        if steps:
            self._step(steps)
        if self.realtime:
            self._pace()

    def _step(self, steps: int) -> None:
        """Step PyBullet ``steps`` times, the motors driven before each step."""
        cid = self.client_id
        step = p.stepSimulation
        with_play = self._with_play
        motors = self._motors if self._motors.joints else None
        for _ in range(steps):
            if motors is not None:
                motors.drive(self.time_step)
            step(physicsClientId=cid)
            for joint in with_play:  # the play is taken up as the load turns, step by step
                joint.take_up_play()
        self._steps += steps
        self.revision += 1

    def step_unpaced(self, steps: int) -> None:
        """Step PyBullet ``steps`` times at once, not paced to the wall clock (for
        :func:`~nicu_arm.simulator.rest.settle`, before the clock starts)."""
        self._step(steps)

    def movable_joint_angles(self) -> list[float]:
        """The angles (rad or m) of the world's movable URDF joints, in PyBullet's order."""
        states = p.getJointStates(
            self.body_id, self._movable_indices, physicsClientId=self.client_id
        )
        return [s[0] for s in states]

    def movable_joint_names(self) -> list[str]:
        """The names of the world's movable URDF joints, in PyBullet's order."""
        return [self._info_by_index[index].name for index in self._movable_indices]

    def restart_clock(self) -> None:
        """Start :attr:`time` again at 0, with no time pending."""
        self._steps = 0
        self._pending_ns = 0

    def _pace(self) -> None:
        now = time.perf_counter()
        if self._wall_start is None:
            self._wall_start = now - self.time
        lag = self._wall_start + self.time - now
        if lag > 0:
            time.sleep(lag)

    @property
    def time(self) -> float:
        """Simulated time stepped so far, seconds (excluding the not yet stepped remainder)."""
        return self._steps * self._step_ns / _NS_PER_S

    # -- joints ------------------------------------------------------------------------------

    def add_joint(
        self,
        urdf_joint: str,
        direction: int,
        mounting_offset_ticks: int,
        physics: ServoPhysics,
        initial_angle: float,
        backlash: float = 0.0,
        servo: DCServo | None = None,
    ) -> PyBulletJoint:
        """Put a servo on ``urdf_joint`` and return its shaft.

        ``direction`` is +1 when the URDF angle grows with ticks, -1 when the servo is mounted
        the other way round; ``mounting_offset_ticks`` the tick at which the URDF angle is zero.
        The joint is teleported to the shaft angle ``initial_angle`` (rad), which must map inside
        the URDF limits, and starts limp. ``backlash``: radians of play between the servo's output
        and the link (:class:`PyBulletJoint`). ``servo``: the DC motor that turns it
        (:class:`~nicu_arm.simulator.motor.DCMotorJoint`, no backlash; ``physics`` then gives
        its stall torque and no-load speed, :func:`~nicu_arm.simulator.dc_motor.dc_physics`);
        without one the ideal motor. The first DC motor switches PyBullet's default body damping
        (0.04 on every link's speed) off: in that world the gearboxes' friction damps the arm
        (with it, BAM's dropped pendulum came to rest 0.07 rad from the model's).
        """
        if direction not in (1, -1):
            raise ValueError(f"direction must be +1 or -1, not {direction}")
        info = self._movable(urdf_joint)
        if urdf_joint in self._joints:
            raise ValueError(f"joint {urdf_joint!r} already has a servo")
        joint: PyBulletJoint
        if servo is not None:
            if backlash > 0:
                raise ValueError("the DC motor models no backlash; use the ideal motor")
            joint = DCMotorJoint(
                self, info, direction, mounting_offset_ticks, physics, initial_angle, servo
            )
            if not self._motors.joints:  # the gearbox's friction is all the damping there is
                p.changeDynamics(
                    self.body_id,
                    -1,
                    linearDamping=0.0,
                    angularDamping=0.0,
                    physicsClientId=self.client_id,
                )
            self._motors.add(joint, info.index)
        else:
            joint = PyBulletJoint(
                self, info, direction, mounting_offset_ticks, physics, initial_angle, backlash
            )
        self._held.pop(info.index)
        self._joints[urdf_joint] = joint
        if backlash > 0:
            self._with_play.append(joint)
        joint.command(joint.drive)
        self.set_joint_angles({urdf_joint: joint.joint_angle(initial_angle)})
        return joint

    @property
    def joints(self) -> dict[str, PyBulletJoint]:
        """The servo joints by URDF joint name."""
        return dict(self._joints)

    @property
    def joint_names(self) -> list[str]:
        """Every movable URDF joint, in URDF order."""
        return [name for name, info in self._info.items() if info.movable]

    def joint_limits(self, urdf_joint: str) -> tuple[float, float]:
        """The URDF ``[lower, upper]`` limits of a joint, rad."""
        info = self._movable(urdf_joint)
        return info.lower, info.upper

    def joint_angle(self, urdf_joint: str) -> float:
        """The present URDF angle of a joint, rad."""
        return self.joint_state(self._movable(urdf_joint).index)[0]

    def set_joint_angles(self, angles: Mapping[str, float]) -> None:
        """Teleport joints to URDF angles (rad) at rest, for tests and calibration.

        Checks the URDF limits (PyBullet's reset does not) and re-sends the motor targets: servo
        joints keep their goal and, if driven, head back to it; joints without a servo are held
        at the new angle.
        """
        if self.before_access is not None:
            self.before_access()
        infos = [(self._movable(name), float(q)) for name, q in angles.items()]
        for info, q in infos:
            if info.lower <= info.upper and not info.lower <= q <= info.upper:
                raise ValueError(
                    f"{info.name} = {q:.4f} rad is outside its URDF limits "
                    f"[{info.lower:.4f}, {info.upper:.4f}]"
                )
        for info, q in infos:
            p.resetJointState(self.body_id, info.index, q, 0.0, physicsClientId=self.client_id)
            if info.index in self._held:
                self._held[info.index] = q
                self._hold(info.index)
            else:
                self._joints[info.name]._apply()
        self.revision += 1

    def _movable(self, urdf_joint: str) -> JointInfo:
        info = self._info.get(urdf_joint)
        if info is None or not info.movable:
            known = ", ".join(self.joint_names)
            raise KeyError(
                f"{self.urdf_path.name} has no movable joint {urdf_joint!r}; known: {known}"
            )
        return info

    def _hold(self, index: int) -> None:
        p.setJointMotorControl2(
            self.body_id,
            index,
            p.POSITION_CONTROL,
            targetPosition=self._held[index],
            targetVelocity=0.0,
            positionGain=0.5,
            velocityGain=1.0,
            force=HOLD_TORQUE_NM,
            physicsClientId=self.client_id,
        )

    def joint_state(self, index: int) -> tuple[float, float, float]:
        """(angle rad, velocity rad/s, applied motor torque N*m) of a URDF joint, cached."""
        if self.before_access is not None:
            self.before_access()
        if self._cache_revision != self.revision:
            indices = [info.index for info in self._info.values() if info.movable]
            states = p.getJointStates(self.body_id, indices, physicsClientId=self.client_id)
            self._cache = {i: (s[0], s[1], s[3]) for i, s in zip(indices, states, strict=True)}
            self._cache_revision = self.revision
        return self._cache[index]

    # -- geometry, obstacles -----------------------------------------------------------------

    def link_position(self, link_name: str) -> np.ndarray:
        """World position (m) of a URDF link's frame origin (the root's too), shape (3,)."""
        index = self._link_of(link_name)
        if index == -1:
            return self.link_pose(link_name)[:3, 3]
        if self.before_access is not None:
            self.before_access()
        position = p.getLinkState(
            self.body_id, index, computeForwardKinematics=True, physicsClientId=self.client_id
        )[4]
        return np.asarray(position, dtype=float)

    def _link_of(self, link_name: str) -> int:
        """PyBullet's index of a URDF link (-1 for the root)."""
        index = self._link_index.get(link_name)
        if index is None:
            known = ", ".join(self._link_index)
            raise KeyError(f"{self.urdf_path.name} has no link {link_name!r}; known: {known}")
        return index

    def link_pose(self, link_name: str) -> np.ndarray:
        """World pose of a URDF link's frame (the root's too, not its inertial frame): a (4, 4)
        homogeneous transform, metres."""
        if self.before_access is not None:
            self.before_access()
        index = self._link_of(link_name)
        cid = self.client_id
        if index == -1:  # PyBullet's base pose is its inertial frame, not the URDF link frame
            inertial = p.getBasePositionAndOrientation(self.body_id, physicsClientId=cid)
            local = p.getDynamicsInfo(self.body_id, -1, physicsClientId=cid)[3:5]
            position, orientation = p.multiplyTransforms(
                *inertial, *p.invertTransform(*local), physicsClientId=cid
            )
        else:
            state = p.getLinkState(
                self.body_id, index, computeForwardKinematics=True, physicsClientId=cid
            )
            position, orientation = state[4], state[5]
        pose = np.eye(4)
        pose[:3, :3] = np.reshape(p.getMatrixFromQuaternion(orientation), (3, 3))
        pose[:3, 3] = position
        return pose

    def parent_link(self, link_name: str) -> str:
        """The name of the link a URDF link hangs from (its joint's parent link)."""
        index = self._link_of(link_name)
        if index == -1:
            raise KeyError(f"{link_name!r} is the root link of {self.urdf_path.name}")
        parent = p.getJointInfo(self.body_id, index, physicsClientId=self.client_id)[16]
        return self.base_link if parent == -1 else self._info_by_index[parent].child_link

    def hide_link(self, link_name: str) -> None:
        """Make a link's visual shapes invisible to the renderers (physics unchanged)."""
        p.changeVisualShape(
            self.body_id,
            self._link_of(link_name),
            rgbaColor=[1.0, 1.0, 1.0, 0.0],
            physicsClientId=self.client_id,
        )

    def add_obstacle(self, position: Sequence[float], half_extents: Sequence[float]) -> int:
        """Add a static box centred at ``position`` (m, world frame) and return its body id."""
        if self.before_access is not None:
            self.before_access()
        cid = self.client_id
        extents = [float(v) for v in half_extents]
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=extents, physicsClientId=cid)
        visual = p.createVisualShape(
            p.GEOM_BOX, halfExtents=extents, rgbaColor=[0.8, 0.2, 0.2, 1.0], physicsClientId=cid
        )
        body: int = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=shape,
            baseVisualShapeIndex=visual,
            basePosition=[float(v) for v in position],
            physicsClientId=cid,
        )
        return body

    # -- lifetime ----------------------------------------------------------------------------

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self.client_id < 0

    def close(self) -> None:
        """Disconnect the PyBullet client; further calls fail. Safe to call twice."""
        if self.client_id >= 0:
            if p.isConnected(physicsClientId=self.client_id):
                p.disconnect(physicsClientId=self.client_id)
            self.client_id = -1

    def __enter__(self) -> PyBulletWorld:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

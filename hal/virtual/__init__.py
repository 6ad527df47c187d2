"""The virtual side of the bus: servos that answer Protocol 1.0 or 2.0 packets, the bus that
carries them on a simulated clock, simple joint models, and a pseudo-terminal server."""

from hal.packet_stream import InstructionPacket, ParsedPacket
from hal.protocol1 import (
    InstructionParser,
    checksum,
    encode_instruction,
    encode_status,
)
from hal.virtual.bus import ReplyFilter, ScheduledReply, VirtualBus, byte_time
from hal.virtual.joint_model import DriveCommand, JointModel, ShaftState, World
from hal.virtual.kinematic_joint import KinematicJoint, KinematicWorld
from hal.virtual.pty_server import PtyServer
from hal.virtual.servo import VirtualServo

__all__ = [
    "DriveCommand",
    "InstructionPacket",
    "InstructionParser",
    "JointModel",
    "KinematicJoint",
    "KinematicWorld",
    "ParsedPacket",
    "PtyServer",
    "ReplyFilter",
    "ScheduledReply",
    "ShaftState",
    "VirtualBus",
    "VirtualServo",
    "World",
    "byte_time",
    "checksum",
    "encode_instruction",
    "encode_status",
]

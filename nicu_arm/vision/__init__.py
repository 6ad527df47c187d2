"""Seeing the hand: ArUco markers, their detection and pose, camera hand sensing, the simulated
camera's assembly, and placing the camera in the robot's base frame (calibrate-camera)."""

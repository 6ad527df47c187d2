# nicu-arm joint calibration: ticks at URDF zero, direction, measured range
robot: nicu-mx2
backend: sim
created: '2026-12-15T17:57:59+00:00'
joints:
  arm_yaw:
    servo_id: 11
    zero_tick: 2048
    direction: 1
    min_tick: 1650
    max_tick: 2446
    ticks_per_revolution: 4096
  shoulder_pitch:
    servo_id: 12
    zero_tick: 2100
    direction: -1
    min_tick: 2100
    max_tick: 2726
    ticks_per_revolution: 4096
  shoulder_roll:
    servo_id: 13
    zero_tick: 1990
    direction: 1
    min_tick: 909
    max_tick: 2047
    ticks_per_revolution: 4096
  elbow:
    servo_id: 14
    zero_tick: 2048
    direction: -1
    min_tick: 2048
    max_tick: 3129
    ticks_per_revolution: 4096
  wrist_roll:
    servo_id: 15
    zero_tick: 2075
    direction: 1
    min_tick: 994
    max_tick: 3156
    ticks_per_revolution: 4096
  gripper:
    servo_id: 16
    zero_tick: 2048
    direction: 1
    min_tick: 2048
    max_tick: 2560
    ticks_per_revolution: 4096

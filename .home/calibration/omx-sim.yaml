# nicu-arm joint calibration: ticks at URDF zero, direction, measured range
robot: omx
backend: sim
created: '2026-12-15T18:01:15+00:00'
joints:
  joint1:
    servo_id: 11
    zero_tick: 2048
    direction: 1
    min_tick: 1308
    max_tick: 2788
    ticks_per_revolution: 4096
  joint2:
    servo_id: 12
    zero_tick: 2048
    direction: 1
    min_tick: 1763
    max_tick: 2446
    ticks_per_revolution: 4096
  joint3:
    servo_id: 13
    zero_tick: 2048
    direction: 1
    min_tick: 1422
    max_tick: 2105
    ticks_per_revolution: 4096
  joint4:
    servo_id: 14
    zero_tick: 2048
    direction: 1
    min_tick: 1536
    max_tick: 2219
    ticks_per_revolution: 4096
  gripper:
    servo_id: 15
    zero_tick: 2048
    direction: 1
    min_tick: 1657
    max_tick: 2439
    ticks_per_revolution: 4096

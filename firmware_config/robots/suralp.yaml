# SURALP (a full-size humanoid, Mahboob 2015 ch. 5): the right arm, 6 DOF.
# Coordinates: the URDF root link `base_link` (torso centre): x forward, y left, z up, metres.
name: suralp
description: >-
  SURALP full-size humanoid, right arm (6 DOF); simulated with Dynamixel MX servos on the virtual
  bus (4 x MX-64 for the shoulder and elbow, 2 x MX-28 for the wrist), not SURALP's own drives
urdf: suralp.urdf
base_link: base_link
hand_link: r_hand
bus:
  protocol: 1.0
  baudrate: 1000000        # bps on the wire
  return_delay_time: 0     # 2 us units; 0 = answer at once
# Joints in chain order; fields as in nicu.yaml. The learner uses the first four (ranges 90, 90,
# 45 and 90 degrees, thesis 5.3), placed so that the arm clears the torso by >= 13 mm.
joints:
  - {name: shoulder_pitch, servo_id: 1, model: MX-64, urdf_joint: r_shoulder_pitch, direction: 1, sim_mounting_offset: 2048, limits_deg: [-90, 0],      learn: true}
  - {name: shoulder_roll,  servo_id: 2, model: MX-64, urdf_joint: r_shoulder_roll,  direction: 1, sim_mounting_offset: 2048, limits_deg: [-90, 0],      learn: true}
  - {name: shoulder_yaw,   servo_id: 3, model: MX-64, urdf_joint: r_shoulder_yaw,   direction: 1, sim_mounting_offset: 2048, limits_deg: [-30, 15],     learn: true}
  - {name: elbow,          servo_id: 4, model: MX-64, urdf_joint: r_elbow,          direction: 1, sim_mounting_offset: 2048, limits_deg: [-90, 0],      learn: true}
  - {name: wrist_pitch,    servo_id: 5, model: MX-28, urdf_joint: r_wrist_pitch,    direction: 1, sim_mounting_offset: 2048, limits_deg: [-60, 60],     learn: false}
  - {name: wrist_roll,     servo_id: 6, model: MX-28, urdf_joint: r_wrist_roll,     direction: 1, sim_mounting_offset: 2048, limits_deg: [-90, 90],     learn: false}
home_deg: {shoulder_pitch: -45, shoulder_roll: -45, shoulder_yaw: -7.5, elbow: -45, wrist_pitch: 0, wrist_roll: 0}
# What the person calibrating sees when every URDF joint is at zero.
zero_pose: "arm hanging straight down beside the torso, elbow and wrist straight, palm facing the thigh"
# EEPROM settings written by `nicu-arm configure` (register units).
eeprom:
  max_torque: 1023
  temperature_limit: 75      # degC
  min_voltage_limit: 95      # 0.1 V
  max_voltage_limit: 160     # 0.1 V
  alarm_led: 36
  shutdown: 36               # overheating | overload cut torque
# Limits the safety layer enforces on every move.
safety:
  max_step_deg: 30           # largest change of one joint per command
  moving_speed: 0            # Moving Speed register for moves (0 = no-load speed); serial backend uses `serial_moving_speed`
  serial_moving_speed: 100   # ~11 rpm on the real arm
  torque_limit: 800          # Torque Limit register (0-1023)
  max_load_percent: 95
  load_trip_time_s: 0.5     # s above max_load_percent before the watchdog stops the arm
  max_temperature_c: 70
  min_voltage_v: 10.0
  max_voltage_v: 14.8
# Test sets of the learner (nicu_arm.learning.job.evaluator_for): the thesis' SURALP fixed set
# (5.3), points >= 16 cm apart, at most 60.
evaluation: {fixed_min_distance_m: 0.16, fixed_max_points: 60}

# The servo test bench of BAM (Duclusaud et al., ICRA 2025, arXiv 2410.08650; bam/testbench.py):
# one MX-64 turning a point-like mass on a massless arm about a horizontal axis (urdf/pendulum.urdf,
# 0.567 kg at 0.105 m; `sim:pendulum-mx64?load=KG@M` changes them). For comparing the simulated
# servo with BAM's identified model (python -m tools.bench_servo), not for learning.
# Coordinates: the URDF root link `base_link`, the servo's axis along x through its origin, z up,
# metres; the joint at 0 hangs the mass straight down.
name: pendulum-mx64
description: One MX-64 swinging a mass on an arm, the bench BAM identified its models on
urdf: pendulum.urdf
base_link: base_link
hand_link: load
bus:
  protocol: 1.0
  baudrate: 1000000        # bps on the wire
  return_delay_time: 0     # 2 us units; 0 = answer at once
supply_voltage_v: 12.0     # V on the servos' power lines (the simulator's default supply)
joints:
  - {name: shaft, servo_id: 1, model: MX-64, urdf_joint: shaft, direction: 1, sim_mounting_offset: 2048, limits_deg: [-170, 170], learn: true}
home_deg: {shaft: 0}
zero_pose: "the arm hanging straight down"
eeprom:
  max_torque: 1023
  temperature_limit: 75      # degC
  min_voltage_limit: 95      # 0.1 V
  max_voltage_limit: 160     # 0.1 V
  alarm_led: 36
  shutdown: 36               # overheating | overload cut torque
safety:
  max_step_deg: 180          # BAM's trajectories move up to 90 degrees between samples' goals
  moving_speed: 0            # no cap: the firmware's law alone, as on BAM's bench
  serial_moving_speed: 0
  torque_limit: 1023
  max_load_percent: 100
  load_trip_time_s: 0.5
  max_temperature_c: 70
  min_voltage_v: 10.0
  max_voltage_v: 14.8

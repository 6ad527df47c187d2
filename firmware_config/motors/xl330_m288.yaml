# Dynamixel XL330-M288 as a voltage-controlled DC motor behind its firmware's position law.
# Source of every number below unless a line says otherwise: BAM (Duclusaud, Passault, Padois,
# Ly, ICRA 2025, arXiv 2410.08650; Rhoban/bam, Apache-2.0): bam/dynamixel/actuator.py
# (XL330Actuator) and bam/params/xl330/m4.json, m6.json, identified from real XL330 recordings.
models: [XL330-M288]
firmware:
  # BAM: duty = P2 * error_ticks / (256 * 885): (4096 / 2 pi) / (256 * 885) = 0.0028774 duty per
  # rad per unit of Position P Gain (256: the divisor BAM observed, the manual says 128; 885: PWM
  # Limit). In 1.0 units (P1 = P2 * 8 / 128, hal.register_roles) that is 0.0028774 * 16:
  error_gain: 0.046039
  max_duty: 1.0
voltage_range_v: [3.7, 6.0]     # ROBOTIS e-manual, XL330-M288 operating voltage
default: m6
variants:
  m4:   # bam/params/xl330/m4.json
    kt_nm_per_a: 0.3861709980035537
    resistance_ohm: 3.402572641173151
    armature_kg_m2: 0.0018954552619850965
    friction:
      model: m4
      friction_base: 0.008758627618365112
      friction_stribeck: 7.508873888400355e-17
      load_friction_base: 0.06803357334088644
      load_friction_stribeck: 0.07381180834784251
      dtheta_stribeck: 2.5577016869227474
      alpha: 0.7601158768377835
      friction_viscous: 0.004621034970462603
  m6:   # bam/params/xl330/m6.json
    kt_nm_per_a: 0.36601349688984386
    resistance_ohm: 2.8113923539223227
    armature_kg_m2: 0.0018077432831600838
    friction:
      model: m6
      friction_base: 0.004771183165566
      friction_stribeck: 0.004676345799486616
      load_friction_motor: 0.2667860954283698
      load_friction_external: 8.515871897059342e-06
      load_friction_motor_stribeck: 1.0722918395099123e-05
      load_friction_external_stribeck: 0.08077928978935671
      load_friction_motor_quad: 0.009972471242139415
      load_friction_external_quad: 0.004902565732332559
      dtheta_stribeck: 2.890372094130307
      alpha: 8.683259907618984
      friction_viscous: 0.005359668274599504

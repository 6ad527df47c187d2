# Dynamixel MX-64 as a voltage-controlled DC motor behind its firmware's position law.
# Source of every number below unless a line says otherwise: BAM ("Better Actuator Models"),
# Duclusaud, Passault, Padois, Ly, "Extended Friction Models for the Physics Simulation of Servo
# Actuators", ICRA 2025, arXiv 2410.08650; repository Rhoban/bam (Apache-2.0):
# bam/dynamixel/actuator.py (MXActuator) and bam/params/mx64/m4.json, m6.json, identified from
# real MX-64 recordings on a pendulum bench. Units: N*m, A, ohm, kg*m^2, rad/s at the output shaft.
models: [MX-64, "MX-64(2.0)"]   # the 2.0 firmware's gains reach the law in 1.0 units (P/8 = P2/128)
firmware:
  error_gain: 0.158     # duty per rad of error per unit of P Gain; BAM, measured with an oscilloscope
  max_duty: 0.9625      # the firmware's largest duty; BAM, oscilloscope
voltage_range_v: [10.0, 14.8]   # ROBOTIS e-manual, MX-64 operating voltage
default: m6
variants:
  m4:   # bam/params/mx64/m4.json
    kt_nm_per_a: 1.6631556605652682
    resistance_ohm: 3.1560000816605682
    armature_kg_m2: 0.010961212217454795
    friction:
      model: m4
      friction_base: 0.061549466501679174
      friction_stribeck: 0.02389528618121147
      load_friction_base: 1.9611119490261663e-10
      load_friction_stribeck: 0.23428996680337053
      dtheta_stribeck: 1.5205782308422509
      alpha: 1.3344007931759223
      friction_viscous: 0.014754905791636505
  m6:   # bam/params/mx64/m6.json
    kt_nm_per_a: 1.6016832750318712
    resistance_ohm: 2.3164043271967447
    armature_kg_m2: 0.012265893049213158
    friction:
      model: m6
      friction_base: 6.217919698787649e-07
      friction_stribeck: 0.12269525980968875
      load_friction_motor: 0.3114720375111298
      load_friction_external: 2.0462014258729542e-08
      load_friction_motor_stribeck: 0.18774381222411038
      load_friction_external_stribeck: 0.014065853481003015
      load_friction_motor_quad: 0.006908512882777861
      load_friction_external_quad: 0.009999980627672081
      dtheta_stribeck: 2.575277366960116
      alpha: 0.8409018066017007
      friction_viscous: 0.02533701181690149

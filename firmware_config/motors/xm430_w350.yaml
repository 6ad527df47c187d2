# Dynamixel XM430-W350 as a voltage-controlled DC motor behind its firmware's position law.
# No identification exists (BAM has no XM430-W350): the motor is derived from the datasheet ratings
# at the rated 12 V, the friction and armature scaled from BAM's identified MX-64 (m4).
#   stall torque 4.1 N*m, no-load speed 46 rpm, gear 353.5:1: the control table
#     (firmware_config/control_tables/), ROBOTIS e-manual;
#   stall current 2.3 A: ROBOTIS e-manual, XM430-W350: stall current 2.3 A at 12 V.
#   kt = V / no-load speed = 12 / (46 rpm = 4.8171 rad/s); R = V / stall current = 12 / 2.3
#     (applied to the MX-64's ratings, 63 rpm and 4.1 A, these give kt 1.82 and R 2.93 where BAM
#     identified 1.60 and 2.32).
#   armature = MX-64 m6's 0.012266 kg*m^2 x (stall torque / 6.0) x (gear / 200) (checked on BAM's own
#     MX-106 and XL330: this rule gives 26 % and 15 % less than they identified).
#   friction: BAM's MX-64 m4 (bam/params/mx64/m4.json, Apache-2.0; Duclusaud et al., ICRA 2025,
#     arXiv 2410.08650), its torques (friction_base, friction_stribeck, friction_viscous) scaled by
#     stall torque / 6.0 = 0.6833, its dimensionless load coefficients and Stribeck shape kept.
models: [XM430-W350]
firmware:   # assumed the XL330's (the same X-series firmware; see xl330_m288.yaml)
  error_gain: 0.046039
  max_duty: 1.0
voltage_range_v: [10.0, 14.8]   # ROBOTIS e-manual, operating voltage
default: m4
variants:
  m4:   # derived (see above)
    kt_nm_per_a: 2.49112
    resistance_ohm: 5.21739
    armature_kg_m2: 0.0148146
    friction:
      model: m4
      friction_base: 0.0420588
      friction_stribeck: 0.0163284
      load_friction_base: 1.96111e-10
      load_friction_stribeck: 0.23429
      dtheta_stribeck: 1.52058
      alpha: 1.3344
      friction_viscous: 0.0100825

# Dynamixel MX-28, Protocol 1.0 control table.
# Source: ROBOTIS e-manual, see shared reference dynamixel-mx.md.
# Fields: address and size in bytes; access R or RW; area eeprom or ram;
# initial = value after power-on (null: set by the servo at run time);
# range = [min, max] accepted by WRITE (null for read-only registers); unit.
model: MX-28
model_number: 29
protocol: 1.0
physical:  # at 12 V
  stall_torque_nm: 2.5
  no_load_speed_rpm: 55
  gear_ratio: 193
  mass_kg: 0.072
  ticks_per_revolution: 4096
  speed_unit_rpm: 0.114
registers:
  - {name: model_number, address: 0, size: 2, access: R, area: eeprom, initial: 29, range: null, unit: "", description: "Model Number"}
  - {name: firmware_version, address: 2, size: 1, access: R, area: eeprom, initial: 41, range: null, unit: "", description: "Firmware Version"}
  - {name: id, address: 3, size: 1, access: RW, area: eeprom, initial: 1, range: [0, 253], unit: "", description: "ID; 254 (0xFE) is broadcast"}
  - {name: baud_rate, address: 4, size: 1, access: RW, area: eeprom, initial: 34, range: [0, 252], unit: "", description: "bps = 2,000,000 / (value + 1) for 0-249; 250 = 2.25 M, 251 = 2.5 M, 252 = 3 M"}
  - {name: return_delay_time, address: 5, size: 1, access: RW, area: eeprom, initial: 250, range: [0, 254], unit: "2 us", description: "Delay before the status packet"}
  - {name: cw_angle_limit, address: 6, size: 2, access: RW, area: eeprom, initial: 0, range: [0, 4095], unit: "tick", description: "Lowest allowed Goal Position"}
  - {name: ccw_angle_limit, address: 8, size: 2, access: RW, area: eeprom, initial: 4095, range: [0, 4095], unit: "tick", description: "Highest allowed Goal Position"}
  - {name: temperature_limit, address: 11, size: 1, access: RW, area: eeprom, initial: 80, range: [10, 99], unit: "degC", description: "Above it: Overheating error bit"}
  - {name: min_voltage_limit, address: 12, size: 1, access: RW, area: eeprom, initial: 60, range: [50, 250], unit: "0.1 V", description: "Below it: Input Voltage error bit"}
  - {name: max_voltage_limit, address: 13, size: 1, access: RW, area: eeprom, initial: 160, range: [50, 250], unit: "0.1 V", description: "Above it: Input Voltage error bit"}
  - {name: max_torque, address: 14, size: 2, access: RW, area: eeprom, initial: 1023, range: [0, 1023], unit: "0.1 %", description: "Copied to Torque Limit at power-on"}
  - {name: status_return_level, address: 16, size: 1, access: RW, area: eeprom, initial: 2, range: [0, 2], unit: "", description: "0: PING only; 1: PING and READ; 2: every instruction"}
  - {name: alarm_led, address: 17, size: 1, access: RW, area: eeprom, initial: 36, range: [0, 127], unit: "", description: "Error-bit mask that blinks the LED"}
  - {name: shutdown, address: 18, size: 1, access: RW, area: eeprom, initial: 36, range: [0, 127], unit: "", description: "Error-bit mask that cuts torque (Torque Limit set to 0)"}
  - {name: multi_turn_offset, address: 20, size: 2, access: RW, area: eeprom, initial: 0, range: [-24576, 24576], unit: "tick", signed: true, description: "Multi-turn mode only; signed"}
  - {name: resolution_divider, address: 22, size: 1, access: RW, area: eeprom, initial: 1, range: [1, 4], unit: "", description: "Multi-turn mode only"}
  - {name: torque_enable, address: 24, size: 1, access: RW, area: ram, initial: 0, range: [0, 1], unit: ""}
  - {name: led, address: 25, size: 1, access: RW, area: ram, initial: 0, range: [0, 1], unit: ""}
  - {name: d_gain, address: 26, size: 1, access: RW, area: ram, initial: 0, range: [0, 254], unit: "", description: "Kd = D * 4 / 1000"}
  - {name: i_gain, address: 27, size: 1, access: RW, area: ram, initial: 0, range: [0, 254], unit: "", description: "Ki = I * 1000 / 2048"}
  - {name: p_gain, address: 28, size: 1, access: RW, area: ram, initial: 32, range: [0, 254], unit: "", description: "Kp = P / 8"}
  - {name: goal_position, address: 30, size: 2, access: RW, area: ram, initial: null, range: [0, 4095], unit: "tick", description: "Outside [CW, CCW] Angle Limit: Angle Limit error bit, goal not taken"}
  - {name: moving_speed, address: 32, size: 2, access: RW, area: ram, initial: 0, range: [0, 2047], unit: "0.114 rpm", description: "Joint mode 0-1023; 0 = no speed control (maximum speed)"}
  - {name: torque_limit, address: 34, size: 2, access: RW, area: ram, initial: 1023, range: [0, 1023], unit: "0.1 %", description: "Initialised from Max Torque"}
  - {name: present_position, address: 36, size: 2, access: R, area: ram, initial: null, range: null, unit: "tick"}
  - {name: present_speed, address: 38, size: 2, access: R, area: ram, initial: null, range: null, unit: "0.114 rpm", description: "0-2047, bit 10 = direction (set = CW)"}
  - {name: present_load, address: 40, size: 2, access: R, area: ram, initial: null, range: null, unit: "0.1 %", description: "0-2047, bit 10 = direction (set = CW)"}
  - {name: present_voltage, address: 42, size: 1, access: R, area: ram, initial: null, range: null, unit: "0.1 V"}
  - {name: present_temperature, address: 43, size: 1, access: R, area: ram, initial: null, range: null, unit: "degC"}
  - {name: registered, address: 44, size: 1, access: R, area: ram, initial: 0, range: null, unit: "", description: "1 while a REG_WRITE waits for ACTION"}
  - {name: moving, address: 46, size: 1, access: R, area: ram, initial: 0, range: null, unit: "", description: "1 while moving toward the goal"}
  - {name: lock, address: 47, size: 1, access: RW, area: ram, initial: 0, range: [0, 1], unit: "", description: "1 locks the EEPROM until power cycle"}
  - {name: punch, address: 48, size: 2, access: RW, area: ram, initial: 0, range: [0, 1023], unit: "", description: "Minimum drive current threshold"}
  - {name: realtime_tick, address: 50, size: 2, access: R, area: ram, initial: null, range: null, unit: "ms", description: "Millisecond counter"}
  - {name: goal_acceleration, address: 73, size: 1, access: RW, area: ram, initial: 0, range: [0, 254], unit: "8.583 deg/s^2", description: "0 = no acceleration control"}

# Macro-benchmark mission (1-h) at a 1 kHz IMU: drive_1h.yaml with only the IMU rate changed, to show
# that `smooth` (IMU streamed) needs the same memory at any IMU rate. The drive of drive_1h.yaml:
# 180 s from 300 s. Run by benchmarks/macro.sh; format in docs/SCENARIOS.md.
#
# Length: 176 s of start and stop (120 s static, speed-up to 12 m/s, 30 s cruise, the final
# 13 s stop) + 19 x 173.5 s of the repeated block + 127.5 s static at the end = 3600 s.
# Unlike default.yaml the block is level on average: the 2.665 deg descent at 18 m/s for
# 20 s undoes the 4 deg climb at 12 m/s for 20 s (18 sin 2.665 deg = 12 sin 4 deg), so a
# 10 h drive stays near the start height instead of sinking by ~6.6 m per block.
name: drive_1h_1khz
description: 1-h land drive, industrial MEMS IMU, 1 kHz, GNSS 1 Hz, 60 s outages every 180 s
seed: 1

start:
  sow: 356400.0
  llh_deg: [30.5278, 114.3556, 23.0]
  rpy_deg: [0.0, 0.0, 30.0]
  speed_mps: 0.0

trajectory:
  transition_s: 1.0
  segments:
    - static: {duration_s: 120}
    - accelerate: {speed_mps: 12, accel_mps2: 1.0}
    - cruise: {duration_s: 30}
    - repeat:
        count: 19
        segments:                    # 173.5 s, heading +180 deg, level on average
          - turn: {angle_deg: 90, rate_deg_s: 12}
          - cruise: {duration_s: 25}
          - climb: {pitch_deg: 4, duration_s: 20}
          - cruise: {duration_s: 15}
          - turn: {angle_deg: -60, rate_deg_s: 10}
          - accelerate: {speed_mps: 18, accel_mps2: 1.0}
          - cruise: {duration_s: 35}
          - descend: {pitch_deg: 2.665462, duration_s: 20}
          - turn: {angle_deg: 150, rate_deg_s: 15}
          - decelerate: {speed_mps: 12, accel_mps2: 1.5}
          - cruise: {duration_s: 20}
    - decelerate: {speed_mps: 0, accel_mps2: 1.0}
    - static: {duration_s: 127.5}

imu:
  rate_hz: 1000
  preset: industrial

gnss:
  rate_hz: 1
  std_ned_m: [0.3, 0.3, 0.5]
  lever_arm_m: [0.5, 0.2, -1.2]

outages:
  periodic: {start_s: 300, length_s: 60, period_s: 180}

initial_errors:
  position_std_m: [0.5, 0.5, 1.0]
  velocity_std_mps: [0.05, 0.05, 0.05]
  attitude_std_deg: [0.1, 0.1, 0.5]

output:
  calibration: lab   # as the bundled scenarios: scale factor, misalignment, nonlinearity calibrated

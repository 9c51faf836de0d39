# Land-vehicle constraints (issue 8): a vehicle that never stops. The same roads, IMU,
# mounting (1 deg pitch, 2 deg yaw), GNSS and outages as car_industrial.yaml, but the car is
# already moving at t = 0 and never slows below 6 m/s: no still interval exists, so ZUPT and
# ZARU must find none (the still detector's speed veto) and any gain comes from NHC alone.
# Format: docs/SCENARIOS.md.
name: car_nonstop
description: 20-min drive that never stops, industrial MEMS, IMU mounted 1 deg pitch / 2 deg yaw
seed: 1

start:
  sow: 356400.0
  llh_deg: [30.5278, 114.3556, 23.0]
  rpy_deg: [0.0, 0.0, 30.0]
  speed_mps: 12.0

trajectory:
  transition_s: 1.0
  segments:
    - cruise: {duration_s: 60}
    - repeat:
        count: 5
        segments:
          - turn: {angle_deg: 90, rate_deg_s: 12}
          - cruise: {duration_s: 25}
          - climb: {pitch_deg: 3, duration_s: 20}
          - accelerate: {speed_mps: 17, accel_mps2: 1.0}
          - cruise: {duration_s: 30}
          - turn: {angle_deg: -60, rate_deg_s: 10}
          - decelerate: {speed_mps: 6, accel_mps2: 1.5}
          - cruise: {duration_s: 15}
          - turn: {angle_deg: 120, rate_deg_s: 12}
          - accelerate: {speed_mps: 12, accel_mps2: 1.0}
          - descend: {pitch_deg: 3, duration_s: 20}
          - cruise: {duration_s: 35}
          - turn: {angle_deg: -150, rate_deg_s: 15}
          - cruise: {duration_s: 20}
    - cruise: {duration_s: 20.833333333333}   # 1200 s in total

imu:
  rate_hz: 200
  preset: industrial
  mounting_rpy_deg: [0.0, 1.0, 2.0]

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
  calibration: lab

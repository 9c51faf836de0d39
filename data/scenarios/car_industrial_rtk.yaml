# Land-vehicle constraints (issue 8): a 20-min town and country drive with stops, four of them
# inside GNSS outages, an industrial MEMS IMU at 200 Hz mounted 2 deg off in yaw and 1 deg in
# pitch from the car's axes, RTK-grade GNSS 1 Hz (0.02/0.02/0.03 m), a 60 s outage every 180 s
# from 300 s (the outage at 840 s holds no stop: NHC alone). Format: docs/SCENARIOS.md.
# Same drive, IMU and seed as car_industrial.yaml: only the GNSS noise differs, to see how the
# smoothers' gain from the constraints depends on the GNSS-aided error at the outages' edges.
#
# Stops (s from the start): 0-60, 305-325 (outage 300-360), 482-502 (outage 480-540),
# 573-588, 688-713 (outage 660-720), 973-993, 1062-1074 (outage 1020-1080), 1162-1200.
name: car_industrial_rtk
description: 20-min drive with 8 stops (4 in outages), industrial MEMS, IMU mounted 1 deg pitch / 2 deg yaw, RTK-grade GNSS
seed: 1

start:
  sow: 356400.0
  llh_deg: [30.5278, 114.3556, 23.0]
  rpy_deg: [0.0, 0.0, 30.0]          # the car's attitude; the IMU's is turned by the mounting
  speed_mps: 0.0

trajectory:
  transition_s: 1.0
  segments:
    - static: {duration_s: 60}
    - accelerate: {speed_mps: 12, accel_mps2: 1.0}
    - cruise: {duration_s: 40}
    - turn: {angle_deg: 90, rate_deg_s: 12}
    - cruise: {duration_s: 30}
    - climb: {pitch_deg: 3, duration_s: 20}
    - accelerate: {speed_mps: 16, accel_mps2: 1.0}
    - cruise: {duration_s: 60}
    - turn: {angle_deg: -60, rate_deg_s: 10}
    - cruise: {duration_s: 50}
    - decelerate: {speed_mps: 0, accel_mps2: 1.5}
    - static: {duration_s: 20}             # stop in the outage 300-360 s
    - accelerate: {speed_mps: 12, accel_mps2: 1.0}
    - cruise: {duration_s: 15}
    - turn: {angle_deg: 120, rate_deg_s: 15}
    - cruise: {duration_s: 40}
    - descend: {pitch_deg: 3, duration_s: 20}
    - accelerate: {speed_mps: 18, accel_mps2: 1.0}
    - cruise: {duration_s: 40}
    - decelerate: {speed_mps: 0, accel_mps2: 1.5}
    - static: {duration_s: 20}             # stop in the outage 480-540 s
    - accelerate: {speed_mps: 12, accel_mps2: 1.0}
    - turn: {angle_deg: 90, rate_deg_s: 12}
    - cruise: {duration_s: 40}
    - decelerate: {speed_mps: 0, accel_mps2: 1.5}
    - static: {duration_s: 15}             # stop with GNSS
    - accelerate: {speed_mps: 15, accel_mps2: 1.0}
    - cruise: {duration_s: 30}
    - turn: {angle_deg: -90, rate_deg_s: 12}
    - cruise: {duration_s: 20}
    - climb: {pitch_deg: 4, duration_s: 15}
    - decelerate: {speed_mps: 0, accel_mps2: 1.5}
    - static: {duration_s: 25}             # stop in the outage 660-720 s
    - accelerate: {speed_mps: 12, accel_mps2: 1.0}
    - cruise: {duration_s: 30}
    - turn: {angle_deg: 150, rate_deg_s: 15}
    - cruise: {duration_s: 40}
    - accelerate: {speed_mps: 18, accel_mps2: 1.0}
    - cruise: {duration_s: 30}
    - turn: {angle_deg: 60, rate_deg_s: 10}  # the outage 840-900 s holds no stop
    - cruise: {duration_s: 40}
    - descend: {pitch_deg: 3, duration_s: 20}
    - decelerate: {speed_mps: 8, accel_mps2: 1.0}
    - turn: {angle_deg: -90, rate_deg_s: 8}
    - cruise: {duration_s: 30}
    - decelerate: {speed_mps: 0, accel_mps2: 1.0}
    - static: {duration_s: 20}             # stop with GNSS
    - accelerate: {speed_mps: 14, accel_mps2: 1.0}
    - cruise: {duration_s: 15}
    - turn: {angle_deg: 90, rate_deg_s: 12}
    - cruise: {duration_s: 20}
    - decelerate: {speed_mps: 0, accel_mps2: 1.5}
    - static: {duration_s: 12}             # stop in the outage 1020-1080 s
    - accelerate: {speed_mps: 10, accel_mps2: 1.0}
    - cruise: {duration_s: 30}
    - turn: {angle_deg: 45, rate_deg_s: 10}
    - cruise: {duration_s: 30}
    - decelerate: {speed_mps: 0, accel_mps2: 1.0}
    - static: {duration_s: 38.25}          # 1200 s in total

imu:
  rate_hz: 200
  preset: industrial
  mounting_rpy_deg: [0.0, 1.0, 2.0]      # the IMU in the car: pitch 1 deg, yaw 2 deg

gnss:
  rate_hz: 1
  std_ned_m: [0.02, 0.02, 0.03]     # RTK grade; also the std written in gnss.txt
  lever_arm_m: [0.5, 0.2, -1.2]

outages:
  periodic: {start_s: 300, length_s: 60, period_s: 180}

initial_errors:
  position_std_m: [0.5, 0.5, 1.0]
  velocity_std_mps: [0.05, 0.05, 0.05]
  attitude_std_deg: [0.1, 0.1, 0.5]

output:
  calibration: lab

# car_industrial.yaml with a wheel-speed sensor (issue 8, odometer): the same drive, seed, IMU,
# GNSS and outages (the odometer draws from its own random stream, so imu.txt's increments and
# gnss.txt are those of car_industrial), plus an 8th IMU-file column with the rear-axle
# forward speed. Format: docs/SCENARIOS.md.
#
# The sensor: the rear-axle speed of the ABS rings as a car's CAN bus gives it. 0.03 m/s of
# white noise per record: a 48-tooth ring on a 2 m tyre has a 4 cm tooth pitch; over a 20 ms
# CAN period at 10-15 m/s some 5-7 teeth pass, and the edge timing and tooth-pitch errors
# give 1-3 cm/s, plus tyre vibration. The scale: the rolling radius differs from its
# nominal value by tyre pressure, load and wear, typically 0.5-2 %; here +0.8 %
# (v = 1.008 x reading, the estimators' convention), with a 2 % prior. The IMU sits in the
# boot 0.5 m above the rear-axle middle (no forward offset: the simulated car moves the IMU
# centre without side slip, so the constraint point must lie straight above or below it).
#
# Stops (s from the start): 0-60, 305-325 (outage 300-360), 482-502 (outage 480-540),
# 573-588, 688-713 (outage 660-720), 973-993, 1062-1074 (outage 1020-1080), 1162-1200.
name: car_industrial_odometer
description: car_industrial with a rear-axle wheel speed (0.03 m/s, +0.8 % scale)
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

odometer:
  enabled: true
  std_mps: 0.03                          # white, per 200 Hz record, while moving
  scale_ppm: 8000                        # v = (1 + 0.008) x reading
  scale_std_ppm: 20000                   # the prior written into config.yaml
  lever_arm_m: [0.0, 0.0, 0.5]           # IMU centre -> rear-axle middle, body FRD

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

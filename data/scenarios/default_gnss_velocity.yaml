# The reference land drive (default.yaml) with GNSS velocity: every fix also carries the
# antenna's velocity with 0.05 m/s white noise per axis (gnss.txt in the 13-column layout).
# Everything else is default.yaml's. Format: docs/SCENARIOS.md.
name: default_gnss_velocity
description: default.yaml with GNSS velocity at 0.05 m/s std (1 Hz)
seed: 1

start:
  sow: 356400.0                      # GPS seconds of week of the first IMU epoch
  llh_deg: [30.5278, 114.3556, 23.0] # IMU centre: lat, lon [deg], ellipsoidal height [m]
  rpy_deg: [0.0, 0.0, 30.0]          # roll, pitch, yaw [deg]
  speed_mps: 0.0

trajectory:
  transition_s: 1.0                  # raised-cosine edges of every rate change
  segments:
    - static: {duration_s: 120}
    - accelerate: {speed_mps: 12, accel_mps2: 1.0}
    - cruise: {duration_s: 30}
    - repeat:
        count: 5
        segments:
          - turn: {angle_deg: 90, rate_deg_s: 12}
          - cruise: {duration_s: 25}
          - climb: {pitch_deg: 4, duration_s: 20}
          - cruise: {duration_s: 15}
          - turn: {angle_deg: -60, rate_deg_s: 10}
          - accelerate: {speed_mps: 18, accel_mps2: 1.0}
          - cruise: {duration_s: 30}
          - descend: {pitch_deg: 3, duration_s: 25}
          - turn: {angle_deg: 150, rate_deg_s: 15}
          - decelerate: {speed_mps: 12, accel_mps2: 1.5}
          - cruise: {duration_s: 20}
    - decelerate: {speed_mps: 0, accel_mps2: 1.0}
    - static: {duration_s: 156.5}    # 1200 s in total

imu:
  rate_hz: 200
  preset: industrial

gnss:
  rate_hz: 1
  std_ned_m: [0.3, 0.3, 0.5]
  lever_arm_m: [0.5, 0.2, -1.2]      # antenna in the body frame, forward-right-down [m]
  velocity_std_mps: 0.05             # NED velocity white noise [m/s]

outages:
  periodic: {start_s: 300, length_s: 60, period_s: 180}

initial_errors:
  position_std_m: [0.5, 0.5, 1.0]
  velocity_std_mps: [0.05, 0.05, 0.05]
  attitude_std_deg: [0.1, 0.1, 0.5]

output:
  # The IMU is laboratory-calibrated: config.yaml carries its scale factors, misalignment and
  # nonlinearity, which the pipeline compensates before the INS; the turn-on biases are left to
  # the estimators (the seed paper's "INS/GNSS with compensation").
  calibration: lab

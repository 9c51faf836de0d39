# memsgins configuration for a real recording: rtklibexplorer's "walk_0827" (a handheld
# low-cost MEMS IMU and an RTK receiver carried while walking in tight turns in a backyard,
# 134 s). The data stay in ../shared/data/rtklibexplorer_walk_0827 beside the checkout (BSD 3-Clause, see the
# LICENSE there); paths are relative to this file: data/real/ -> ../../../shared/data/...
#
# Time scale of the IMU's time column (established from the data):
#   The IMU file counts seconds since 1970 (1756402240.961 ... 1756402375.232); the GNSS file
#   gives GPST dates (2025/08/28 17:30:39.749 ... 17:32:53.499 = 408639.749 ... 408773.499 s of
#   GPS week 2381). Read as UTC, the IMU would start at 408658.961 GPS s (18 leap seconds
#   later); read as GPS time counted from 1970, at 408640.961.
#   Test: the yaw rate the gyros measure (body down axis, -gyro_z of the sensor after the
#   mounting rotation) against the course rate of the GNSS track (from the RTKLIB velocities
#   and, independently, from position differences, epochs faster than 0.4 m/s), correlated
#   over the 406 moving GNSS intervals for clock offsets from -25 to +25 s:
#     IMU column = GPS time (offset 0):            correlation 0.81
#     best offset +0.21 s (velocities) / +0.34 s (positions): correlation 0.857 / 0.854
#     IMU column = UTC (offset -18 s):             correlation -0.10 (no match)
#   First motion agrees: the IMU starts moving 9.2 s after its first record (408650.2 s read
#   as GPS time), the GNSS antenna rises and moves from 408651.3 s on.
#   So the column is GPS time counted from 1970 (time: unix_gps), not UTC.
#   The residual lag of the yaw rate behind the course rate (0.2-0.35 s) is not a clock
#   offset: a walker's path turns after his body (and the handheld device) does. The
#   estimators say so: with the IMU shifted by time_offset_s (and the noise below), the
#   smoother's final cost is 709 at 0 s, 730 at -0.05, 957 at +0.05, 1009 at -0.1, 1482 at
#   +0.1 and 3324 at -0.25 s (KF mean NIS 4.4, 4.2, 5.5, 5.1, 8.0, 12.2). So no offset.
memsgins: 1

input:
  imu_path: ../../../shared/data/rtklibexplorer_walk_0827/imu_1730_sf.csv
  # Mean rate of the file (intervals of 6, 7, 8 and 9 ms); 1.5 nominal intervals = 9.9 ms,
  # so the 9 ms intervals are not gaps.
  imu_rate_hz: 152
  imu_max_gap_s: 0.1
  imu_format:
    header_lines: 0
    time_column: 1
    time: unix_gps
    time_offset_s: 0
    accel_columns: [2, 3, 4]     # g
    gyro_columns: [5, 6, 7]      # rad/s; columns 8-11 are unused zeros
    accel_unit: g                # 9.80665 m/s^2
    gyro_unit: rad/s
    # The recording's tools rotate the IMU into the body frame with roll, pitch, yaw
    # [180, 0, -90] deg: body = Rz(-90) Rx(180) sensor = (-y, -x, -z) of the sensor.
    # At rest the sensor's z reads +1.01 g, so body down reads -1.01 g, as a level FRD body.
    mounting_rpy_deg: [180, 0, -90]
  gnss_path: ../../../shared/data/rtklibexplorer_walk_0827/gnss_1730_sf.pos
  gnss_format: rtklib_pos
  gnss_quality: [1, 2]           # fixed and float epochs
  # RTKLIB reports about 1 cm for fixed and float epochs alike; float positions are good to
  # decimetres, and the unknown 5 cm lever arm adds to both. Lower bounds per Q = 1..6:
  gnss_min_std_m: [0.03, 0.3, 1.0, 1.0, 3.0, 0.5]

output:
  dir: ../../out/walk
  formats: [nav, csv, kml, sbet]

# No initial_state section: no initial attitude, so the pipeline aligns (levelling on the
# still start, heading from the GNSS course once the walker moves). The walk starts still for
# only 2 s (the device is touched at 3.2 s, then lifted at 9 s) and the walker goes at
# 1.0-1.3 m/s, below the alignment's defaults (5 s still, 2 m/s course).
alignment:
  min_gnss_speed_mps: 0.8
  min_still_s: 2
  # A hand-held phone points where it is held, not where it walks: 28 deg RMS off the GNSS
  # track on this recording. The GNSS-course heading gets that much std.
  course_model_std_deg: 20

imu_noise:
  # The recording's tools quote gyro 0.0038 deg/s/sqrt(Hz) = 0.228 deg/sqrt(h) and
  # accelerometer 70 ug/sqrt(Hz) = 6.86e-4 m/s^2/sqrt(Hz) = 0.0412 m/s/sqrt(h).
  arw_deg_per_sqrt_h: 0.228
  vrw_mps_per_sqrt_h: 0.0412
  # A low-cost MEMS IMU carried by hand: its scale-factor and misalignment errors in tight
  # turns (1 rad/s) and the low-pass filtering of the recording's tools act as biases that
  # change within minutes. With 10 deg/h, 1 mg, 1 h the KF rejects 75 of 387 fixes (mean NIS
  # 12.4) and the smoother's final cost is 2307; with the values below 30 (mean NIS 4.4), 709.
  gyro_bias_std_deg_per_h: 50
  accel_bias_std_mgal: 3000
  corr_time_h: 0.1

initial_std:
  # Turn-on biases of a low-cost part, uncalibrated: 0.1 deg/s and 15 mg (at rest the
  # accelerometer reads 1.011 g where normal gravity is 0.999 g).
  gyro_bias_deg_per_h: 360
  accel_bias_mgal: 15000

gnss:
  # The antenna is about 5 cm from the IMU in an unknown direction: 0 here, and the 5 cm
  # are in the GNSS std floor above instead.
  lever_arm_frd_m: [0, 0, 0]
  # A 15 s GNSS outage imposed in the middle of the walk (GPS seconds of week 2381), inside
  # the fixed part of the solution.
  outages: [[408700, 408715]]

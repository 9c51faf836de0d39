// Output folders of gnss-ins-sim (Aceinna's open-source GNSS/INS simulator) as IMU, GNSS and
// truth input. The simulator saves one CSV per quantity, with one header line of
// "name (unit)" columns; sensor files carry the run number ("-0" for the first run):
//   time.csv              time (sec)                           IMU sample times, from 0
//   gyro-<run>.csv        gyro_x/y/z (deg/s)                   body-frame angular rate
//   accel-<run>.csv       accel_x/y/z (m/s^2)                  body-frame specific force
//   gps_time.csv          gps_time (sec)                       GPS sample times
//   gps-<run>.csv         gps_lat (deg), gps_lon (deg), gps_alt (m), gps_vN/vE/vD (m/s)
//   gps_visibility.csv    1 visible, 0 not (optional; invisible fixes are dropped)
//   ref_pos.csv           ref_pos_lat (deg), ref_pos_lon (deg), ref_pos_alt (m)
//   ref_vel.csv           ref_vel_x/y/z (m/s), NED
//   ref_att_euler.csv     ref_Yaw, ref_Pitch, ref_Roll (deg), ZYX
// The body frame is forward-right-down, as in memsgins. The units are read from the headers
// (deg/s or rad/s, deg or rad), so either convention is accepted; positions in metres
// (gnss-ins-sim's ref_frame = 1, a virtual inertial frame) are refused.
//
// The rates become increments by the trapezoid over each interval (io/imu_csv.h); the GPS
// positions get the std given in the options (the files carry none; gnss-ins-sim's default
// GPS error is 5, 5, 7 m). time_offset_s is added to every time (the simulator starts at 0;
// an offset puts the data on a GPS seconds-of-week scale). The truth needs ref_pos, ref_vel
// and ref_att_euler together; without them the truth is empty (a warning says which is
// missing).
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "memsgins/imu/imu_sample.h"
#include "memsgins/io/imu_reader.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/nav_state.h"

namespace memsgins::io {

struct GnssInsSimReadOptions {
  int run = 0;                               // which run's sensor files (gyro-<run>.csv)
  math::Vec3 gnss_std_ned_m{5.0, 5.0, 7.0};  // std given to the GPS fixes, > 0
  double time_offset_s = 0.0;                // added to every time
  double start_s = -std::numeric_limits<double>::infinity();  // window, after the offset
  double end_s = std::numeric_limits<double>::infinity();
  double nominal_rate_hz = 0.0;  // > 0: the first interval and the gap threshold
  double max_gap_s = std::numeric_limits<double>::infinity();
  bool read_imu = true;
  bool read_gnss = true;
  bool read_truth = true;
};

struct GnssInsSimData {
  imu::ImuSeries imu;
  ins::GnssSeries gnss;   // empty without gps files
  ins::Trajectory truth;  // empty without the ref_* files
  std::vector<std::string> warnings;
};

// The folder's IMU records inside the window, one at a time (io/imu_reader.h). The three
// files (time, gyro, accel) are read and checked whole on construction (headers, units, row
// counts): a record needs one row of each, and the row counts must agree before any is used.
class GnssInsSimImuReader final : public ImuReader {
 public:
  GnssInsSimImuReader(const std::string& folder, const GnssInsSimReadOptions& options);
  ~GnssInsSimImuReader() override;
  GnssInsSimImuReader(const GnssInsSimImuReader&) = delete;
  GnssInsSimImuReader& operator=(const GnssInsSimImuReader&) = delete;

  bool Next(imu::ImuSample* sample) override;
  // The folder.
  const std::string& source() const override { return folder_; }
  std::vector<std::string> Warnings() const override;
  std::size_t EstimatedRecords() const override;

 private:
  struct Columns;
  std::string folder_;
  GnssInsSimReadOptions options_;
  std::unique_ptr<Columns> columns_;
  std::size_t next_row_ = 0;
  std::size_t delivered_ = 0;
  bool finished_ = false;
  double t_prev_s_ = 0.0;
  math::Vec3 w_prev_ = math::Vec3::Zero(), f_prev_ = math::Vec3::Zero();
};

// Throws InputError naming the file and line for a missing mandatory file (time, gyro,
// accel), a bad header or value, mismatched row counts or a window without IMU records.
// Without read_imu, the gyro and accel files are not read (time.csv is, for the truth).
GnssInsSimData ReadGnssInsSimFolder(const std::string& folder,
                                    const GnssInsSimReadOptions& options = {});

}  // namespace memsgins::io

// Generic column IMU files (CSV or whitespace separated), read through a column mapping:
// which column holds the time, the three gyro and the three accelerometer axes; the units
// (rates or increments); the time scale; and the rotation from the sensor's axes to the body
// frame (forward-right-down). Each record becomes an increment over the interval ending at
// its timestamp, in body FRD, on the GPS seconds-of-week scale (docs/CONVENTIONS.md).
//
// Conversions, record k with time t_k and interval dt_k = t_k - t_{k-1} (the first record's
// interval is 1 / nominal_rate_hz):
//   rates (rad/s, deg/s; m/s^2, g): the increment is the trapezoid over the interval,
//       dtheta_k = (w_{k-1} + w_k) dt_k / 2 (exact for rates varying linearly in time), and
//       w_0 dt_0 for the first record;
//   increments (rad, deg; m/s): taken as they are, over (t_{k-1}, t_k].
//   Units: deg = pi/180 rad; g = 9.80665 m/s^2 (imu/units.h, the unit g of datasheets).
//   Axes: x_body = R_body_sensor x_sensor for both triads (R_body_sensor a rotation, e.g.
//       math::DcmFromEuler(mounting roll, pitch, yaw)).
//   Time: GPS seconds of week as they are; GPS week and seconds of week in two columns
//       (t = (week - week_0) 604800 + sow, week_0 the first record's week); or UNIX seconds,
//       UTC (leap seconds added) or GPS counted from 1970 (none added), converted by
//       io/gps_time.h to seconds of the first record's GPS week. time_offset_s is added last
//       (a known clock offset of the logger).
//
// Text rules: header_lines lines are skipped first, whatever they hold; blank lines and lines
// starting with '#' or '%' are skipped; columns not named by the mapping are ignored (they need
// not be numbers). Checked: every mapped field is a finite number, time strictly increases,
// gaps as in io/imu_file.h (max_gap_s). Violations throw InputError(path, line, ...).
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "memsgins/imu/imu_sample.h"
#include "memsgins/io/imu_reader.h"

namespace memsgins::io {

enum class ImuTimeSystem {
  kGpsSow,      // GPS seconds of week
  kGpsWeekSow,  // GPS week and seconds of week (two columns)
  kUnixUtc,     // UNIX seconds of UTC; GPS = UTC + leap_seconds
  kUnixGps      // GPS time counted in seconds from 1970-01-01 (no leap seconds)
};
enum class GyroUnit { kRadPerS, kDegPerS, kRad, kDeg };
enum class AccelUnit { kMps2, kG, kMps };

struct ImuColumnFormat {
  int header_lines = 0;  // lines skipped at the top, whatever they hold
  int time_column = 1;   // 1-based
  int week_column = 0;   // 1-based, with kGpsWeekSow only
  ImuTimeSystem time_system = ImuTimeSystem::kGpsSow;
  double leap_seconds = 18.0;                 // GPS - UTC, with kUnixUtc (18 from 2017-01-01 on)
  double time_offset_s = 0.0;                 // added to every converted time
  std::array<int, 3> gyro_columns{2, 3, 4};   // 1-based, sensor x y z
  std::array<int, 3> accel_columns{5, 6, 7};  // 1-based, sensor x y z
  GyroUnit gyro_unit = GyroUnit::kRadPerS;
  AccelUnit accel_unit = AccelUnit::kMps2;
  math::Mat3 R_body_sensor = math::Mat3::Identity();
};

bool IsRate(GyroUnit unit);
bool IsRate(AccelUnit unit);
const char* ToString(ImuTimeSystem t);
const char* ToString(GyroUnit u);
const char* ToString(AccelUnit u);

// Throws Error when the mapping is unusable: columns < 1 or repeated, a week column missing
// (or given without kGpsWeekSow), a matrix that is not a rotation (|R^T R - I| > 1e-6 or
// det < 0), a negative header count. what names the source in the message.
void ValidateImuColumnFormat(const ImuColumnFormat& format, const std::string& what);

struct ImuCsvReadOptions {
  ImuColumnFormat format;
  // Window [start_s, end_s] on the converted scale (GPS seconds of week); reading stops at the
  // first record after end_s.
  double start_s = -std::numeric_limits<double>::infinity();
  double end_s = std::numeric_limits<double>::infinity();
  double nominal_rate_hz = 0.0;  // > 0 (the first record's interval, the gap threshold)
  double max_gap_s = std::numeric_limits<double>::infinity();
};

struct ImuCsvData {
  imu::ImuSeries samples;
  int gps_week = -1;  // the GPS week t = 0 belongs to, when the time scale tells it
  size_t bridged_gaps = 0;
  std::vector<std::string> warnings;  // gaps bridged, leap-second doubts
};

namespace internal {
class GapChecker;
class LineReader;
class TimeOrder;
}  // namespace internal

// Streams the records of a column file inside the time window, in order (io/imu_reader.h).
// The mapping and the options are checked on construction (Error / InputError).
class ImuCsvReader final : public ImuReader {
 public:
  ImuCsvReader(const std::string& path, const ImuCsvReadOptions& options);
  ~ImuCsvReader() override;
  ImuCsvReader(const ImuCsvReader&) = delete;
  ImuCsvReader& operator=(const ImuCsvReader&) = delete;

  bool Next(imu::ImuSample* sample) override;
  const std::string& source() const override { return path_; }
  std::vector<std::string> Warnings() const override;
  int gps_week() const override { return gps_week_; }
  size_t bridged_gaps() const;

 private:
  // The mapped field `column` (1-based) of the current line as a number, or InputError.
  double Number(int column, const char* name) const;
  // The current line's time on the GPS seconds-of-week scale (before time_offset_s).
  double ConvertedTime();
  double UnixTime(double raw_t);
  // The next record of the file (inside the window or not), or false at its end.
  bool ReadRecord(imu::ImuSample* sample, bool* inside_window);

  std::string path_;
  ImuCsvReadOptions options_;
  std::unique_ptr<internal::LineReader> lines_;
  std::unique_ptr<internal::TimeOrder> order_;
  std::unique_ptr<internal::GapChecker> gaps_;
  int max_column_ = 0;
  double nominal_dt_s_ = 0.0;
  double gyro_scale_ = 1.0, accel_scale_ = 1.0;
  bool gyro_rate_ = true, accel_rate_ = true;
  std::vector<std::string_view> fields_;
  bool finished_ = false;
  long records_ = 0;
  size_t delivered_ = 0;
  double week0_ = 0.0;  // kGpsWeekSow: the first record's week
  int gps_week_ = -1;
  double t_prev_s_ = 0.0, first_t_s_ = 0.0;
  imu::Vec3 w_prev_ = imu::Vec3::Zero(), f_prev_ = imu::Vec3::Zero();
  std::vector<std::string> leap_warnings_;
};

// Reads the whole window of a column file (ImuCsvReader to its end).
ImuCsvData ReadImuCsv(const std::string& path, const ImuCsvReadOptions& options);

}  // namespace memsgins::io

#include "memsgins/io/imu_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "memsgins/error.h"
#include "memsgins/imu/units.h"
#include "memsgins/io/gps_time.h"
#include "text_reader.h"

namespace memsgins::io {
namespace {

constexpr int kMaxColumn = 1000;

double GyroScale(GyroUnit u) {
  return u == GyroUnit::kDegPerS || u == GyroUnit::kDeg ? imu::DegToRad(1.0) : 1.0;
}
double AccelScale(AccelUnit u) { return u == AccelUnit::kG ? imu::GToMps2(1.0) : 1.0; }

}  // namespace

bool IsRate(GyroUnit unit) { return unit == GyroUnit::kRadPerS || unit == GyroUnit::kDegPerS; }
bool IsRate(AccelUnit unit) { return unit != AccelUnit::kMps; }

const char* ToString(ImuTimeSystem t) {
  switch (t) {
    case ImuTimeSystem::kGpsSow:
      return "gps_sow";
    case ImuTimeSystem::kGpsWeekSow:
      return "gps_week_sow";
    case ImuTimeSystem::kUnixUtc:
      return "unix_utc";
    case ImuTimeSystem::kUnixGps:
      return "unix_gps";
  }
  return "?";
}
const char* ToString(GyroUnit u) {
  switch (u) {
    case GyroUnit::kRadPerS:
      return "rad/s";
    case GyroUnit::kDegPerS:
      return "deg/s";
    case GyroUnit::kRad:
      return "rad";
    case GyroUnit::kDeg:
      return "deg";
  }
  return "?";
}
const char* ToString(AccelUnit u) {
  switch (u) {
    case AccelUnit::kMps2:
      return "m/s^2";
    case AccelUnit::kG:
      return "g";
    case AccelUnit::kMps:
      return "m/s";
  }
  return "?";
}

void ValidateImuColumnFormat(const ImuColumnFormat& f, const std::string& what) {
  auto fail = [&](const std::string& m) { throw Error(what + ": " + m); };
  if (f.header_lines < 0) fail(fmt::format("expected header_lines >= 0, got {}", f.header_lines));
  std::set<int> used;
  auto column = [&](int c, const char* name) {
    if (c < 1 || c > kMaxColumn) {
      fail(fmt::format("expected a 1-based column number in [1, {}] for {}, got {}", kMaxColumn,
                       name, c));
    }
    if (!used.insert(c).second) fail(fmt::format("column {} is used twice ({})", c, name));
  };
  column(f.time_column, "the time");
  if (f.time_system == ImuTimeSystem::kGpsWeekSow) {
    column(f.week_column, "the GPS week");
  } else if (f.week_column != 0) {
    fail(fmt::format("a week column ({}) needs the time system gps_week_sow, got {}", f.week_column,
                     ToString(f.time_system)));
  }
  for (int k = 0; k < 3; ++k) column(f.gyro_columns[static_cast<size_t>(k)], "a gyro axis");
  for (int k = 0; k < 3; ++k)
    column(f.accel_columns[static_cast<size_t>(k)], "an accelerometer axis");
  const math::Mat3& R = f.R_body_sensor;
  const double orth = (R.transpose() * R - math::Mat3::Identity()).cwiseAbs().maxCoeff();
  if (!R.allFinite() || !(orth <= 1e-6) || !(R.determinant() > 0.0)) {
    fail(
        fmt::format("expected the sensor-to-body matrix to be a rotation (orthonormal, "
                    "determinant +1), got |R^T R - I| = {:.3g}, det = {:.6g}",
                    orth, R.determinant()));
  }
  if (!std::isfinite(f.leap_seconds) || !std::isfinite(f.time_offset_s)) {
    fail("expected finite leap_seconds and time_offset_s");
  }
}

ImuCsvReader::ImuCsvReader(const std::string& path, const ImuCsvReadOptions& options)
    : path_(path), options_(options) {
  const ImuColumnFormat& f = options_.format;
  ValidateImuColumnFormat(f, path);
  if (!(options.nominal_rate_hz > 0.0)) {
    throw InputError(path, 0,
                     fmt::format("expected a nominal IMU rate > 0 Hz (input.imu_rate_hz), got {}",
                                 options.nominal_rate_hz));
  }
  if (!(options.start_s <= options.end_s)) {
    throw InputError(path, 0,
                     fmt::format("expected a time window with start <= end, got [{}, {}]",
                                 options.start_s, options.end_s));
  }
  max_column_ = std::max(f.time_column, f.week_column);
  for (int k = 0; k < 3; ++k) {
    max_column_ = std::max({max_column_, f.gyro_columns[static_cast<size_t>(k)],
                            f.accel_columns[static_cast<size_t>(k)]});
  }
  nominal_dt_s_ = 1.0 / options.nominal_rate_hz;
  gyro_scale_ = GyroScale(f.gyro_unit);
  accel_scale_ = AccelScale(f.accel_unit);
  gyro_rate_ = IsRate(f.gyro_unit);
  accel_rate_ = IsRate(f.accel_unit);
  lines_ = std::make_unique<internal::LineReader>(path);
  lines_->SkipFirstLines(f.header_lines);
  order_ = std::make_unique<internal::TimeOrder>();
  gaps_ = std::make_unique<internal::GapChecker>(nominal_dt_s_, options.max_gap_s);
  fields_.resize(static_cast<size_t>(max_column_));
}

ImuCsvReader::~ImuCsvReader() = default;

size_t ImuCsvReader::bridged_gaps() const { return gaps_->count(); }

std::vector<std::string> ImuCsvReader::Warnings() const {
  std::vector<std::string> w = leap_warnings_;
  if (gaps_->count() > 0) w.push_back(gaps_->Summary(path_));
  return w;
}

double ImuCsvReader::Number(int column, const char* name) const {
  double v = 0.0;
  const std::string_view tok = fields_[static_cast<size_t>(column - 1)];
  if (!internal::ParseField(tok, &v)) {
    const std::string shown(tok.substr(0, std::min<size_t>(tok.size(), 40)));
    std::string hint;
    if (records_ == 0) {
      hint = fmt::format("; a column-name header line? set input.imu_format.header_lines (now {})",
                         options_.format.header_lines);
    }
    throw InputError(path_, lines_->line_number(),
                     fmt::format("expected a finite number in column {} ({}), got {}{}", column,
                                 name, tok.empty() ? "an empty field" : "'" + shown + "'", hint));
  }
  return v;
}

double ImuCsvReader::UnixTime(double raw_t) {
  const ImuColumnFormat& f = options_.format;
  const double leap = f.time_system == ImuTimeSystem::kUnixUtc ? f.leap_seconds : 0.0;
  // UNIX seconds between 1980 and 2200 (and so within int64 range).
  if (!(raw_t >= 315964800.0 && raw_t <= 7258118400.0)) {
    throw InputError(path_, lines_->line_number(),
                     fmt::format("expected a UNIX time in seconds (1980 to 2200) in column "
                                 "{}, got {}",
                                 f.time_column, raw_t));
  }
  // Whole seconds and fraction apart, so that the 1e9 s of UNIX time cost no digits of the
  // fraction.
  int64_t whole = static_cast<int64_t>(std::floor(raw_t));
  double fraction = raw_t - std::floor(raw_t);
  const std::string_view tok = fields_[static_cast<size_t>(f.time_column - 1)];
  const size_t dot = tok.find('.');
  if (dot != std::string_view::npos && dot > 0 &&
      tok.find_first_of("eE+-") == std::string_view::npos) {
    int64_t w = 0;
    double frac = 0.0;
    const auto r = std::from_chars(tok.data(), tok.data() + dot, w);
    if (r.ec == std::errc() && r.ptr == tok.data() + dot &&
        internal::ParseField(std::string("0") + std::string(tok.substr(dot)), &frac)) {
      whole = w;
      fraction = frac;
    }
  }
  if (!(raw_t >= kUnixSecondsAtGpsEpoch)) {
    throw InputError(path_, lines_->line_number(),
                     fmt::format("expected UNIX seconds after the GPS epoch (1980-01-06, "
                                 "{} s) in column {}, got {}",
                                 kUnixSecondsAtGpsEpoch, f.time_column, raw_t));
  }
  const GpsTime g = GpsTimeFromUnix(whole, fraction, leap);
  if (records_ == 0) {
    gps_week_ = g.week;
    if (f.time_system == ImuTimeSystem::kUnixUtc && raw_t < kUnixSecondsAt2017 &&
        f.leap_seconds == kDefaultLeapSeconds) {
      leap_warnings_.push_back(fmt::format(
          "{}:{}: the data start before 2017-01-01 (UNIX {}) but the UTC-to-GPS leap "
          "seconds are the default 18 (right from 2017 on): set "
          "input.imu_format.leap_seconds",
          path_, lines_->line_number(), raw_t));
    }
  }
  return (g.week - gps_week_) * kSecondsPerWeek + g.sow_s;
}

double ImuCsvReader::ConvertedTime() {
  const ImuColumnFormat& f = options_.format;
  const double raw_t = Number(f.time_column, "time");
  switch (f.time_system) {
    case ImuTimeSystem::kGpsSow:
      return raw_t;
    case ImuTimeSystem::kGpsWeekSow: {
      const double week = Number(f.week_column, "GPS week");
      if (week != std::floor(week) || week < 0.0 || week > 1e5) {
        throw InputError(path_, lines_->line_number(),
                         fmt::format("expected a GPS week (an integer >= 0) in column {}, got {}",
                                     f.week_column, week));
      }
      if (records_ == 0) {
        week0_ = week;
        gps_week_ = static_cast<int>(week);
      }
      return (week - week0_) * kSecondsPerWeek + raw_t;
    }
    case ImuTimeSystem::kUnixUtc:
    case ImuTimeSystem::kUnixGps:
      return UnixTime(raw_t);
  }
  return raw_t;
}

bool ImuCsvReader::ReadRecord(imu::ImuSample* sample, bool* inside_window) {
  const ImuColumnFormat& f = options_.format;
  std::string_view line;
  if (!lines_->NextDataLine(&line)) return false;
  const int count = internal::SplitFields(line, fields_.data(), max_column_);
  if (count < max_column_) {
    throw InputError(
        path_, lines_->line_number(),
        fmt::format("expected at least {} columns (the highest mapped column), got {}",
                    max_column_, count));
  }
  double t = ConvertedTime() + f.time_offset_s;
  t = order_->Check(*lines_, t);
  imu::Vec3 w, a;
  for (int k = 0; k < 3; ++k) {
    w[k] = Number(f.gyro_columns[static_cast<size_t>(k)], "gyro") * gyro_scale_;
    a[k] = Number(f.accel_columns[static_cast<size_t>(k)], "accelerometer") * accel_scale_;
  }
  const bool first = records_ == 0;
  const double dt = first ? nominal_dt_s_ : t - t_prev_s_;
  sample->t_s = t;
  const imu::Vec3 dtheta_s = !gyro_rate_ ? w
                             : first     ? imu::Vec3(w * dt)
                                         : imu::Vec3(0.5 * (w_prev_ + w) * dt);
  const imu::Vec3 dv_s = !accel_rate_ ? a
                         : first      ? imu::Vec3(a * dt)
                                      : imu::Vec3(0.5 * (f_prev_ + a) * dt);
  sample->dtheta_rad = f.R_body_sensor * dtheta_s;
  sample->dv_mps = f.R_body_sensor * dv_s;
  if (first) first_t_s_ = t;
  ++records_;
  const double t_before = t_prev_s_;
  t_prev_s_ = t;
  w_prev_ = w;
  f_prev_ = a;
  *inside_window = t >= options_.start_s && t <= options_.end_s;
  if (*inside_window && !first) gaps_->Check(path_, lines_->line_number(), t_before, t);
  return true;
}

bool ImuCsvReader::Next(imu::ImuSample* sample) {
  if (finished_) return false;
  bool inside = false;
  while (ReadRecord(sample, &inside)) {
    if (inside) {
      ++delivered_;
      return true;
    }
    // Reading stops at the first record after the window.
    if (sample->t_s > options_.end_s) break;
  }
  finished_ = true;
  const ImuColumnFormat& f = options_.format;
  if (records_ == 0) {
    throw InputError(
        path_, 0,
        fmt::format("expected IMU records (time in column {}), got an empty file{}", f.time_column,
                    f.header_lines > 0 ? fmt::format(" after the {} header lines", f.header_lines)
                                       : std::string()));
  }
  if (delivered_ == 0) {
    throw InputError(path_, 0,
                     fmt::format("expected IMU records inside the time window [{}, {}] s (GPS "
                                 "seconds of week after conversion), got none (the records read "
                                 "span [{}, {}] s)",
                                 options_.start_s, options_.end_s, first_t_s_, t_prev_s_));
  }
  return false;
}

ImuCsvData ReadImuCsv(const std::string& path, const ImuCsvReadOptions& options) {
  ImuCsvReader reader(path, options);
  ImuCsvData out;
  ReadAllImu(reader, &out.samples);
  out.gps_week = reader.gps_week();
  out.bridged_gaps = reader.bridged_gaps();
  out.warnings = reader.Warnings();
  return out;
}

}  // namespace memsgins::io

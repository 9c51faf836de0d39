#include "memsgins/io/imu_file.h"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "memsgins/error.h"
#include "memsgins/io/atomic_file.h"
#include "text_reader.h"

namespace memsgins::io {
namespace {

const std::vector<std::string_view> kImuColumns = {
    "sow", "dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z", "odometer", "odometer_2"};

constexpr const char* kImuLayout = "(sow dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z)";
constexpr int kIncrementCheckRecords = 100;
constexpr double kMaxMeanSpecificForceMps2 = 100.0;

std::string ExpectedColumns(int columns) {
  if (columns == 0) {
    return fmt::format("7 numeric columns {}, or 8/9 with odometer speed", kImuLayout);
  }
  if (columns == 7) return fmt::format("7 numeric columns {}", kImuLayout);
  return fmt::format("{} numeric columns {} + {}", columns, kImuLayout,
                     columns == 8 ? "odometer" : "odometer odometer_2");
}

}  // namespace

ImuFileReader::ImuFileReader(const std::string& path, const ImuReadOptions& options)
    : lines_(std::make_unique<internal::LineReader>(path, options.read_chunk_bytes)),
      time_(std::make_unique<internal::TimeOrder>()),
      gaps_(std::make_unique<internal::GapChecker>(
          options.nominal_rate_hz > 0.0 ? 1.0 / options.nominal_rate_hz : 0.0, options.max_gap_s)),
      options_(options),
      columns_(options.columns) {
  if (columns_ != 0 && columns_ != 7 && columns_ != 8 && columns_ != 9) {
    throw InputError(path, 0,
                     fmt::format("expected an IMU column count of 7, 8 or 9, got {}", columns_));
  }
  if (options_.input_is_rates && !(options_.nominal_rate_hz > 0.0)) {
    throw InputError(path, 0,
                     fmt::format("expected a nominal IMU rate > 0 Hz to convert rates to "
                                 "increments, got {}",
                                 options_.nominal_rate_hz));
  }
  if (!(options_.start_s <= options_.end_s)) {
    throw InputError(path, 0,
                     fmt::format("expected a time window with start <= end, got [{}, {}]",
                                 options_.start_s, options_.end_s));
  }
}

ImuFileReader::~ImuFileReader() = default;

const std::string& ImuFileReader::path() const { return lines_->path(); }
size_t ImuFileReader::bridged_gaps() const { return gaps_->count(); }
std::string ImuFileReader::gap_summary() const { return gaps_->Summary(lines_->path()); }
std::vector<std::string> ImuFileReader::Warnings() const {
  if (gaps_->count() == 0) return {};
  return {gap_summary()};
}
long ImuFileReader::line_number() const { return lines_->line_number(); }

size_t ImuFileReader::EstimatedRecords() const {
  const long consumed = lines_->bytes_consumed();
  if (consumed <= 0 || data_lines_ == 0) return 0;
  const double per_line = static_cast<double>(consumed) / static_cast<double>(data_lines_);
  return static_cast<size_t>(static_cast<double>(lines_->file_size()) / per_line * 1.05) + 16;
}

void ImuFileReader::CheckIncrementScale(double dt_s, const imu::Vec3& dv, bool at_end) {
  if (!at_end && dt_s > 0.0) {
    sum_specific_force_mps2_ += dv.norm() / dt_s;
    ++checked_;
  }
  if (checked_ == 0 || (!at_end && checked_ < kIncrementCheckRecords)) return;
  check_done_ = true;
  const double mean = sum_specific_force_mps2_ / checked_;
  if (mean > kMaxMeanSpecificForceMps2) {
    throw InputError(
        lines_->path(), lines_->line_number(),
        fmt::format("expected velocity increments dv [m/s] per interval, got a mean |dv|/dt of "
                    "{:.1f} m/s^2 over the first {} records: the file looks like specific "
                    "force rates [m/s^2]; declare the input as rates",
                    mean, checked_));
  }
}

bool ImuFileReader::ReadRecord(imu::ImuSample* sample) {
  std::string_view line;
  double v[9];
  while (lines_->NextDataLine(&line)) {
    const internal::ParsedLine parsed = internal::ParseNumbers(line, v, 9);
    if (parsed.bad_field >= 0) internal::ThrowFieldError(*lines_, parsed, kImuColumns);
    if (columns_ == 0 && parsed.count >= 7 && parsed.count <= 9) columns_ = parsed.count;
    if (parsed.count != columns_) {
      internal::ThrowColumnCount(*lines_, parsed, ExpectedColumns(columns_));
    }
    const double t = time_->Check(*lines_, v[0]);
    ++data_lines_;
    double dt = 0.0;
    if (data_lines_ > 1) {
      dt = t - previous_t_s_;
    } else {
      first_t_s_ = t;
      if (options_.nominal_rate_hz > 0.0) dt = 1.0 / options_.nominal_rate_hz;
    }
    previous_t_s_ = t;
    sample->t_s = t;
    sample->dtheta_rad = imu::Vec3(v[1], v[2], v[3]);
    sample->dv_mps = imu::Vec3(v[4], v[5], v[6]);
    if (options_.input_is_rates) {
      sample->dtheta_rad *= dt;
      sample->dv_mps *= dt;
    }
    sample->odometer_mps = columns_ == 7 ? 0.0 : columns_ == 8 ? v[7] : 0.5 * (v[7] + v[8]);
    if (options_.check_increments && !options_.input_is_rates && !check_done_) {
      CheckIncrementScale(dt, sample->dv_mps, false);
    }
    if (t < options_.start_s) continue;
    if (t > options_.end_s) break;
    if (data_lines_ > 1) gaps_->Check(lines_->path(), lines_->line_number(), t - dt, t);
    return true;
  }
  // Fewer records than the check wants: judge the increment scale on those there are.
  if (options_.check_increments && !options_.input_is_rates && !check_done_) {
    CheckIncrementScale(0.0, imu::Vec3::Zero(), true);
  }
  return false;
}

bool ImuFileReader::Next(imu::ImuSample* sample) {
  if (finished_) return false;
  if (ReadRecord(sample)) {
    ++delivered_;
    return true;
  }
  finished_ = true;
  if (data_lines_ == 0) {
    throw InputError(lines_->path(), 0,
                     fmt::format("expected IMU records {}, got an empty file", kImuLayout));
  }
  if (delivered_ == 0) {
    throw InputError(lines_->path(), 0,
                     fmt::format("expected IMU records inside the time window [{}, {}] s, got "
                                 "none (the records read span [{}, {}] s)",
                                 options_.start_s, options_.end_s, first_t_s_, previous_t_s_));
  }
  return false;
}

size_t ImuFileReader::ReadChunk(size_t max_samples, imu::ImuSeries* out) {
  size_t n = 0;
  imu::ImuSample s;
  while (n < max_samples && Next(&s)) {
    out->push_back(s);
    ++n;
  }
  return n;
}

imu::ImuSeries ReadImuFile(const std::string& path, const ImuReadOptions& options) {
  ImuFileReader reader(path, options);
  imu::ImuSeries out;
  ReadAllImu(reader, &out);
  return out;
}

void ForEachImuSample(const std::string& path, const ImuReadOptions& options,
                      const std::function<void(const imu::ImuSample&)>& on_sample) {
  ImuFileReader reader(path, options);
  imu::ImuSample s;
  while (reader.Next(&s)) on_sample(s);
}

void WriteImuFile(const std::string& path, const imu::ImuSeries& samples, bool with_odometer) {
  AtomicFileWriter writer(path);
  auto out = std::back_inserter(writer.buffer());
  for (const imu::ImuSample& s : samples) {
    fmt::format_to(out, FMT_COMPILE("{} {} {} {} {} {} {}"), s.t_s, s.dtheta_rad.x(),
                   s.dtheta_rad.y(), s.dtheta_rad.z(), s.dv_mps.x(), s.dv_mps.y(), s.dv_mps.z());
    if (with_odometer) fmt::format_to(out, FMT_COMPILE(" {}"), s.odometer_mps);
    writer.buffer().push_back('\n');
    writer.MaybeFlush();
  }
  writer.Commit();
}

}  // namespace memsgins::io

// i2Nav IMU text files: one record a line,
//   sow dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z [odometer [odometer_2]]
// GPS seconds of week; angle increments [rad] and velocity increments [m/s] in body FRD over
// the interval (previous sow, this sow]; an optional 8th column is a wheel speed [m/s], and
// with 9 columns the wheel speed is the mean of columns 8 and 9 (OB_GINS).
//
// Fields are separated by spaces, tabs or commas; blank lines and lines starting with '#' or
// '%' are skipped. Every field is checked (a finite number, the declared column count, time
// strictly increasing; a GPS week rollover is unwrapped by adding 604800 s); a violation throws
// InputError(path, line, "expected ...: got ...").
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "memsgins/imu/imu_sample.h"
#include "memsgins/io/imu_reader.h"

namespace memsgins::io {

namespace internal {
class GapChecker;
class LineReader;
class TimeOrder;
}  // namespace internal

struct ImuReadOptions {
  // 7, 8 or 9 columns on every line; 0 takes the count of the first data line.
  int columns = 0;
  // Time window [start_s, end_s] (inclusive) in the file's seconds: records outside it are
  // dropped; reading stops at the first record after end_s (later lines are not read).
  double start_s = -std::numeric_limits<double>::infinity();
  double end_s = std::numeric_limits<double>::infinity();
  // Columns 2-7 hold angular rate [rad/s] and specific force [m/s^2] instead of increments;
  // they are multiplied by the interval (the first record's interval is 1 / nominal_rate_hz).
  bool input_is_rates = false;
  // Nominal sampling rate [Hz]; needed with input_is_rates, 0 = unknown otherwise.
  double nominal_rate_hz = 0.0;
  // Reject increment files whose mean |dv| / dt over the first 100 records exceeds 100 m/s^2
  // (about 10 g): the classical mistake of giving rates where increments are expected.
  bool check_increments = true;
  // Sampling gaps (needs nominal_rate_hz > 0): an interval longer than 1.5 / nominal_rate_hz
  // and up to max_gap_s is bridged (the record's increment, or rate times interval, covers it)
  // and reported by gap_summary(); a longer one throws InputError at the record after it.
  double max_gap_s = std::numeric_limits<double>::infinity();
  // Bytes read from the file at a time (the buffer grows for a longer line).
  size_t read_chunk_bytes = size_t{1} << 22;
};

// Streams the records of an IMU file inside the time window, in order, holding only one
// read chunk (options.read_chunk_bytes) in memory: suitable for missions of many hours.
class ImuFileReader final : public ImuReader {
 public:
  ImuFileReader(const std::string& path, const ImuReadOptions& options = {});
  ~ImuFileReader() override;
  ImuFileReader(const ImuFileReader&) = delete;
  ImuFileReader& operator=(const ImuFileReader&) = delete;

  // The next record inside the window, or false at the end. Throws InputError on a bad line,
  // and at the end when the file (or the window) held no record at all.
  bool Next(imu::ImuSample* sample) override;
  const std::string& source() const override { return path(); }
  // The gap summary, when gaps were bridged.
  std::vector<std::string> Warnings() const override;
  // Appends up to max_samples records to *out; returns how many (0 at the end).
  size_t ReadChunk(size_t max_samples, imu::ImuSeries* out);

  // Column count in use (0 before the first data line when options.columns == 0).
  int columns() const { return columns_; }
  const std::string& path() const;
  // Line number of the record last returned.
  long line_number() const;
  // Expected number of records in the file, extrapolated from the bytes read so far.
  size_t EstimatedRecords() const override;
  // Gaps bridged so far inside the window, and their description (empty without gaps).
  size_t bridged_gaps() const;
  std::string gap_summary() const;

 private:
  bool ReadRecord(imu::ImuSample* sample);
  void CheckIncrementScale(double dt_s, const imu::Vec3& dv, bool at_end);

  std::unique_ptr<internal::LineReader> lines_;
  std::unique_ptr<internal::TimeOrder> time_;
  std::unique_ptr<internal::GapChecker> gaps_;
  ImuReadOptions options_;
  int columns_ = 0;
  bool finished_ = false;
  long data_lines_ = 0;
  size_t delivered_ = 0;
  double first_t_s_ = 0.0;
  double previous_t_s_ = 0.0;
  // Increment-scale check over the first records.
  int checked_ = 0;
  double sum_specific_force_mps2_ = 0.0;
  bool check_done_ = false;
};

// Reads the whole window of an IMU file.
imu::ImuSeries ReadImuFile(const std::string& path, const ImuReadOptions& options = {});

// Calls on_sample for every record of the window, in order, without storing them.
void ForEachImuSample(const std::string& path, const ImuReadOptions& options,
                      const std::function<void(const imu::ImuSample&)>& on_sample);

// Writes an i2Nav IMU file (7 columns, or 8 with the odometer column) through an
// AtomicFileWriter, every number in its shortest round-trip decimal form, so reading it back
// gives the same doubles.
void WriteImuFile(const std::string& path, const imu::ImuSeries& samples,
                  bool with_odometer = false);

}  // namespace memsgins::io

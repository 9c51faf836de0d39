// The one interface of the IMU file readers: records in time order, one at a time, inside the
// configured time window, each checked as it is read (a bad record throws InputError naming
// the file and the line and what was expected). Every IMU format implements it (io/formats.h
// lists them: i2Nav text in io/imu_file.h, generic column files in io/imu_csv.h, gnss-ins-sim
// folders in io/gnss_ins_sim.h), so any of them can be read whole (ReadAllImu) or streamed
// (ImuReaderSource, which opens a fresh reader at each pass).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "memsgins/imu/imu_sample.h"
#include "memsgins/imu/imu_source.h"

namespace memsgins::io {

class ImuReader {
 public:
  virtual ~ImuReader() = default;
  // The next record inside the time window, or false at the end. Throws InputError on a bad
  // record, and at the end when the file (or the window) held no record at all.
  virtual bool Next(imu::ImuSample* sample) = 0;
  // The file or folder read, as messages name it.
  virtual const std::string& source() const = 0;
  // What the user should know about the records read so far (gaps bridged, a doubtful
  // leap-second count); complete once Next has returned false.
  virtual std::vector<std::string> Warnings() const = 0;
  // The GPS week that t = 0 belongs to when the file's time scale tells it (UNIX time, GPS
  // week columns), else -1. Known once the first record is read.
  virtual int gps_week() const { return -1; }
  // Expected number of records, extrapolated from what was read so far; 0 = unknown.
  virtual std::size_t EstimatedRecords() const { return 0; }
};

// Opens a new reader at the start of its file (the same options at every call).
using ImuReaderFactory = std::function<std::unique_ptr<ImuReader>()>;

// Every record of reader's window, appended to *out (reserved from the first record's
// estimate).
void ReadAllImu(ImuReader& reader, imu::ImuSeries* out);

// An IMU file of any format read again from its start at each Rewind (an imu::ImuSource for
// missions too long to hold): span is what a first reading found (io/inputs.h ReadInputs with
// stream_imu).
class ImuReaderSource final : public imu::ImuSource {
 public:
  ImuReaderSource(ImuReaderFactory open, const imu::ImuSpan& span);
  ~ImuReaderSource() override;
  void Rewind() override;
  bool Next(imu::ImuSample* sample) override;
  imu::ImuSpan Span() const override { return span_; }

 private:
  ImuReaderFactory open_;
  imu::ImuSpan span_;
  std::unique_ptr<ImuReader> reader_;
};

}  // namespace memsgins::io

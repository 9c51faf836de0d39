// The inputs a configuration names, read by the readers its formats select (io/formats.h,
// docs/CONFIG.md):
//   IMU   i2Nav increments or rates (io/imu_file.h), a generic column file (io/imu_csv.h), or a
//         gnss-ins-sim folder (io/gnss_ins_sim.h), all through io/imu_reader.h;
//   GNSS  i2Nav positions (io/gnss_file.h) or an RTKLIB solution (io/rtklib_pos.h), or the
//         gnss-ins-sim folder's GPS;
//   truth an i2Nav .nav file, or the gnss-ins-sim folder's reference.
// Then the checks that concern several files together: at least two IMU records; GNSS fixes
// outside the IMU time span are dropped with a warning giving their counts, and none inside it
// is an error (the usual cause is a time-scale mismatch, which the message names); when both
// files tell their GPS week (UNIX-time IMU, RTKLIB dates) the GNSS times are moved onto the
// IMU's week.
#pragma once

#include <string>
#include <vector>

#include "memsgins/imu/imu_sample.h"
#include "memsgins/imu/imu_source.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/nav_state.h"
#include "memsgins/io/config.h"
#include "memsgins/io/formats.h"
#include "memsgins/io/imu_reader.h"

namespace memsgins::io {

struct InputData {
  imu::ImuSeries imu;                 // inside the time window (streamed: its first records)
  imu::ImuSpan imu_span;              // first and last record times, count (always set)
  bool imu_streamed = false;          // InputOptions::stream_imu took effect
  ins::GnssSeries gnss;               // inside the time window and the IMU span
  ins::Trajectory truth;              // empty without one
  std::vector<std::string> warnings;  // for the user: gaps bridged, fixes dropped, ...
  std::vector<std::string> notes;     // detail: what was read, fixes per quality, ...
};

struct InputOptions {
  // Read a streamable IMU file (CanStreamImu) once to check it and learn its span, keeping
  // only the records of its first imu_prefix_s seconds (for the alignment): the estimators
  // then read it again as a stream (ImuReaderSource over ImuReaderOf). Other IMU formats are
  // read whole.
  bool stream_imu = false;
  double imu_prefix_s = 900.0;
};

// Reads every input of config. Throws memsgins::Error (InputError with file and line).
InputData ReadInputs(const ProcessingConfig& config, const InputOptions& options = {});

// Whether config's IMU format is streamed (ImuFormatEntry::streams: i2Nav files).
bool CanStreamImu(const ProcessingConfig& config);
// Opens readers of config's IMU, whatever its format (the factory keeps copies of the options).
ImuReaderFactory ImuReaderOf(const ProcessingConfig& config);

}  // namespace memsgins::io

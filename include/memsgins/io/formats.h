// The input formats memsgins reads, one registration each, keyed by the format's name (the
// word configs use for it where they name it). What selects each:
//   IMU   i2nav         i2Nav increments or rates (io/imu_file.h): input.imu_path alone
//         csv           a generic column file (io/imu_csv.h): input.imu_path + input.imu_format
//         gnss_ins_sim  a gnss-ins-sim folder's IMU (io/gnss_ins_sim.h): input.format
//                       gnss_ins_sim
//   GNSS  i2nav         i2Nav positions (io/gnss_file.h): input.gnss_format i2nav (the default)
//         rtklib_pos    an RTKLIB solution (io/rtklib_pos.h): input.gnss_format rtklib_pos
//         gnss_ins_sim  a gnss-ins-sim folder's GPS, and its reference trajectory when no
//                       truth file is given: input.format gnss_ins_sim
// Each registration says when a configuration selects it, and reads (GNSS) or opens (IMU) the
// input with the configuration's options; io/inputs.h ReadInputs goes through them only.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "memsgins/ins/measurements.h"
#include "memsgins/ins/nav_state.h"
#include "memsgins/io/config.h"
#include "memsgins/io/gnss_ins_sim.h"
#include "memsgins/io/imu_file.h"
#include "memsgins/io/imu_reader.h"

namespace memsgins::io {

struct ImuFormatEntry {
  std::string name;
  // Whether config's keys select it (see the list above).
  bool (*selects)(const ProcessingConfig& config) = nullptr;
  // A factory of readers of config's IMU with config's options (time window, rate, gaps).
  ImuReaderFactory (*reader)(const ProcessingConfig& config) = nullptr;
  // Whether `memsgins smooth` streams it (reads it again at each pass instead of holding it):
  // false where the reader holds the whole file anyway.
  bool streams = false;
};

// What a GNSS reader found.
struct GnssRead {
  std::string source;     // the file or folder, as messages name it
  ins::GnssSeries fixes;  // in time order, the reader's own selection applied
  int gps_week = -1;      // the GPS week t = 0 belongs to when the file tells it, else -1
  ins::Trajectory truth;  // a reference the source carries too (gnss-ins-sim), else empty
  std::vector<std::string> warnings;
  std::vector<std::string> notes;
};

struct GnssFormatEntry {
  std::string name;
  // The input.gnss_format value that names it; none for a format another key selects.
  std::optional<GnssFormat> config_format;
  bool (*selects)(const ProcessingConfig& config) = nullptr;
  GnssRead (*read)(const ProcessingConfig& config) = nullptr;
};

// The registrations. A configuration selects one IMU format and at most one GNSS format
// (their selects() exclude each other).
const std::vector<ImuFormatEntry>& ImuFormats();
const std::vector<GnssFormatEntry>& GnssFormats();

// By name; throws memsgins::Error naming the known formats for an unknown name.
const ImuFormatEntry& FindImuFormat(const std::string& name);
const GnssFormatEntry& FindGnssFormat(const std::string& name);

// The format config selects: one IMU format; a GNSS format, or nullptr when config has no
// GNSS input (INS only).
const ImuFormatEntry& ImuFormatOf(const ProcessingConfig& config);
const GnssFormatEntry* GnssFormatOf(const ProcessingConfig& config);

// input.gnss_format: its words in registration order, and the format a word names (throws
// memsgins::Error naming the words for another one).
std::vector<std::string> GnssFormatWords();
GnssFormat GnssFormatFromWord(const std::string& word);
const char* GnssFormatWord(GnssFormat format);

// The reader options of config's i2Nav IMU file, and of its gnss-ins-sim folder.
ImuReadOptions ImuFileOptions(const ProcessingConfig& config);
GnssInsSimReadOptions GnssInsSimOptions(const ProcessingConfig& config);

}  // namespace memsgins::io

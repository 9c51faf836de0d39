#include "memsgins/io/formats.h"

#include <fmt/format.h>

#include "memsgins/error.h"
#include "memsgins/io/gnss_file.h"
#include "memsgins/io/gnss_ins_sim.h"
#include "memsgins/io/imu_csv.h"
#include "memsgins/io/imu_file.h"
#include "memsgins/io/rtklib_pos.h"

namespace memsgins::io {
namespace {

bool IsGnssInsSim(const ProcessingConfig& c) { return c.input_format == InputFormat::kGnssInsSim; }
bool IsCsvImu(const ProcessingConfig& c) { return !IsGnssInsSim(c) && c.imu_format.has_value(); }
bool IsI2navImu(const ProcessingConfig& c) { return !IsGnssInsSim(c) && !c.imu_format; }
// A GNSS file named, of the given input.gnss_format.
template <GnssFormat kFormat>
bool IsGnssFile(const ProcessingConfig& c) {
  return !IsGnssInsSim(c) && !c.paths.gnss.empty() && c.gnss_input.format == kFormat;
}

// ---- IMU ----

ImuReaderFactory OpenI2navImu(const ProcessingConfig& c) {
  return [path = c.paths.imu, options = ImuFileOptions(c)]() -> std::unique_ptr<ImuReader> {
    return std::make_unique<ImuFileReader>(path, options);
  };
}

ImuReaderFactory OpenCsvImu(const ProcessingConfig& c) {
  ImuCsvReadOptions o;
  o.format = *c.imu_format;
  o.start_s = c.start_time_s;
  o.end_s = c.end_time_s;
  o.nominal_rate_hz = c.imu_rate_hz;
  o.max_gap_s = c.imu_max_gap_s;
  return [path = c.paths.imu, o]() -> std::unique_ptr<ImuReader> {
    return std::make_unique<ImuCsvReader>(path, o);
  };
}

ImuReaderFactory OpenGnssInsSimImu(const ProcessingConfig& c) {
  return [folder = c.paths.gnss_ins_sim_dir,
          o = GnssInsSimOptions(c)]() -> std::unique_ptr<ImuReader> {
    return std::make_unique<GnssInsSimImuReader>(folder, o);
  };
}

// ---- GNSS ----

GnssRead ReadI2navGnss(const ProcessingConfig& c) {
  GnssRead r;
  r.source = c.paths.gnss;
  GnssReadOptions o;
  o.require_records = false;
  r.fixes = ReadGnssFile(c.paths.gnss, o);
  return r;
}

GnssRead ReadRtklibGnss(const ProcessingConfig& c) {
  GnssRead r;
  r.source = c.paths.gnss;
  RtklibReadOptions o;
  o.quality = c.gnss_input.quality;
  o.min_std_m = c.gnss_input.min_std_m;
  o.leap_seconds = c.gnss_input.leap_seconds;
  o.velocity_std_ned_mps = c.gnss_input.velocity_std_ned_mps;
  RtklibData pos = ReadRtklibPos(c.paths.gnss, o);
  r.fixes = std::move(pos.fixes);
  r.gps_week = pos.gps_week;
  r.warnings = std::move(pos.warnings);
  std::string counts;
  for (size_t q = 0; q < pos.read_by_quality.size(); ++q) {
    if (pos.read_by_quality[q] == 0) continue;
    counts += fmt::format("{}Q={}: {} of {}", counts.empty() ? "" : ", ",
                          q == 0 ? std::string("other") : std::to_string(q), pos.kept_by_quality[q],
                          pos.read_by_quality[q]);
  }
  r.notes.push_back(fmt::format("{}: RTKLIB epochs kept per quality: {}", c.paths.gnss, counts));
  return r;
}

// The folder's GPS and, without a truth file, its reference trajectory (its IMU is read by
// the IMU format of the same name).
GnssRead ReadGnssInsSimGnss(const ProcessingConfig& c) {
  GnssRead r;
  r.source = c.paths.gnss_ins_sim_dir;
  GnssInsSimReadOptions o = GnssInsSimOptions(c);
  o.read_imu = false;
  o.read_truth = c.paths.truth_nav.empty();
  GnssInsSimData sim = ReadGnssInsSimFolder(c.paths.gnss_ins_sim_dir, o);
  r.fixes = std::move(sim.gnss);
  r.truth = std::move(sim.truth);
  r.warnings = std::move(sim.warnings);
  r.notes.push_back(fmt::format("gnss-ins-sim folder {}: {} GPS fixes, {} truth epochs",
                                c.paths.gnss_ins_sim_dir, r.fixes.size(), r.truth.size()));
  return r;
}

template <class Entry>
std::string Names(const std::vector<Entry>& entries) {
  std::string s;
  for (const Entry& e : entries) s += (s.empty() ? "" : ", ") + e.name;
  return s;
}

template <class Entry>
const Entry& Find(const std::vector<Entry>& entries, const std::string& name, const char* what) {
  for (const Entry& e : entries) {
    if (e.name == name) return e;
  }
  throw Error(
      fmt::format("unknown {} format '{}': expected one of {}", what, name, Names(entries)));
}

}  // namespace

ImuReadOptions ImuFileOptions(const ProcessingConfig& c) {
  ImuReadOptions o;
  o.columns = c.imu_columns;
  o.start_s = c.start_time_s;
  o.end_s = c.end_time_s;
  o.input_is_rates = c.imu_input_is_rates;
  o.nominal_rate_hz = c.imu_rate_hz;
  o.max_gap_s = c.imu_max_gap_s;
  return o;
}

GnssInsSimReadOptions GnssInsSimOptions(const ProcessingConfig& c) {
  GnssInsSimReadOptions o;
  o.run = c.gnss_ins_sim.run;
  o.gnss_std_ned_m = c.gnss_ins_sim.gnss_std_ned_m;
  o.time_offset_s = c.gnss_ins_sim.time_offset_s;
  o.start_s = c.start_time_s;
  o.end_s = c.end_time_s;
  o.nominal_rate_hz = c.imu_rate_hz;
  o.max_gap_s = c.imu_max_gap_s;
  return o;
}

const std::vector<ImuFormatEntry>& ImuFormats() {
  static const std::vector<ImuFormatEntry> formats = {
      {"i2nav", IsI2navImu, OpenI2navImu, /*streams=*/true},
      {"csv", IsCsvImu, OpenCsvImu, /*streams=*/true},
      // Its three files are held whole by the reader: streaming would save no memory.
      {"gnss_ins_sim", IsGnssInsSim, OpenGnssInsSimImu, /*streams=*/false},
  };
  return formats;
}

const std::vector<GnssFormatEntry>& GnssFormats() {
  static const std::vector<GnssFormatEntry> formats = {
      {"i2nav", GnssFormat::kI2nav, IsGnssFile<GnssFormat::kI2nav>, ReadI2navGnss},
      {"rtklib_pos", GnssFormat::kRtklibPos, IsGnssFile<GnssFormat::kRtklibPos>, ReadRtklibGnss},
      {"gnss_ins_sim", std::nullopt, IsGnssInsSim, ReadGnssInsSimGnss},
  };
  return formats;
}

const ImuFormatEntry& FindImuFormat(const std::string& name) {
  return Find(ImuFormats(), name, "IMU");
}

const GnssFormatEntry& FindGnssFormat(const std::string& name) {
  return Find(GnssFormats(), name, "GNSS");
}

const ImuFormatEntry& ImuFormatOf(const ProcessingConfig& c) {
  for (const ImuFormatEntry& e : ImuFormats()) {
    if (e.selects(c)) return e;
  }
  throw Error(fmt::format("{}: no IMU format fits the configuration (known: {})", c.source_path,
                          Names(ImuFormats())));
}

const GnssFormatEntry* GnssFormatOf(const ProcessingConfig& c) {
  for (const GnssFormatEntry& e : GnssFormats()) {
    if (e.selects(c)) return &e;
  }
  return nullptr;
}

std::vector<std::string> GnssFormatWords() {
  std::vector<std::string> words;
  for (const GnssFormatEntry& e : GnssFormats()) {
    if (e.config_format) words.push_back(e.name);
  }
  return words;
}

GnssFormat GnssFormatFromWord(const std::string& word) {
  const GnssFormatEntry& e = FindGnssFormat(word);
  if (!e.config_format) {
    std::string words;
    for (const std::string& w : GnssFormatWords()) words += (words.empty() ? "" : ", ") + w;
    throw Error(
        fmt::format("'{}' is not a value of input.gnss_format: expected one of {}", word, words));
  }
  return *e.config_format;
}

const char* GnssFormatWord(GnssFormat format) {
  for (const GnssFormatEntry& e : GnssFormats()) {
    if (e.config_format == format) return e.name.c_str();
  }
  return "?";
}

}  // namespace memsgins::io

#include "memsgins/io/inputs.h"

#include <fmt/format.h>

#include <algorithm>

#include "memsgins/error.h"
#include "memsgins/io/gnss_file.h"
#include "memsgins/io/gnss_ins_sim.h"
#include "memsgins/io/gps_time.h"
#include "memsgins/io/imu_csv.h"
#include "memsgins/io/imu_file.h"
#include "memsgins/io/nav_file.h"
#include "memsgins/io/rtklib_pos.h"

namespace memsgins::io {
namespace {

void Append(std::vector<std::string>* to, const std::vector<std::string>& from) {
  to->insert(to->end(), from.begin(), from.end());
}

// Keeps the fixes inside [t0, t1]; warns about the others, throws when none is inside.
void KeepInsideImuSpan(const std::string& gnss_source, double t0, double t1, InputData* d) {
  ins::GnssSeries& g = d->gnss;
  if (g.empty()) return;
  const size_t n = g.size();
  const double first = g.front().t_s, last = g.back().t_s;
  const auto before =
      std::count_if(g.begin(), g.end(), [&](const ins::GnssSample& s) { return s.t_s < t0; });
  const auto after =
      std::count_if(g.begin(), g.end(), [&](const ins::GnssSample& s) { return s.t_s > t1; });
  if (static_cast<size_t>(before + after) == n) {
    const double offset = first > t1 ? first - t1 : last < t0 ? last - t0 : 0.0;
    throw InputError(
        gnss_source, 0,
        fmt::format(
            "expected GNSS fixes inside the time window of the IMU data [{:.3f}, {:.3f}] s, "
            "got none: "
            "the {} fixes span [{:.3f}, {:.3f}] s ({:+.3f} s from the IMU span). Check "
            "the time scales: UTC against GPS time (leap seconds, 18 s since 2017), "
            "seconds of week against seconds of day, the GPS week, a clock offset",
            t0, t1, n, first, last, offset));
  }
  if (before + after > 0) {
    d->warnings.push_back(fmt::format(
        "{}: {} of {} GNSS fixes are outside the IMU time span [{:.3f}, {:.3f}] s and unused "
        "({} before it, {} after it)",
        gnss_source, before + after, n, t0, t1, before, after));
    g.erase(std::remove_if(g.begin(), g.end(),
                           [&](const ins::GnssSample& s) { return s.t_s < t0 || s.t_s > t1; }),
            g.end());
  }
}

}  // namespace

bool CanStreamImu(const ProcessingConfig& c) {
  return c.input_format != InputFormat::kGnssInsSim && !c.imu_format && !c.paths.imu.empty();
}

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

InputData ReadInputs(const ProcessingConfig& c, const InputOptions& options) {
  InputData d;
  std::string imu_source = c.paths.imu, gnss_source = c.paths.gnss;
  if (c.input_format == InputFormat::kGnssInsSim) {
    GnssInsSimReadOptions o;
    o.run = c.gnss_ins_sim.run;
    o.gnss_std_ned_m = c.gnss_ins_sim.gnss_std_ned_m;
    o.time_offset_s = c.gnss_ins_sim.time_offset_s;
    o.start_s = c.start_time_s;
    o.end_s = c.end_time_s;
    o.nominal_rate_hz = c.imu_rate_hz;
    o.max_gap_s = c.imu_max_gap_s;
    o.read_truth = c.paths.truth_nav.empty();
    GnssInsSimData sim = ReadGnssInsSimFolder(c.paths.gnss_ins_sim_dir, o);
    d.imu = std::move(sim.imu);
    d.gnss = std::move(sim.gnss);
    d.truth = std::move(sim.truth);
    Append(&d.warnings, sim.warnings);
    imu_source = gnss_source = c.paths.gnss_ins_sim_dir;
    d.notes.push_back(
        fmt::format("gnss-ins-sim folder {}: {} IMU samples, {} GPS fixes, {} truth "
                    "epochs",
                    c.paths.gnss_ins_sim_dir, d.imu.size(), d.gnss.size(), d.truth.size()));
  } else {
    int imu_week = -1, gnss_week = -1;
    if (c.imu_format) {
      ImuCsvReadOptions o;
      o.format = *c.imu_format;
      o.start_s = c.start_time_s;
      o.end_s = c.end_time_s;
      o.nominal_rate_hz = c.imu_rate_hz;
      o.max_gap_s = c.imu_max_gap_s;
      ImuCsvData csv = ReadImuCsv(c.paths.imu, o);
      d.imu = std::move(csv.samples);
      imu_week = csv.gps_week;
      Append(&d.warnings, csv.warnings);
    } else {
      ImuFileReader reader(c.paths.imu, ImuFileOptions(c));
      imu::ImuSample s;
      if (options.stream_imu) {
        // Every record checked and counted, the first ones kept.
        d.imu_streamed = true;
        while (reader.Next(&s)) {
          if (d.imu_span.count == 0) d.imu_span.first_t_s = s.t_s;
          d.imu_span.last_t_s = s.t_s;
          ++d.imu_span.count;
          if (s.t_s - d.imu_span.first_t_s <= options.imu_prefix_s) d.imu.push_back(s);
        }
      } else {
        if (reader.Next(&s)) {
          d.imu.reserve(std::min<size_t>(reader.EstimatedRecords(), size_t{1} << 28));
          d.imu.push_back(s);
        }
        while (reader.Next(&s)) d.imu.push_back(s);
      }
      if (reader.bridged_gaps() > 0) d.warnings.push_back(reader.gap_summary());
    }
    if (imu_week >= 0) {
      d.notes.push_back(
          fmt::format("{}: the IMU times are seconds of GPS week {}", c.paths.imu, imu_week));
    }
    if (!c.paths.gnss.empty()) {
      if (c.gnss_input.format == GnssFormat::kRtklibPos) {
        RtklibReadOptions o;
        o.quality = c.gnss_input.quality;
        o.min_std_m = c.gnss_input.min_std_m;
        o.leap_seconds = c.gnss_input.leap_seconds;
        RtklibData pos = ReadRtklibPos(c.paths.gnss, o);
        d.gnss = std::move(pos.fixes);
        gnss_week = pos.gps_week;
        Append(&d.warnings, pos.warnings);
        std::string counts;
        for (size_t q = 0; q < pos.read_by_quality.size(); ++q) {
          if (pos.read_by_quality[q] == 0) continue;
          counts += fmt::format("{}Q={}: {} of {}", counts.empty() ? "" : ", ",
                                q == 0 ? std::string("other") : std::to_string(q),
                                pos.kept_by_quality[q], pos.read_by_quality[q]);
        }
        d.notes.push_back(
            fmt::format("{}: RTKLIB epochs kept per quality: {}", c.paths.gnss, counts));
      } else {
        GnssReadOptions o;
        o.require_records = false;
        d.gnss = ReadGnssFile(c.paths.gnss, o);
      }
      if (imu_week >= 0 && gnss_week >= 0 && imu_week != gnss_week) {
        const double shift = (gnss_week - imu_week) * kSecondsPerWeek;
        for (ins::GnssSample& g : d.gnss) g.t_s += shift;
        d.notes.push_back(
            fmt::format("{}: GNSS times moved from GPS week {} onto the IMU's week "
                        "{} ({:+.0f} s)",
                        c.paths.gnss, gnss_week, imu_week, shift));
      }
      // The configured time window, on the IMU's scale.
      const size_t before = d.gnss.size();
      d.gnss.erase(std::remove_if(d.gnss.begin(), d.gnss.end(),
                                  [&](const ins::GnssSample& g) {
                                    return g.t_s < c.start_time_s || g.t_s > c.end_time_s;
                                  }),
                   d.gnss.end());
      if (before > 0 && d.gnss.empty()) {
        throw InputError(c.paths.gnss, 0,
                         fmt::format("expected GNSS fixes inside the time window [{}, {}] s, "
                                     "got none of the {} read",
                                     c.start_time_s, c.end_time_s, before));
      }
    }
  }
  if (!d.imu_streamed) d.imu_span = imu::ImuSeriesSource(d.imu).Span();
  if (d.imu_span.count < 2 || d.imu.size() < 2) {
    throw InputError(imu_source, 0, "expected at least two IMU records in the time window");
  }
  KeepInsideImuSpan(gnss_source, d.imu_span.first_t_s, d.imu_span.last_t_s, &d);
  if (!c.paths.truth_nav.empty()) {
    d.truth = ReadNavFile(c.paths.truth_nav);
  }
  return d;
}

}  // namespace memsgins::io

#include "memsgins/io/inputs.h"

#include <fmt/format.h>

#include <algorithm>

#include "memsgins/error.h"
#include "memsgins/io/formats.h"
#include "memsgins/io/gps_time.h"
#include "memsgins/io/nav_file.h"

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

// Reads config's IMU into d (streamed: every record checked and counted, the first
// options.imu_prefix_s seconds kept). Returns the reader's source; *gps_week its GPS week.
std::string ReadImu(const ProcessingConfig& c, const InputOptions& options, InputData* d,
                    int* gps_week) {
  const ImuFormatEntry& format = ImuFormatOf(c);
  const std::unique_ptr<ImuReader> reader = format.reader(c)();
  if (options.stream_imu && format.streams) {
    d->imu_streamed = true;
    imu::ImuSample s;
    while (reader->Next(&s)) {
      if (d->imu_span.count == 0) d->imu_span.first_t_s = s.t_s;
      d->imu_span.last_t_s = s.t_s;
      ++d->imu_span.count;
      if (s.t_s - d->imu_span.first_t_s <= options.imu_prefix_s) d->imu.push_back(s);
    }
  } else {
    ReadAllImu(*reader, &d->imu);
  }
  Append(&d->warnings, reader->Warnings());
  *gps_week = reader->gps_week();
  if (*gps_week >= 0) {
    d->notes.push_back(
        fmt::format("{}: the IMU times are seconds of GPS week {}", reader->source(), *gps_week));
  }
  return reader->source();
}

// Reads config's GNSS (and the truth its source may carry) into d, on the IMU's GPS week
// and inside the configured time window. Returns the source.
std::string ReadGnss(const ProcessingConfig& c, int imu_week, InputData* d) {
  const GnssFormatEntry* format = GnssFormatOf(c);
  if (!format) return c.paths.gnss;
  GnssRead g = format->read(c);
  d->gnss = std::move(g.fixes);
  d->truth = std::move(g.truth);
  Append(&d->warnings, g.warnings);
  Append(&d->notes, g.notes);
  if (imu_week >= 0 && g.gps_week >= 0 && imu_week != g.gps_week) {
    const double shift = (g.gps_week - imu_week) * kSecondsPerWeek;
    for (ins::GnssSample& s : d->gnss) s.t_s += shift;
    d->notes.push_back(
        fmt::format("{}: GNSS times moved from GPS week {} onto the IMU's week "
                    "{} ({:+.0f} s)",
                    g.source, g.gps_week, imu_week, shift));
  }
  // The configured time window, on the IMU's scale.
  const size_t before = d->gnss.size();
  d->gnss.erase(std::remove_if(d->gnss.begin(), d->gnss.end(),
                               [&](const ins::GnssSample& s) {
                                 return s.t_s < c.start_time_s || s.t_s > c.end_time_s;
                               }),
                d->gnss.end());
  if (before > 0 && d->gnss.empty()) {
    throw InputError(g.source, 0,
                     fmt::format("expected GNSS fixes inside the time window [{}, {}] s, "
                                 "got none of the {} read",
                                 c.start_time_s, c.end_time_s, before));
  }
  return g.source;
}

}  // namespace

bool CanStreamImu(const ProcessingConfig& c) { return ImuFormatOf(c).streams; }

ImuReaderFactory ImuReaderOf(const ProcessingConfig& c) { return ImuFormatOf(c).reader(c); }

InputData ReadInputs(const ProcessingConfig& c, const InputOptions& options) {
  InputData d;
  int imu_week = -1;
  const std::string imu_source = ReadImu(c, options, &d, &imu_week);
  const std::string gnss_source = ReadGnss(c, imu_week, &d);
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

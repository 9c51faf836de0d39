#include "memsgins/io/gnss_file.h"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <algorithm>

#include "memsgins/error.h"
#include "memsgins/io/atomic_file.h"
#include "memsgins/math/so3.h"
#include "text_reader.h"

namespace memsgins::io {
namespace {

const std::vector<std::string_view> kGnss7Columns = {"sow",   "lat",   "lon",  "h",
                                                     "std_n", "std_e", "std_d"};
const std::vector<std::string_view> kGnss13Columns = {"sow",    "lat",    "lon",   "h",     "v_n",
                                                      "v_e",    "v_d",    "std_n", "std_e", "std_d",
                                                      "std_vn", "std_ve", "std_vd"};

constexpr const char* kGnssLayout =
    "7 numeric columns (sow lat lon h std_n std_e std_d) or 13 (sow lat lon h v_n v_e v_d "
    "std_n std_e std_d std_vn std_ve std_vd)";

// What a std column holds, for the checks and their messages.
struct StdKind {
  const char* quantity;  // "position" / "velocity"
  const char* unit;      // "m" / "m/s"
  double min;            // kMinGnssStdM / kMinGnssVelocityStdMps
  const char* min_text;  // the minimum in words
  const char* why;       // why smaller values are refused
};
constexpr StdKind kPositionStd = {"position", "m", kMinGnssStdM, "0.1 mm",
                                  "no GNSS fix is that precise"};
constexpr StdKind kVelocityStd = {"velocity", "m/s", kMinGnssVelocityStdMps, "0.1 mm/s",
                                  "no GNSS velocity is that precise"};

// Throws unless the std in 0-based column k is >= kind.min (NaN is refused by the parser).
void CheckStd(const internal::LineReader& lines, double std, int k, std::string_view name,
              const StdKind& kind) {
  if (!(std > 0.0)) {
    throw InputError(lines.path(), lines.line_number(),
                     fmt::format("expected a {} std > 0 {} in column {} ({}), got {}",
                                 kind.quantity, kind.unit, k + 1, name, std));
  }
  if (std < kind.min) {
    throw InputError(
        lines.path(), lines.line_number(),
        fmt::format("expected a {} std >= {} {} ({}) in column {} ({}), got {}: {}", kind.quantity,
                    kind.min, kind.unit, kind.min_text, k + 1, name, std, kind.why));
  }
}

}  // namespace

ins::GnssSeries ReadGnssFile(const std::string& path, const GnssReadOptions& options) {
  if (!(options.start_s <= options.end_s)) {
    throw InputError(path, 0,
                     fmt::format("expected a time window with start <= end, got [{}, {}]",
                                 options.start_s, options.end_s));
  }
  internal::LineReader lines(path, size_t{1} << 20);
  internal::TimeOrder time;
  ins::GnssSeries out;
  std::string_view line;
  double v[13];
  int columns = 0;
  long data_lines = 0;
  double first_t = 0.0;
  double last_t = 0.0;
  while (lines.NextDataLine(&line)) {
    const internal::ParsedLine parsed = internal::ParseNumbers(line, v, 13);
    const auto& names = parsed.count == 13 ? kGnss13Columns : kGnss7Columns;
    if (parsed.bad_field >= 0) internal::ThrowFieldError(lines, parsed, names);
    if (columns == 0 && (parsed.count == 7 || parsed.count == 13)) columns = parsed.count;
    if (parsed.count != columns) {
      internal::ThrowColumnCount(
          lines, parsed,
          columns == 0 ? std::string(kGnssLayout)
                       : fmt::format("{} numeric columns as on the first line ({})", columns,
                                     columns == 7 ? "sow lat lon h std_n std_e std_d"
                                                  : "sow lat lon h v_n v_e v_d std_n ..."));
    }
    const double t = time.Check(lines, v[0]);
    if (data_lines++ == 0) first_t = t;
    last_t = t;
    if (!(v[1] >= -90.0 && v[1] <= 90.0)) {
      throw InputError(
          path, lines.line_number(),
          fmt::format("expected latitude in [-90, 90] deg in column 2 (lat), got {}", v[1]));
    }
    if (!(v[2] >= -180.0 && v[2] < 360.0)) {
      throw InputError(
          path, lines.line_number(),
          fmt::format("expected longitude in [-180, 360) deg in column 3 (lon), got {}", v[2]));
    }
    if (!(v[3] >= -1.0e4 && v[3] <= 1.0e6)) {
      throw InputError(path, lines.line_number(),
                       fmt::format("expected ellipsoidal height in [-10000, 1000000] m in "
                                   "column 4 (h), got {}",
                                   v[3]));
    }
    const int s0 = columns == 7 ? 4 : 7;
    for (int k = s0; k < s0 + 3; ++k) {
      CheckStd(lines, v[k], k, names[static_cast<size_t>(k)], kPositionStd);
    }
    if (columns == 13) {
      for (int k = 10; k < 13; ++k) {
        CheckStd(lines, v[k], k, names[static_cast<size_t>(k)], kVelocityStd);
      }
    }
    if (t < options.start_s) continue;
    if (t > options.end_s) break;
    ins::GnssSample s;
    s.t_s = t;
    s.llh = ins::Vec3(v[1] * math::kDegToRad, math::WrapPi(v[2] * math::kDegToRad), v[3]);
    s.std_ned_m = ins::Vec3(v[s0], v[s0 + 1], v[s0 + 2]);
    if (columns == 13) {
      s.has_velocity = true;
      s.v_ned_mps = ins::Vec3(v[4], v[5], v[6]);
      s.vel_std_ned_mps = ins::Vec3(v[10], v[11], v[12]);
    }
    out.push_back(s);
  }
  if (data_lines == 0) {
    throw InputError(path, 0,
                     fmt::format("expected GNSS fixes ({}), got an empty file", kGnssLayout));
  }
  if (out.empty() && options.require_records) {
    throw InputError(path, 0,
                     fmt::format("expected GNSS fixes inside the time window [{}, {}] s, got "
                                 "none (the fixes read span [{}, {}] s)",
                                 options.start_s, options.end_s, first_t, last_t));
  }
  return out;
}

void WriteGnssFile(const std::string& path, const ins::GnssSeries& fixes) {
  const size_t with_velocity = static_cast<size_t>(std::count_if(
      fixes.begin(), fixes.end(), [](const ins::GnssSample& s) { return s.has_velocity; }));
  if (with_velocity != 0 && with_velocity != fixes.size()) {
    throw Error(
        fmt::format("{}: {} of {} GNSS fixes carry a velocity: one file holds fixes "
                    "all with or all without a velocity",
                    path, with_velocity, fixes.size()));
  }
  AtomicFileWriter writer(path);
  auto out = std::back_inserter(writer.buffer());
  for (const ins::GnssSample& s : fixes) {
    const double lat_deg = s.llh.x() * math::kRadToDeg;
    const double lon_deg = s.llh.y() * math::kRadToDeg;
    if (with_velocity == 0) {
      fmt::format_to(out, FMT_COMPILE("{} {} {} {} {} {} {}\n"), s.t_s, lat_deg, lon_deg, s.llh.z(),
                     s.std_ned_m.x(), s.std_ned_m.y(), s.std_ned_m.z());
    } else {
      fmt::format_to(out, FMT_COMPILE("{} {} {} {} {} {} {} {} {} {} {} {} {}\n"), s.t_s, lat_deg,
                     lon_deg, s.llh.z(), s.v_ned_mps.x(), s.v_ned_mps.y(), s.v_ned_mps.z(),
                     s.std_ned_m.x(), s.std_ned_m.y(), s.std_ned_m.z(), s.vel_std_ned_mps.x(),
                     s.vel_std_ned_mps.y(), s.vel_std_ned_mps.z());
    }
    writer.MaybeFlush();
  }
  writer.Commit();
}

}  // namespace memsgins::io

#include "memsgins/io/rtklib_pos.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/io/gnss_file.h"
#include "memsgins/io/gps_time.h"
#include "memsgins/math/so3.h"
#include "text_reader.h"

namespace memsgins::io {
namespace {

using math::Vec3;

enum class TimeScale { kGpst, kUtc, kJst };
enum class PositionLayout { kLlhDeg, kLlhDms, kEcef };

constexpr int kMaxFields = 64;

// Where each quantity sits on a data line (0-based field indices).
struct Layout {
  TimeScale scale = TimeScale::kGpst;
  PositionLayout position = PositionLayout::kLlhDeg;
  int pos = 2;  // first field of the position
  int q = -1;
  int sd[3] = {-1, -1, -1};    // sdn sde sdu, or sdx sdy sdz
  int sdc[3] = {-1, -1, -1};   // sdxy sdyz sdzx (ECEF)
  int vel[3] = {-1, -1, -1};   // vn ve vu, or vx vy vz (out-outvel); all or none
  int sdv[3] = {-1, -1, -1};   // sdvn sdve sdvu, or sdvx sdvy sdvz; may be absent
  int sdvc[3] = {-1, -1, -1};  // sdvxy sdvyz sdvzx (ECEF); may be absent
  int fields = 0;              // fields a data line needs
  std::string column_line;     // the header line the layout came from (empty = assumed)
  bool HasVelocity() const { return vel[0] >= 0; }
  bool HasVelocityStd() const { return sdv[0] >= 0 && sdv[1] >= 0 && sdv[2] >= 0; }
};

std::vector<std::string> Tokens(const std::string& s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == ',')) ++i;
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != ',') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// Records a velocity column name (RTKLIB's out-outvel columns: vn(m/s) ve(m/s) vu(m/s) sdvn
// sdve sdvu sdvne sdveu sdvun for lat/lon/height, vx(m/s) vy(m/s) vz(m/s) sdvx sdvy sdvz sdvxy
// sdvyz sdvzx for ECEF) at 0-based field index `field`; nothing when n is none of them.
void VelocityColumn(const std::string& n, int field, Layout* l) {
  static const char* const kVelocity[3][2] = {{"vn(", "vx("}, {"ve(", "vy("}, {"vu(", "vz("}};
  static const char* const kStd[3][2] = {{"sdvn", "sdvx"}, {"sdve", "sdvy"}, {"sdvu", "sdvz"}};
  static const char* const kCross[3] = {"sdvxy", "sdvyz", "sdvzx"};
  for (int k = 0; k < 3; ++k) {
    for (const char* name : kVelocity[k]) {
      if (StartsWith(n, name)) {
        l->vel[k] = field;
        return;
      }
    }
    if (n == kCross[k]) {
      l->sdvc[k] = field;
      return;
    }
  }
  for (int k = 0; k < 3; ++k) {
    for (const char* name : kStd[k]) {
      if (n == name) {
        l->sdv[k] = field;
        return;
      }
    }
  }
}

// The layout from the header line naming the columns; nullopt when the line is not one.
std::optional<Layout> LayoutFromHeader(const std::string& line, const std::string& path) {
  const std::vector<std::string> names = Tokens(line);
  if (names.size() < 4) return std::nullopt;
  bool is_columns = false;
  for (const std::string& n : names) {
    if (StartsWith(n, "latitude(") || StartsWith(n, "x-ecef(") || StartsWith(n, "e-baseline(")) {
      is_columns = true;
    }
  }
  if (!is_columns) return std::nullopt;
  Layout l;
  l.column_line = line;
  const std::string& scale = names[0];
  if (scale == "GPST") {
    l.scale = TimeScale::kGpst;
  } else if (scale == "UTC") {
    l.scale = TimeScale::kUtc;
  } else if (scale == "JST") {
    l.scale = TimeScale::kJst;
  } else {
    throw InputError(path, 0,
                     fmt::format("expected the RTKLIB column header to start with the time scale "
                                 "GPST, UTC or JST, got '{}' (header: '{}')",
                                 scale, line));
  }
  int field = 2;  // the time takes two fields
  bool has_lat = false, has_lon = false, has_h = false, has_x = false, has_y = false, has_z = false;
  for (size_t i = 1; i < names.size(); ++i) {
    const std::string& n = names[i];
    int width = 1;
    if (StartsWith(n, "latitude(d'") || StartsWith(n, "longitude(d'")) width = 3;
    if (StartsWith(n, "e-baseline") || StartsWith(n, "n-baseline") || StartsWith(n, "u-baseline")) {
      throw InputError(path, 0,
                       "expected RTKLIB positions as latitude/longitude/height or x/y/z-ecef, got "
                       "an e/n/u-baseline solution (it needs the base position): output the "
                       "solution as lat/lon/height (RTKLIB option out-solformat=llh)");
    }
    if (StartsWith(n, "latitude")) {
      if (width == 3) l.position = PositionLayout::kLlhDms;
      if (field != 2) throw InputError(path, 0, "expected the latitude right after the time");
      has_lat = true;
    } else if (StartsWith(n, "longitude")) {
      has_lon = true;
    } else if (StartsWith(n, "height")) {
      has_h = true;
    } else if (StartsWith(n, "x-ecef")) {
      l.position = PositionLayout::kEcef;
      if (field != 2) throw InputError(path, 0, "expected x-ecef right after the time");
      has_x = true;
    } else if (StartsWith(n, "y-ecef")) {
      has_y = true;
    } else if (StartsWith(n, "z-ecef")) {
      has_z = true;
    } else if (n == "Q") {
      l.q = field;
    } else if (StartsWith(n, "sdn(") || StartsWith(n, "sdx(")) {
      l.sd[0] = field;
    } else if (StartsWith(n, "sde(") || StartsWith(n, "sdy(")) {
      l.sd[1] = field;
    } else if (StartsWith(n, "sdu(") || StartsWith(n, "sdz(")) {
      l.sd[2] = field;
    } else if (StartsWith(n, "sdxy(")) {
      l.sdc[0] = field;
    } else if (StartsWith(n, "sdyz(")) {
      l.sdc[1] = field;
    } else if (StartsWith(n, "sdzx(")) {
      l.sdc[2] = field;
    } else {
      VelocityColumn(n, field, &l);  // the other columns (ns, age, ratio, ...) are not read
    }
    field += width;
  }
  const bool llh = has_lat && has_lon && has_h;
  const bool xyz = has_x && has_y && has_z;
  if (!llh && !xyz) {
    throw InputError(path, 0,
                     fmt::format("expected RTKLIB position columns latitude longitude height or "
                                 "x-ecef y-ecef z-ecef in the header, got '{}'",
                                 line));
  }
  if (l.q < 0 || l.sd[0] < 0 || l.sd[1] < 0 || l.sd[2] < 0) {
    throw InputError(path, 0,
                     fmt::format("expected the RTKLIB columns Q and the std ({}) in the header, "
                                 "got '{}'",
                                 xyz ? "sdx sdy sdz" : "sdn sde sdu", line));
  }
  if (xyz && (l.sdc[0] < 0 || l.sdc[1] < 0 || l.sdc[2] < 0)) {
    throw InputError(path, 0,
                     fmt::format("expected the ECEF covariance columns sdxy sdyz sdzx in the "
                                 "header, got '{}'",
                                 line));
  }
  const int velocity_columns = (l.vel[0] >= 0) + (l.vel[1] >= 0) + (l.vel[2] >= 0);
  if (velocity_columns != 0 && velocity_columns != 3) {
    throw InputError(path, 0,
                     fmt::format("expected the RTKLIB velocity columns {} all three or none in "
                                 "the header, got '{}'",
                                 xyz ? "vx vy vz" : "vn ve vu", line));
  }
  l.fields = 0;
  for (int k : {l.q, l.sd[0], l.sd[1], l.sd[2], l.sdc[0], l.sdc[1], l.sdc[2], l.vel[0], l.vel[1],
                l.vel[2], l.sdv[0], l.sdv[1], l.sdv[2], l.sdvc[0], l.sdvc[1], l.sdvc[2]}) {
    l.fields = std::max(l.fields, k + 1);
  }
  l.fields = std::max(l.fields, l.pos + (l.position == PositionLayout::kLlhDms ? 7 : 3));
  return l;
}

// RTKLIB's default layout (GPST, lat/lon/height in degrees) for files without a header.
Layout DefaultLayout() {
  Layout l;
  l.q = 5;
  l.sd[0] = 7;
  l.sd[1] = 8;
  l.sd[2] = 9;
  l.fields = 10;
  return l;
}

// The fields of the current data line, parsed with errors naming the file, the line and the
// field.
class FieldParser final {
 public:
  FieldParser(const std::string& path, const internal::LineReader& lines,
              const std::string_view* fields)
      : path_(path), lines_(lines), f_(fields) {}

  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(path_, lines_.line_number(), what);
  }
  // The finite number in 0-based field k.
  double Number(int k, const char* name) const {
    double v = 0.0;
    if (!internal::ParseField(f_[k], &v)) {
      Fail(fmt::format("expected a finite number in field {} ({}), got '{}'", k + 1, name,
                       std::string(f_[k].substr(0, 40))));
    }
    return v;
  }
  // The integer in text s, 0-based field k.
  int Integer(std::string_view s, int k, const char* name) const {
    double v = 0.0;
    if (!internal::ParseField(s, &v) || v != std::floor(v) || std::abs(v) > 1e9) {
      Fail(fmt::format("expected an integer in field {} ({}), got '{}'", k + 1, name,
                       std::string(s.substr(0, 40))));
    }
    return static_cast<int>(v);
  }
  std::string_view Field(int k) const { return f_[k]; }

 private:
  const std::string& path_;
  const internal::LineReader& lines_;
  const std::string_view* f_;
};

// The epoch's GPS time from the first two fields: "yyyy/mm/dd hh:mm:ss.sss" or "week tow", on
// the time scale of the header (UTC: GPS = UTC + leap_seconds; JST = UTC + 9 h).
GpsTime EpochTime(const FieldParser& p, TimeScale scale, double leap_seconds) {
  GpsTime gt;
  const double leap = scale == TimeScale::kGpst  ? 0.0
                      : scale == TimeScale::kUtc ? leap_seconds
                                                 : leap_seconds - 9.0 * 3600.0;
  const std::string_view d = p.Field(0);
  if (d.find('/') != std::string_view::npos) {
    int y = 0, mo = 0, dd = 0;
    double ss = 0.0;
    const std::string date(d), tod(p.Field(1));
    char extra = 0;
    if (std::sscanf(date.c_str(), "%d/%d/%d%c", &y, &mo, &dd, &extra) != 3 || mo < 1 || mo > 12 ||
        dd < 1 || dd > 31 || y < 1980 || y > 2200) {
      p.Fail(fmt::format("expected a date yyyy/mm/dd in field 1, got '{}'", date));
    }
    const size_t c1 = tod.find(':'), c2 = tod.rfind(':');
    double hv = 0.0, mv = 0.0;
    if (c1 == std::string::npos || c2 == c1 ||
        !internal::ParseField(std::string_view(tod).substr(0, c1), &hv) ||
        !internal::ParseField(std::string_view(tod).substr(c1 + 1, c2 - c1 - 1), &mv) ||
        !internal::ParseField(std::string_view(tod).substr(c2 + 1), &ss) || hv < 0 || hv > 23 ||
        mv < 0 || mv > 59 || ss < 0.0 || ss >= 61.0 || hv != std::floor(hv) ||
        mv != std::floor(mv)) {
      p.Fail(fmt::format("expected a time of day hh:mm:ss.sss in field 2, got '{}'", tod));
    }
    return GpsTimeFromCalendar(y, mo, dd, static_cast<int>(hv), static_cast<int>(mv), ss, leap);
  }
  const int week = p.Integer(d, 0, "GPS week");
  const double tow = p.Number(1, "time of week");
  if (week < 0 || tow < 0.0 || tow >= kSecondsPerWeek) {
    p.Fail(fmt::format("expected a GPS week >= 0 and a time of week in [0, 604800), got {} {}",
                       week, tow));
  }
  gt.week = week;
  gt.sow_s = tow + leap;
  while (gt.sow_s < 0.0) {
    gt.sow_s += kSecondsPerWeek;
    --gt.week;
  }
  while (gt.sow_s >= kSecondsPerWeek) {
    gt.sow_s -= kSecondsPerWeek;
    ++gt.week;
  }
  return gt;
}

// The epoch's antenna position (latitude and longitude in radians, ellipsoidal height).
Vec3 EpochLlh(const FieldParser& p, const Layout& l) {
  const int i = l.pos;
  if (l.position == PositionLayout::kEcef) {
    const Vec3 r_e(p.Number(i, "x-ecef"), p.Number(i + 1, "y-ecef"), p.Number(i + 2, "z-ecef"));
    if (!(r_e.norm() > 6.0e6 && r_e.norm() < 8.0e6)) {
      p.Fail(
          fmt::format("expected an ECEF position 6000-8000 km from the Earth's centre, got "
                      "{:.1f} km",
                      r_e.norm() / 1e3));
    }
    return earth::GeodeticFromEcef(r_e);
  }
  double lat = 0.0, lon = 0.0, h = 0.0;
  if (l.position == PositionLayout::kLlhDeg) {
    lat = p.Number(i, "latitude");
    lon = p.Number(i + 1, "longitude");
    h = p.Number(i + 2, "height");
  } else {
    auto dms = [&](int k, const char* name) {
      const double deg = p.Number(k, name), min = p.Number(k + 1, name),
                   sec = p.Number(k + 2, name);
      if (min < 0.0 || min >= 60.0 || sec < 0.0 || sec >= 60.0 || min != std::floor(min)) {
        p.Fail(
            fmt::format("expected {} as degrees, minutes [0, 60) and seconds [0, 60), got "
                        "{} {} {}",
                        name, deg, min, sec));
      }
      const bool negative = !p.Field(k).empty() && p.Field(k)[0] == '-';
      const double a = std::fabs(deg) + min / 60.0 + sec / 3600.0;
      return negative ? -a : a;
    };
    lat = dms(i, "latitude");
    lon = dms(i + 3, "longitude");
    h = p.Number(i + 6, "height");
  }
  if (!(lat >= -90.0 && lat <= 90.0)) {
    p.Fail(fmt::format("expected latitude in [-90, 90] deg, got {}", lat));
  }
  if (!(lon >= -180.0 && lon < 360.0)) {
    p.Fail(fmt::format("expected longitude in [-180, 360) deg, got {}", lon));
  }
  if (!(h >= -1.0e4 && h <= 1.0e6)) {
    p.Fail(fmt::format("expected ellipsoidal height in [-10000, 1000000] m, got {}", h));
  }
  return Vec3(lat * math::kDegToRad, math::WrapPi(lon * math::kDegToRad), h);
}

// The epoch's position std in NED as reported (sdn sde sdu; or the diagonal of the ECEF
// covariance rotated into NED at llh), before any floor.
Vec3 EpochStdNed(const FieldParser& p, const Layout& l, const Vec3& llh) {
  Vec3 sd(p.Number(l.sd[0], "std"), p.Number(l.sd[1], "std"), p.Number(l.sd[2], "std"));
  if (l.position == PositionLayout::kEcef) {
    auto cov = [](double signed_sqrt) { return signed_sqrt * std::fabs(signed_sqrt); };
    math::Mat3 c_e;
    const double cxy = cov(p.Number(l.sdc[0], "sdxy")), cyz = cov(p.Number(l.sdc[1], "sdyz")),
                 czx = cov(p.Number(l.sdc[2], "sdzx"));
    c_e << sd.x() * sd.x(), cxy, czx, cxy, sd.y() * sd.y(), cyz, czx, cyz, sd.z() * sd.z();
    const math::Mat3 R_en = earth::RotationEcefFromNed(llh.x(), llh.y());
    const math::Mat3 c_n = R_en.transpose() * c_e * R_en;
    sd = c_n.diagonal().cwiseMax(0.0).cwiseSqrt();
  }
  return sd;
}

// The fix's velocity from the data line's fields (a layout with velocity columns), into
// s->v_ned_mps and s->vel_std_ned_mps (s->llh already set): lat/lon/height layouts give
// (vn, ve, -vu) with the std (sdvn, sdve, sdvu); ECEF ones R_ne v_e with the diagonal of
// R_ne C_e R_en, C_e from sdvx sdvy sdvz and the signed square roots sdvxy sdvyz sdvzx. A std
// component below kMinGnssVelocityStdMps (RTKLIB prints 0 where it has none) or without a
// column takes options.velocity_std_ned_mps; without it that is an error. Returns false (no
// velocity) for an epoch whose velocity and velocity std (columns present) are all zero:
// RTKLIB found none.
bool ReadVelocity(const Layout& l, const FieldParser& p, const RtklibReadOptions& options,
                  ins::GnssSample* s) {
  const bool ecef = l.position == PositionLayout::kEcef;
  static const char* const kVelocityNames[2][3] = {{"vn", "ve", "vu"}, {"vx", "vy", "vz"}};
  static const char* const kStdNames[2][3] = {{"sdvn", "sdve", "sdvu"}, {"sdvx", "sdvy", "sdvz"}};
  Vec3 v = Vec3::Zero();
  Vec3 sd = Vec3::Zero();
  for (int k = 0; k < 3; ++k) v[k] = p.Number(l.vel[k], kVelocityNames[ecef][k]);
  if (l.HasVelocityStd()) {
    for (int k = 0; k < 3; ++k) {
      sd[k] = p.Number(l.sdv[k], kStdNames[ecef][k]);
      if (sd[k] < 0.0) {
        p.Fail(fmt::format("expected a velocity std >= 0 m/s in field {} ({}), got {}",
                           l.sdv[k] + 1, kStdNames[ecef][k], sd[k]));
      }
    }
  }
  if (l.HasVelocityStd() && (v.array() == 0.0).all() && (sd.array() == 0.0).all()) return false;
  if (ecef) {
    math::Mat3 c_e = sd.cwiseAbs2().asDiagonal();
    if (l.sdvc[0] >= 0 && l.sdvc[1] >= 0 && l.sdvc[2] >= 0) {
      auto cov = [](double signed_sqrt) { return signed_sqrt * std::fabs(signed_sqrt); };
      c_e(0, 1) = c_e(1, 0) = cov(p.Number(l.sdvc[0], "sdvxy"));
      c_e(1, 2) = c_e(2, 1) = cov(p.Number(l.sdvc[1], "sdvyz"));
      c_e(2, 0) = c_e(0, 2) = cov(p.Number(l.sdvc[2], "sdvzx"));
    }
    const math::Mat3 R_en = earth::RotationEcefFromNed(s->llh.x(), s->llh.y());
    v = R_en.transpose() * v;
    sd = (R_en.transpose() * c_e * R_en).diagonal().cwiseMax(0.0).cwiseSqrt();
  } else {
    v.z() = -v.z();  // up -> down
  }
  static const char* const kNedNames[3] = {"north", "east", "down"};
  for (int k = 0; k < 3; ++k) {
    if (sd[k] >= kMinGnssVelocityStdMps) continue;
    if (options.velocity_std_ned_mps) {
      sd[k] = (*options.velocity_std_ned_mps)[k];
    } else if (!l.HasVelocityStd()) {
      p.Fail(
          fmt::format("expected the velocity std columns ({} {} {}) in the header or "
                      "input.gnss_velocity_std_mps, got neither",
                      kStdNames[ecef][0], kStdNames[ecef][1], kStdNames[ecef][2]));
    } else {
      p.Fail(
          fmt::format("expected a velocity std >= {} m/s (0.1 mm/s) {}, got {} (set "
                      "input.gnss_velocity_std_mps to give such epochs a velocity std)",
                      kMinGnssVelocityStdMps,
                      ecef ? fmt::format("{} from fields {}-{} (sdvx sdvy sdvz) rotated into "
                                         "NED",
                                         kNedNames[k], l.sdv[0] + 1, l.sdv[2] + 1)
                           : fmt::format("in field {} ({})", l.sdv[k] + 1, kStdNames[0][k]),
                      sd[k]));
    }
  }
  s->has_velocity = true;
  s->v_ned_mps = v;
  s->vel_std_ned_mps = sd;
  return true;
}

const char* ScaleName(TimeScale s) {
  return s == TimeScale::kGpst ? "GPST" : s == TimeScale::kUtc ? "UTC" : "JST";
}

}  // namespace

RtklibData ReadRtklibPos(const std::string& path, const RtklibReadOptions& options) {
  if (!(options.start_s <= options.end_s)) {
    throw InputError(path, 0,
                     fmt::format("expected a time window with start <= end, got [{}, {}]",
                                 options.start_s, options.end_s));
  }
  internal::LineReader lines(path, size_t{1} << 20);
  internal::TimeOrder order;
  RtklibData out;
  std::string_view line;
  std::string_view f[kMaxFields];
  std::optional<Layout> layout;
  long epochs = 0;
  double first_t = 0.0, last_t = 0.0;
  bool warned_geodetic = false;
  const FieldParser p(path, lines, f);
  while (lines.NextDataLine(&line)) {
    if (!layout) {
      // The header has been read: the last line naming the columns sets the layout.
      for (auto it = lines.percent_comments().rbegin(); it != lines.percent_comments().rend();
           ++it) {
        layout = LayoutFromHeader(*it, path);
        if (layout) break;
      }
      if (!layout) {
        layout = DefaultLayout();
        out.warnings.push_back(fmt::format(
            "{}: no RTKLIB column header ('%  GPST latitude(deg) ...'): assumed GPST and "
            "latitude/longitude(deg)/height(m), Q, ns, sdn, sde, sdu",
            path));
      }
      for (const std::string& c : lines.percent_comments()) {
        if (!warned_geodetic && c.find("geodetic") != std::string::npos) {
          warned_geodetic = true;
          out.warnings.push_back(fmt::format(
              "{}: the header says the heights are geodetic (above the geoid); memsgins takes "
              "heights as ellipsoidal: output ellipsoidal heights from RTKLIB",
              path));
        }
      }
    }
    const Layout& l = *layout;
    const int count = internal::SplitFields(line, f, kMaxFields);
    if (count < l.fields) {
      p.Fail(
          fmt::format("expected at least {} fields (time, position, Q, ns, std ... as in the "
                      "header{}), got {}",
                      l.fields, l.column_line.empty() ? "" : ": '" + l.column_line + "'", count));
    }
    const GpsTime gt = EpochTime(p, l.scale, options.leap_seconds);
    if (epochs == 0) out.gps_week = gt.week;
    const double t = order.Check(lines, (gt.week - out.gps_week) * kSecondsPerWeek + gt.sow_s);
    if (epochs++ == 0) first_t = t;
    last_t = t;

    ins::GnssSample s;
    s.t_s = t;
    s.llh = EpochLlh(p, l);
    const int q = p.Integer(p.Field(l.q), l.q, "Q");
    s.quality = q;
    const size_t qi = q >= 1 && q <= 6 ? static_cast<size_t>(q) : 0;
    Vec3 sd = EpochStdNed(p, l, s.llh);
    if (t < options.start_s) continue;
    if (t > options.end_s) break;
    ++out.read_by_quality[qi];
    if (!options.quality.empty() &&
        std::find(options.quality.begin(), options.quality.end(), q) == options.quality.end()) {
      continue;
    }
    const double floor_m = options.min_std_m[qi];
    sd = sd.cwiseMax(floor_m);
    for (int k = 0; k < 3; ++k) {
      if (!(sd[k] >= kMinGnssStdM) || !std::isfinite(sd[k])) {
        p.Fail(fmt::format(
            "expected a position std {} in field {}, got {} (set "
            "input.gnss_min_std_m to give such epochs a std)",
            sd[k] > 0.0 ? fmt::format(">= {} m (0.1 mm)", kMinGnssStdM) : std::string("> 0 m"),
            l.sd[k] + 1, sd[k]));
      }
    }
    s.std_ned_m = sd;
    if (l.HasVelocity() && !ReadVelocity(l, p, options, &s)) {
      ++out.epochs_without_velocity;
    }
    ++out.kept_by_quality[qi];
    out.fixes.push_back(s);
  }
  if (out.epochs_without_velocity > 0) {
    out.warnings.push_back(fmt::format(
        "{}: {} of the kept epochs have a zero velocity with a zero std (no velocity solution): "
        "read as positions only",
        path, out.epochs_without_velocity));
  }
  if (epochs == 0) {
    throw InputError(path, 0,
                     "expected RTKLIB solution epochs, got none (an empty file or only "
                     "'%' header lines)");
  }
  long in_window = 0;
  for (long n : out.read_by_quality) in_window += n;
  if (in_window == 0) {
    throw InputError(
        path, 0,
        fmt::format("expected RTKLIB epochs inside the time window [{}, {}] s, got "
                    "none (the epochs read span [{}, {}] s {})",
                    options.start_s, options.end_s, first_t, last_t, ScaleName(layout->scale)));
  }
  if (out.fixes.empty()) {
    std::string have;
    for (size_t q = 0; q < out.read_by_quality.size(); ++q) {
      if (out.read_by_quality[q] > 0) {
        have += fmt::format("{}{} with Q={}", have.empty() ? "" : ", ", out.read_by_quality[q],
                            q == 0 ? std::string("other") : std::to_string(q));
      }
    }
    std::string want;
    for (int q : options.quality) want += fmt::format("{}{}", want.empty() ? "" : ", ", q);
    throw InputError(path, 0,
                     fmt::format("expected epochs of quality Q in [{}] (input.gnss_quality), got "
                                 "none: the file has {}",
                                 want, have));
  }
  return out;
}

}  // namespace memsgins::io

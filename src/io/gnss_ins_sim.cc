#include "memsgins/io/gnss_ins_sim.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

#include "memsgins/error.h"
#include "memsgins/io/gnss_file.h"
#include "memsgins/imu/units.h"
#include "memsgins/math/so3.h"
#include "text_reader.h"

namespace memsgins::io {
namespace {

namespace fs = std::filesystem;
using math::Vec3;

// One gnss-ins-sim CSV: the header's names and units, and the rows.
struct SimCsv {
  std::string path;
  std::vector<std::string> names;
  std::vector<std::string> units;  // "" where a column has none
  size_t columns = 0;
  std::vector<double> values;  // row-major
  std::vector<long> lines;     // 1-based line of each row
  size_t rows() const { return columns == 0 ? 0 : values.size() / columns; }
  double at(size_t r, size_t c) const { return values[r * columns + c]; }
};

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r' || s[b] == '"')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '"')) {
    --e;
  }
  return s.substr(b, e - b);
}

// Reads path with `columns` columns; nullopt when the file is absent and not mandatory.
std::optional<SimCsv> ReadSimCsv(const std::string& path, size_t columns, bool mandatory,
                                 const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    if (!mandatory) return std::nullopt;
    throw InputError(
        path, 0,
        fmt::format("expected the gnss-ins-sim file with {} here, got no such file", what));
  }
  SimCsv t;
  t.path = path;
  {
    std::ifstream in(path, std::ios::binary);
    std::string header;
    std::getline(in, header);
    if (header.size() >= 3 && header.compare(0, 3, "\xEF\xBB\xBF") == 0) header.erase(0, 3);
    if (!header.empty() && header[0] == '#') header.erase(0, 1);
    size_t b = 0;
    while (b <= header.size()) {
      size_t e = header.find(',', b);
      if (e == std::string::npos) e = header.size();
      const std::string col = Trim(header.substr(b, e - b));
      std::string name = col, unit;
      const size_t open = col.find('(');
      const size_t close = col.rfind(')');
      if (open != std::string::npos && close != std::string::npos && close > open) {
        name = Trim(col.substr(0, open));
        unit = Trim(col.substr(open + 1, close - open - 1));
      }
      t.names.push_back(name);
      t.units.push_back(unit);
      b = e + 1;
    }
    double probe = 0.0;
    if (t.names.empty() || internal::ParseField(t.names[0], &probe)) {
      throw InputError(path, 1,
                       fmt::format("expected a gnss-ins-sim header line (\"name (unit),...\"), "
                                   "got a data line"));
    }
    if (t.names.size() != columns) {
      throw InputError(path, 1,
                       fmt::format("expected {} columns in the header ({}), got {}", columns, what,
                                   t.names.size()));
    }
  }
  t.columns = columns;
  internal::LineReader lines(path);
  lines.SkipFirstLines(1);
  std::string_view line;
  std::vector<double> v(columns);
  std::vector<std::string_view> names_view;
  for (const std::string& n : t.names) names_view.emplace_back(n);
  while (lines.NextDataLine(&line)) {
    const internal::ParsedLine p =
        internal::ParseNumbers(line, v.data(), static_cast<int>(columns));
    if (p.bad_field >= 0) internal::ThrowFieldError(lines, p, names_view);
    if (p.count != static_cast<int>(columns)) {
      internal::ThrowColumnCount(lines, p, fmt::format("{} numeric columns ({})", columns, what));
    }
    t.values.insert(t.values.end(), v.begin(), v.end());
    t.lines.push_back(lines.line_number());
  }
  if (t.rows() == 0) {
    throw InputError(path, 0, fmt::format("expected rows of {}, got an empty file", what));
  }
  return t;
}

// Scale from a header unit to SI; throws for an unknown unit.
double UnitScale(const SimCsv& t, size_t column, const std::vector<std::string>& si,
                 const std::vector<std::pair<std::string, double>>& others) {
  const std::string& u = t.units[column];
  for (const std::string& s : si) {
    if (u == s) return 1.0;
  }
  for (const auto& [name, scale] : others) {
    if (u == name) return scale;
  }
  std::string list;
  for (const std::string& s : si) list += (list.empty() ? "" : ", ") + s;
  for (const auto& o : others) list += ", " + o.first;
  throw InputError(t.path, 1,
                   fmt::format("expected the unit of column {} ({}) to be one of {}, got '{}'",
                               column + 1, t.names[column], list, u));
}

void CheckRows(const SimCsv& a, const SimCsv& b) {
  if (a.rows() != b.rows()) {
    throw InputError(
        b.path, 0,
        fmt::format("expected as many rows as {} ({}), got {}", a.path, a.rows(), b.rows()));
  }
}

}  // namespace

struct GnssInsSimImuReader::Columns {
  SimCsv time, gyro, accel;
  double gyro_scale[3] = {1.0, 1.0, 1.0};
  double accel_scale[3] = {1.0, 1.0, 1.0};
  internal::GapChecker gaps;
  Columns(SimCsv t, SimCsv g, SimCsv a, double nominal_dt_s, double max_gap_s)
      : time(std::move(t)),
        gyro(std::move(g)),
        accel(std::move(a)),
        gaps(nominal_dt_s, max_gap_s) {}
};

namespace {
// The folder exists and the nominal IMU rate is positive.
void CheckFolderAndRate(const std::string& folder, const GnssInsSimReadOptions& o) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(folder, 0, "expected a gnss-ins-sim output folder, got no such folder");
  }
  if (!(o.nominal_rate_hz > 0.0)) {
    throw InputError(folder, 0,
                     fmt::format("expected a nominal IMU rate > 0 Hz (input.imu_rate_hz), got {}",
                                 o.nominal_rate_hz));
  }
}
}  // namespace

GnssInsSimImuReader::GnssInsSimImuReader(const std::string& folder,
                                         const GnssInsSimReadOptions& o)
    : folder_(folder), options_(o) {
  CheckFolderAndRate(folder, o);
  auto file = [&](const std::string& name) { return (fs::path(folder) / name).string(); };
  const std::string run = std::to_string(o.run);
  SimCsv time = *ReadSimCsv(file("time.csv"), 1, true, "the IMU sample times");
  SimCsv gyro = *ReadSimCsv(file("gyro-" + run + ".csv"), 3, true, "the gyro rates");
  SimCsv accel = *ReadSimCsv(file("accel-" + run + ".csv"), 3, true, "the specific force");
  columns_ = std::make_unique<Columns>(std::move(time), std::move(gyro), std::move(accel),
                                       1.0 / o.nominal_rate_hz, o.max_gap_s);
  Columns& c = *columns_;
  const double deg = imu::DegToRad(1.0);
  for (size_t k = 0; k < 3; ++k) {
    c.gyro_scale[k] =
        UnitScale(c.gyro, k, {"rad/s"}, {{"deg/s", deg}, {"deg/hr", deg / 3600.0}});
    c.accel_scale[k] = UnitScale(c.accel, k, {"m/s^2", "m/s2"}, {{"g", imu::GToMps2(1.0)}});
  }
  CheckRows(c.time, c.gyro);
  CheckRows(c.time, c.accel);
}

GnssInsSimImuReader::~GnssInsSimImuReader() = default;

std::size_t GnssInsSimImuReader::EstimatedRecords() const { return columns_->time.rows(); }

std::vector<std::string> GnssInsSimImuReader::Warnings() const {
  if (columns_->gaps.count() == 0) return {};
  return {columns_->gaps.Summary(columns_->time.path)};
}

bool GnssInsSimImuReader::Next(imu::ImuSample* sample) {
  if (finished_) return false;
  const GnssInsSimReadOptions& o = options_;
  Columns& c = *columns_;
  while (next_row_ < c.time.rows()) {
    const size_t r = next_row_++;
    const double t = c.time.at(r, 0) + o.time_offset_s;
    Vec3 w, f;
    for (int k = 0; k < 3; ++k) {
      w[k] = c.gyro.at(r, static_cast<size_t>(k)) * c.gyro_scale[k];
      f[k] = c.accel.at(r, static_cast<size_t>(k)) * c.accel_scale[k];
    }
    if (r > 0 && !(t > t_prev_s_)) {
      throw InputError(c.time.path, c.time.lines[r],
                       fmt::format("expected increasing time, got {} after {}", c.time.at(r, 0),
                                   c.time.at(r - 1, 0)));
    }
    const double dt = r == 0 ? 1.0 / o.nominal_rate_hz : t - t_prev_s_;
    imu::ImuSample s;
    s.t_s = t;
    s.dtheta_rad = r == 0 ? Vec3(w * dt) : Vec3(0.5 * (w_prev_ + w) * dt);
    s.dv_mps = r == 0 ? Vec3(f * dt) : Vec3(0.5 * (f_prev_ + f) * dt);
    const double t_before = t_prev_s_;
    w_prev_ = w;
    f_prev_ = f;
    t_prev_s_ = t;
    if (t < o.start_s) continue;
    if (t > o.end_s) break;
    if (r > 0) c.gaps.Check(c.time.path, c.time.lines[r], t_before, t);
    *sample = s;
    ++delivered_;
    return true;
  }
  finished_ = true;
  if (delivered_ == 0) {
    throw InputError(
        c.time.path, 0,
        fmt::format("expected IMU samples inside the time window [{}, {}] s (after "
                    "the time offset of {} s), got none (they span [{}, {}] s)",
                    o.start_s, o.end_s, o.time_offset_s, c.time.at(0, 0) + o.time_offset_s,
                    t_prev_s_));
  }
  return false;
}

GnssInsSimData ReadGnssInsSimFolder(const std::string& folder, const GnssInsSimReadOptions& o) {
  CheckFolderAndRate(folder, o);
  if (!(o.gnss_std_ned_m.minCoeff() >= kMinGnssStdM)) {
    throw InputError(folder, 0,
                     fmt::format("expected a GNSS std >= {} m for the gnss-ins-sim fixes, got {}",
                                 kMinGnssStdM, o.gnss_std_ned_m.minCoeff()));
  }
  auto file = [&](const std::string& name) { return (fs::path(folder) / name).string(); };
  const std::string run = std::to_string(o.run);
  const double deg = imu::DegToRad(1.0);
  GnssInsSimData out;

  // IMU.
  if (o.read_imu) {
    GnssInsSimImuReader reader(folder, o);
    ReadAllImu(reader, &out.imu);
    for (std::string& w : reader.Warnings()) out.warnings.push_back(std::move(w));
  }

  // GNSS.
  if (o.read_gnss) {
    const std::optional<SimCsv> gps_time = ReadSimCsv(file("gps_time.csv"), 1, false, "GPS times");
    const std::optional<SimCsv> gps =
        ReadSimCsv(file("gps-" + run + ".csv"), 6, false, "the GPS fixes");
    if (gps_time && gps) {
      CheckRows(*gps_time, *gps);
      std::optional<SimCsv> visibility =
          ReadSimCsv(file("gps_visibility.csv"), 1, false, "the GPS visibility");
      if (visibility && visibility->rows() != gps->rows()) {
        out.warnings.push_back(fmt::format("{}: {} rows for {} GPS fixes: visibility ignored",
                                           visibility->path, visibility->rows(), gps->rows()));
        visibility.reset();
      }
      double ang[2];
      for (size_t k = 0; k < 2; ++k) {
        if (gps->units[k] == "m") {
          throw InputError(gps->path, 1,
                           "expected GPS latitude and longitude (gnss-ins-sim ref_frame = 0), "
                           "got positions in metres (ref_frame = 1, a virtual inertial frame): "
                           "rerun the simulation with ref_frame=0");
        }
        ang[k] = UnitScale(*gps, k, {"rad"}, {{"deg", deg}});
      }
      UnitScale(*gps, 2, {"m"}, {});
      size_t invisible = 0;
      for (size_t r = 0; r < gps->rows(); ++r) {
        const double t = gps_time->at(r, 0) + o.time_offset_s;
        if (t < o.start_s || t > o.end_s) continue;
        if (visibility && visibility->at(r, 0) < 0.5) {
          ++invisible;
          continue;
        }
        const double lat = gps->at(r, 0) * ang[0], lon = gps->at(r, 1) * ang[1];
        if (!(std::fabs(lat) <= math::kPi / 2)) {
          throw InputError(
              gps->path, gps->lines[r],
              fmt::format("expected a latitude in [-90, 90] deg, got {}", gps->at(r, 0)));
        }
        ins::GnssSample g;
        g.t_s = t;
        g.llh = Vec3(lat, math::WrapPi(lon), gps->at(r, 2));
        g.std_ned_m = o.gnss_std_ned_m;
        if (!out.gnss.empty() && !(t > out.gnss.back().t_s)) {
          throw InputError(gps_time->path, gps_time->lines[r],
                           fmt::format("expected increasing GPS times, got {} after {}",
                                       gps_time->at(r, 0), out.gnss.back().t_s - o.time_offset_s));
        }
        out.gnss.push_back(g);
      }
      if (invisible > 0) {
        out.warnings.push_back(fmt::format("{}: {} GPS fixes marked invisible were dropped",
                                           visibility->path, invisible));
      }
    } else if (gps_time || gps) {
      out.warnings.push_back(fmt::format(
          "{}: only one of gps_time.csv and gps-{}.csv is there: no GNSS read", folder, run));
    }
  }

  // Truth.
  if (o.read_truth) {
    const std::optional<SimCsv> pos =
        ReadSimCsv(file("ref_pos.csv"), 3, false, "the true position");
    const std::optional<SimCsv> vel =
        ReadSimCsv(file("ref_vel.csv"), 3, false, "the true velocity");
    const std::optional<SimCsv> att =
        ReadSimCsv(file("ref_att_euler.csv"), 3, false, "the true Euler angles");
    if (pos && vel && att) {
      const SimCsv time = *ReadSimCsv(file("time.csv"), 1, true, "the IMU sample times");
      CheckRows(time, *pos);
      CheckRows(time, *vel);
      CheckRows(time, *att);
      if (pos->units[0] == "m") {
        throw InputError(pos->path, 1,
                         "expected true latitude and longitude (gnss-ins-sim ref_frame = 0), got "
                         "positions in metres (ref_frame = 1): rerun with ref_frame=0");
      }
      const double lat_s = UnitScale(*pos, 0, {"rad"}, {{"deg", deg}});
      const double lon_s = UnitScale(*pos, 1, {"rad"}, {{"deg", deg}});
      double att_s[3];
      for (size_t k = 0; k < 3; ++k) att_s[k] = UnitScale(*att, k, {"rad"}, {{"deg", deg}});
      for (size_t r = 0; r < time.rows(); ++r) {
        const double t = time.at(r, 0) + o.time_offset_s;
        if (t < o.start_s || t > o.end_s) continue;
        ins::NavState s;
        s.t_s = t;
        s.llh = Vec3(pos->at(r, 0) * lat_s, math::WrapPi(pos->at(r, 1) * lon_s), pos->at(r, 2));
        s.v_n = Vec3(vel->at(r, 0), vel->at(r, 1), vel->at(r, 2));
        // Columns yaw, pitch, roll.
        const Vec3 rpy(att->at(r, 2) * att_s[2], att->at(r, 1) * att_s[1],
                       att->at(r, 0) * att_s[0]);
        s.q_nb = math::QuatFromEuler(rpy);
        out.truth.push_back(s);
      }
    } else if (pos || vel || att) {
      out.warnings.push_back(fmt::format(
          "{}: the truth needs ref_pos.csv, ref_vel.csv and ref_att_euler.csv; {} missing: no "
          "truth read",
          folder,
          !pos   ? "ref_pos.csv"
          : !vel ? "ref_vel.csv"
                 : "ref_att_euler.csv"));
    }
  }
  return out;
}

}  // namespace memsgins::io

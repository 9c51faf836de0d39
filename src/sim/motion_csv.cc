#include "memsgins/sim/motion_csv.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "memsgins/error.h"

namespace memsgins::sim {
namespace {

using math::kDegToRad;

struct Line {
  long number = 0;
  std::string text;
};

std::string Trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t p = s.find(',', start);
    out.push_back(Trim(std::string_view(s).substr(start, p == std::string::npos ? p : p - start)));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  // A trailing comma (spreadsheet export) leaves an empty last field.
  while (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

std::vector<double> ParseNumbers(const Line& line, const std::string& path, size_t min_count,
                                 size_t max_count) {
  const std::vector<std::string> fields = SplitCommas(line.text);
  if (fields.size() < min_count || fields.size() > max_count) {
    throw InputError(path, line.number,
                     "expected " + std::to_string(min_count) +
                         (min_count == max_count ? "" : "-" + std::to_string(max_count)) +
                         " comma-separated numbers: got " + std::to_string(fields.size()) +
                         " fields in '" + line.text + "'");
  }
  std::vector<double> v;
  for (const std::string& f : fields) {
    errno = 0;
    char* end = nullptr;
    const double x = std::strtod(f.c_str(), &end);
    if (f.empty() || end != f.c_str() + f.size() || errno == ERANGE || !std::isfinite(x)) {
      throw InputError(path, line.number, "expected a finite number: got '" + f + "'");
    }
    v.push_back(x);
  }
  return v;
}

}  // namespace

MotionProfile ParseGnssInsSimMotion(std::string_view text, const std::string& path,
                                    const MotionCsvOptions& options) {
  std::vector<Line> lines;
  {
    long number = 0;
    size_t start = 0;
    while (start <= text.size()) {
      size_t p = text.find('\n', start);
      if (p == std::string_view::npos) p = text.size();
      ++number;
      std::string s = Trim(text.substr(start, p - start));
      if (!s.empty()) lines.push_back(Line{number, s});
      start = p + 1;
    }
  }
  if (lines.size() < 3) {
    throw InputError(path, lines.empty() ? 0 : lines.back().number,
                     "expected a gnss-ins-sim motion file: an 'ini lat (deg),...' header, the "
                     "initial values, a 'command type,...' header and commands");
  }
  if (Lower(lines[0].text).find("lat") == std::string::npos) {
    throw InputError(path, lines[0].number,
                     "expected the header 'ini lat (deg),ini lon (deg),ini alt (m),...': got '" +
                         lines[0].text + "'");
  }
  const std::vector<double> ini = ParseNumbers(lines[1], path, 9, 9);
  if (std::abs(ini[0]) > 90.0) {
    throw InputError(path, lines[1].number, "expected a latitude in [-90, 90] deg");
  }
  if (std::abs(ini[7]) >= 89.0) {
    throw InputError(path, lines[1].number, "expected |pitch| < 89 deg (Euler singularity)");
  }
  if (Lower(lines[2].text).find("command") == std::string::npos) {
    throw InputError(path, lines[2].number,
                     "expected the header 'command type,yaw (deg),pitch (deg),...': got '" +
                         lines[2].text + "'");
  }
  const Vec3 llh0(ini[0] * kDegToRad, ini[1] * kDegToRad, ini[2]);
  const Vec3 rpy0(ini[8] * kDegToRad, ini[7] * kDegToRad, ini[6] * kDegToRad);
  const Vec3 v_b0(ini[3], ini[4], ini[5]);
  MotionBuilder builder(llh0, rpy0, v_b0);
  const MobilityLimits& lim = options.mobility;
  if (lines.size() == 3) {
    throw InputError(path, lines[2].number, "expected at least one command after the header");
  }

  for (size_t i = 3; i < lines.size(); ++i) {
    const Line& line = lines[i];
    const std::vector<double> c = ParseNumbers(line, path, 8, 9);
    const double type_d = c[0];
    // Range first: casting a double outside int's range is undefined (found by
    // fuzz/motion_csv_fuzz with "3E+45").
    if (!(type_d >= 1.0 && type_d <= 5.0) || type_d != std::floor(type_d)) {
      throw InputError(path, line.number,
                       "expected a command type 1-5: got '" + SplitCommas(line.text)[0] + "'");
    }
    const int type = static_cast<int>(type_d);
    const double duration = c[7];
    if (!(duration > 0.0)) {
      throw InputError(path, line.number, "expected a command duration > 0 s");
    }
    bool visible = true;
    if (c.size() == 9) {
      if (c[8] != 0.0 && c[8] != 1.0) {
        throw InputError(path, line.number, "expected a GPS visibility of 0 or 1");
      }
      visible = c[8] == 1.0;
    }
    // Columns in channel order (roll, pitch, yaw, vx, vy, vz); angles in rad.
    const std::array<double, kNumChannels> col = {
        c[3] * kDegToRad, c[2] * kDegToRad, c[1] * kDegToRad, c[4], c[5], c[6]};
    std::array<double, kNumChannels> delta{};
    std::array<double, kNumChannels> ramp{};
    try {
      if (type == 1) {
        for (int k = 0; k < kNumChannels; ++k) {
          delta[k] = col[k] * duration;
          ramp[k] = std::min(options.transition_s, 0.5 * duration);
        }
        builder.Command(duration, delta, ramp, visible);
      } else {
        const bool absolute_att = type == 2 || type == 4;
        const bool absolute_vel = type == 2 || type == 5;
        for (int k = 0; k < 3; ++k) {
          delta[k] = absolute_att ? col[k] - builder.Current(static_cast<Channel>(k)) : col[k];
          if (absolute_att) delta[k] = math::WrapPi(delta[k]);
          delta[kVelX + k] = absolute_vel
                                 ? col[kVelX + k] - builder.Current(static_cast<Channel>(kVelX + k))
                                 : col[kVelX + k];
        }
        double t_move = 0.0;
        std::array<MoveTiming, kNumChannels> timing{};
        for (int k = 0; k < kNumChannels; ++k) {
          timing[k] = k < 3 ? FastestMove(delta[k], lim.max_rate_rad_per_s,
                                          lim.max_angular_accel_rad_per_s2)
                            : FastestMove(delta[k], lim.max_accel_mps2, lim.max_jerk_mps3);
          t_move = std::max(t_move, timing[k].duration_s);
        }
        t_move = std::min(t_move, duration);
        if (t_move > 0.0) {
          for (int k = 0; k < kNumChannels; ++k) {
            ramp[k] =
                timing[k].ramp_s > 0.0 ? std::min(timing[k].ramp_s, 0.5 * t_move) : 0.5 * t_move;
          }
          builder.Command(t_move, delta, ramp, visible);
        }
      }
    } catch (const Error& e) {
      throw InputError(path, line.number, e.what());
    }
    const double pitch = builder.Current(kPitch);
    if (std::abs(pitch) >= 89.0 * kDegToRad) {
      throw InputError(path, line.number,
                       "the command takes |pitch| to 89 deg or more (Euler singularity)");
    }
  }
  return builder.Build();
}

MotionProfile LoadGnssInsSimMotion(const std::string& path, const MotionCsvOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the motion definition file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseGnssInsSimMotion(ss.str(), path, options);
}

}  // namespace memsgins::sim

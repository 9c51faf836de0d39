// Shared by the tests/cli/*_test.cc files: a temporary folder holding a small valid data set
// (a 60 s static i2Nav IMU file at 100 Hz, a 1 Hz GNSS file of the same point and a memsgins
// configuration), a way to run the real `memsgins` binary on it, and the assertion that a
// run failed the way the CLI promises: exit code 2 and "memsgins CMD: error: FILE:LINE: what".
//
// The IMU data are the exact increments of a vehicle at rest with roll = pitch = yaw = 0, so
// body = NED: dtheta = omega_ie^n dt, dv = -g^n dt (specific force of a body at rest), with
// the Earth rate and normal gravity of earth/. Every file is a vector of lines so a test can
// break one line and knows its 1-based number.
#pragma once

#include <gtest/gtest.h>
#include <fmt/format.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "memsgins/earth/earth.h"
#include "memsgins/math/so3.h"

namespace memsgins::cli_test {

namespace fs = std::filesystem;

// The static data set.
constexpr double kT0Sow = 100000.0;   // GPS seconds of week of the first IMU record
constexpr double kImuRateHz = 100.0;
constexpr int kImuRecords = 6000;     // 60 s
constexpr int kGnssFixes = 59;        // 1 Hz, kT0Sow + 1 ... kT0Sow + 59
constexpr double kLatDeg = 30.5;
constexpr double kLonDeg = 114.5;
constexpr double kHeightM = 20.0;
constexpr int kHeaderLines = 1;       // one '#' comment line on top of each data file

// 1-based line number of IMU record k (0-based) and of GNSS fix j (0-based).
inline long ImuLine(int k) { return k + 1 + kHeaderLines; }
inline long GnssLine(int j) { return j + 1 + kHeaderLines; }
inline double ImuSow(int k) { return kT0Sow + k / kImuRateHz; }

inline std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << "cannot write " << p;
}

inline void WriteLines(const fs::path& p, const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) {
    text += l;
    text += '\n';
  }
  WriteText(p, text);
}

// Data lines of a text file (not blank, not starting with '#').
// Files in dir whose name contains ".tmp." (an AtomicFileWriter's temporaries).
inline std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> t;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return t;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) t.push_back(name);
  }
  return t;
}

inline std::vector<std::string> DataLines(const fs::path& p) {
  std::vector<std::string> out;
  std::istringstream in(ReadText(p));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') out.push_back(line);
  }
  return out;
}

inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

struct RunResult {
  int exit_code = -1;  // the process's exit status; 128 + n when killed by signal n
  std::string out;
  std::string err;
};

inline std::ostream& operator<<(std::ostream& os, const RunResult& r) {
  return os << "exit code " << r.exit_code << "\n--- stderr ---\n"
            << r.err << "--- stdout ---\n"
            << r.out;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "memsgins_cli_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    imu_ = MakeImuLines();
    gnss_ = MakeGnssLines();
    config_ = MakeConfigLines();
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }

  static std::string ImuRecord(double sow, const math::Vec3& dtheta, const math::Vec3& dv) {
    return fmt::format("{:.2f} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e}", sow, dtheta.x(),
                       dtheta.y(), dtheta.z(), dv.x(), dv.y(), dv.z());
  }
  static math::Vec3 OmegaIeN() { return earth::EarthRateNed(kLatDeg * math::kDegToRad); }
  static math::Vec3 SpecificForceN() {
    return -earth::GravityNed(kLatDeg * math::kDegToRad, kHeightM);
  }
  static std::string ImuRecordAt(double sow, double dt_s) {
    return ImuRecord(sow, OmegaIeN() * dt_s, SpecificForceN() * dt_s);
  }

  static std::vector<std::string> MakeImuLines() {
    std::vector<std::string> l = {"# sow dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z"};
    for (int k = 0; k < kImuRecords; ++k) l.push_back(ImuRecordAt(ImuSow(k), 1.0 / kImuRateHz));
    return l;
  }
  static std::string GnssRecord(double sow, double lat_deg, double lon_deg, double h_m,
                                const std::string& std_n = "0.5",
                                const std::string& std_e = "0.5",
                                const std::string& std_d = "1.0") {
    return fmt::format("{:.3f} {:.9f} {:.9f} {:.4f} {} {} {}", sow, lat_deg, lon_deg, h_m, std_n,
                       std_e, std_d);
  }
  static std::vector<std::string> MakeGnssLines() {
    std::vector<std::string> l = {"# sow lat lon h std_n std_e std_d"};
    for (int j = 0; j < kGnssFixes; ++j) {
      l.push_back(GnssRecord(kT0Sow + 1.0 + j, kLatDeg, kLonDeg, kHeightM));
    }
    return l;
  }
  static std::vector<std::string> MakeConfigLines() {
    return {
        "memsgins: 1",                                    // 1
        "input:",                                         // 2
        "  imu_path: imu.txt",                            // 3
        "  imu_rate_hz: 100",                             // 4
        "  gnss_path: gnss.txt",                          // 5
        "output:",                                        // 6
        "  dir: out",                                     // 7
        "initial_state:",                                 // 8
        fmt::format("  latitude_deg: {}", kLatDeg),       // 9
        fmt::format("  longitude_deg: {}", kLonDeg),      // 10
        fmt::format("  height_m: {}", kHeightM),          // 11
        "  velocity_ned_mps: [0, 0, 0]",                  // 12
        "  attitude_rpy_deg: [0, 0, 0]",                  // 13
        "initial_std:",                                   // 14
        "  position_ned_m: [1, 1, 1]",                    // 15
        "  velocity_ned_mps: [0.1, 0.1, 0.1]",            // 16
        "  attitude_ned_deg: [0.5, 0.5, 1.0]",            // 17
        "imu_noise:",                                     // 18
        "  arw_deg_per_sqrt_h: 0.2",                      // 19
        "  vrw_mps_per_sqrt_h: 0.1",                      // 20
        "  gyro_bias_std_deg_per_h: 10",                  // 21
        "  accel_bias_std_mgal: 100",                     // 22
        "  corr_time_h: 1",                               // 23
        "filter:",                                        // 24
        "  mode: gnss_compensated",                       // 25
        "  rts: false",                                   // 26
        "smoother:",                                      // 27
        "  enabled: false",                               // 28
    };
  }

  // 1-based number of the first config line starting with prefix (fails the test if none).
  long ConfigLine(const std::string& prefix) const {
    for (size_t i = 0; i < config_.size(); ++i) {
      if (config_[i].rfind(prefix, 0) == 0) return static_cast<long>(i + 1);
    }
    ADD_FAILURE() << "no config line starts with '" << prefix << "'";
    return 0;
  }
  std::string& ConfigAt(long line) { return config_.at(static_cast<size_t>(line - 1)); }
  std::string& ImuAt(long line) { return imu_.at(static_cast<size_t>(line - 1)); }
  std::string& GnssAt(long line) { return gnss_.at(static_cast<size_t>(line - 1)); }

  fs::path ImuPath() const { return dir_ / "imu.txt"; }
  fs::path GnssPath() const { return dir_ / "gnss.txt"; }
  fs::path ConfigPath() const { return dir_ / "config.yaml"; }
  fs::path OutDir() const { return dir_ / "out"; }

  void WriteAll() {
    WriteLines(ImuPath(), imu_);
    WriteLines(GnssPath(), gnss_);
    WriteLines(ConfigPath(), config_);
  }

  // Runs `memsgins ARGS...` in the temporary folder, stdout and stderr to files there.
  RunResult Run(const std::vector<std::string>& args) const {
    const fs::path out_file = dir_ / "run.stdout";
    const fs::path err_file = dir_ / "run.stderr";
    std::string cmd = "cd " + ShellQuote(dir_.string()) + " && timeout 120 " +
                      ShellQuote(MEMSGINS_BINARY);
    for (const std::string& a : args) cmd += " " + ShellQuote(a);
    cmd += " >" + ShellQuote(out_file.string()) + " 2>" + ShellQuote(err_file.string());
    const int status = std::system(cmd.c_str());
    RunResult r;
    if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (status != -1 && WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
    r.out = ReadText(out_file);
    r.err = ReadText(err_file);
    std::error_code ec;
    fs::remove(out_file, ec);
    fs::remove(err_file, ec);
    return r;
  }
  // Writes the three files and runs `memsgins filter config.yaml`.
  RunResult WriteAndFilter() {
    WriteAll();
    return Run({"filter", ConfigPath().string()});
  }

  // Exit code 2 and "memsgins CMD: error: .../FILE:LINE: " (line <= 0: ".../FILE: ") followed,
  // anywhere in stderr, by every piece of `what`.
  static void ExpectInputError(const RunResult& r, const std::string& cmd, const std::string& file,
                               long line, std::initializer_list<std::string> what) {
    EXPECT_EQ(r.exit_code, 2) << r;
    const std::string head = "memsgins " + cmd + ": error: ";
    const size_t at = r.err.find(head);
    ASSERT_NE(at, std::string::npos) << "no '" << head << "' in\n" << r;
    const std::string where = line > 0 ? fmt::format("{}:{}: ", file, line) : file + ": ";
    const size_t w = r.err.find(where, at);
    EXPECT_NE(w, std::string::npos) << "the message does not name '" << where << "':\n" << r;
    // The place is the file's own name: preceded by the start of the message or a '/'.
    if (w != std::string::npos) {
      const size_t before = w == 0 ? 0 : w - 1;
      EXPECT_TRUE(w == at + head.size() || r.err[before] == '/')
          << "'" << where << "' is not a file name in\n" << r;
    }
    for (const std::string& piece : what) {
      EXPECT_NE(r.err.find(piece, at), std::string::npos)
          << "the message does not say '" << piece << "':\n" << r;
    }
  }

  fs::path dir_;
  std::vector<std::string> imu_;
  std::vector<std::string> gnss_;
  std::vector<std::string> config_;
};

}  // namespace memsgins::cli_test

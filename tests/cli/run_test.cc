// What a run tells its user beyond bad input: GNSS outliers caught by the gate and listed in
// the summary, a smoother that does not converge (what to try, and the KF/RTS results written
// all the same), and progress output that stays quiet when stderr is not a terminal or with
// --quiet. Terminal runs use a pseudo-terminal (openpty), so stdout and stderr are a tty as
// for a user at a shell.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include <sstream>

#include "cli/cli_fixture.h"

namespace memsgins::cli_test {
namespace {

// Whether this machine gives pseudo-terminals (a container without /dev/pts may not).
bool PseudoTerminalsAvailable() {
  int master = -1, slave = -1;
  if (openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) return false;
  close(master);
  close(slave);
  return true;
}

#define SKIP_WITHOUT_PSEUDO_TERMINALS() \
  if (!PseudoTerminalsAvailable()) GTEST_SKIP() << "openpty failed: no pseudo-terminals here"

// Runs `memsgins ARGS...` in dir with stdin, stdout and stderr on a pseudo-terminal; returns
// the exit code and everything the terminal showed (in out; err stays empty).
RunResult RunOnATerminal(const fs::path& dir, const std::vector<std::string>& args) {
  RunResult r;
  int master = -1, slave = -1;
  if (openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) {
    ADD_FAILURE() << "openpty failed";
    return r;
  }
  std::vector<std::string> argv_s = {MEMSGINS_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    setsid();
    dup2(slave, 0);
    dup2(slave, 1);
    dup2(slave, 2);
    close(master);
    close(slave);
    if (chdir(dir.c_str()) != 0) _exit(126);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(slave);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  char buf[4096];
  for (;;) {
    pollfd p{master, POLLIN, 0};
    const int left = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                          deadline - std::chrono::steady_clock::now())
                                          .count());
    if (left <= 0) {
      ADD_FAILURE() << "memsgins on a terminal did not finish in 120 s";
      kill(pid, SIGKILL);
      break;
    }
    if (poll(&p, 1, left) <= 0) continue;
    const ssize_t n = read(master, buf, sizeof buf);
    if (n <= 0) break;  // EIO once the child's side is closed
    r.out.append(buf, static_cast<size_t>(n));
  }
  close(master);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
  return r;
}

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadText(p)); }

// A .nav truth of the static data set at the IMU epochs (body = NED, at rest).
std::vector<std::string> StaticTruthLines() {
  std::vector<std::string> l = {"# week sow lat lon h v_n v_e v_d roll pitch yaw"};
  for (int k = 0; k < kImuRecords; ++k) {
    l.push_back(fmt::format("0 {:.2f} {:.9f} {:.9f} {:.4f} 0 0 0 0 0 0", ImuSow(k), kLatDeg,
                            kLonDeg, kHeightM));
  }
  return l;
}

// One fix 30 m north of the others (std 0.5 m: 60 sigma) is rejected by the KF's chi-square
// gate; the run says so, and summary.json lists its epoch. The others are all used.
TEST_F(CliTest, GnssOutlierIsRejectedByTheGateAndListedInTheSummary) {
  const int bad = 30;
  const double north_deg = 30.0 / 111000.0;
  GnssAt(GnssLine(bad)) = GnssRecord(kT0Sow + 1.0 + bad, kLatDeg + north_deg, kLonDeg, kHeightM);
  WriteLines(dir_ / "truth.nav", StaticTruthLines());
  config_.insert(config_.begin() + ConfigLine("  gnss_path:"), "  truth_nav_path: truth.nav");
  const RunResult r = WriteAndFilter();
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.out.find(fmt::format("GNSS: {} used, 1 rejected by the gate", kGnssFixes - 1)),
            std::string::npos)
      << r;
  const nlohmann::json s = ReadJson(OutDir() / "summary.json");
  const nlohmann::json& g = s["estimators"]["kf"]["gnss"];
  EXPECT_EQ(g["used"].get<int>(), kGnssFixes - 1) << g;
  ASSERT_EQ(g["rejected"].get<int>(), 1) << g;
  ASSERT_EQ(g["rejected_epochs"].size(), 1u) << g;
  EXPECT_NEAR(g["rejected_epochs"][0]["t_s"].get<double>(), kT0Sow + 1.0 + bad, 1e-6) << g;
  // (30 m / 0.5 m)^2 = 3600 in the north component alone, less the filter's own std.
  EXPECT_GT(g["rejected_epochs"][0]["nis"].get<double>(), 1000.0) << g;
}

// The same outlier without a gate would pull the trajectory: with the gate, the KF's
// position at the outlier's epoch stays within a metre of the true point.
TEST_F(CliTest, GnssOutlierDoesNotPullTheFilteredPosition) {
  const int bad = 30;
  GnssAt(GnssLine(bad)) =
      GnssRecord(kT0Sow + 1.0 + bad, kLatDeg + 30.0 / 111000.0, kLonDeg, kHeightM);
  const RunResult r = WriteAndFilter();
  ASSERT_EQ(r.exit_code, 0) << r;
  const std::vector<std::string> nav = DataLines(OutDir() / "kf.nav");
  ASSERT_EQ(nav.size(), static_cast<size_t>(kImuRecords));
  // The IMU record at the outlier's epoch: k = (bad + 1) s * 100 Hz.
  std::istringstream line(nav[static_cast<size_t>((bad + 1) * 100)]);
  double week, sow, lat;
  line >> week >> sow >> lat;
  ASSERT_NEAR(sow, kT0Sow + 1.0 + bad, 1e-6);
  EXPECT_LT(std::abs(lat - kLatDeg) * 111000.0, 1.0);
}

// A smoother stopped after one iteration: a warning names the cause and what to try, the run
// succeeds, and the KF, RTS and (unconverged) smoother results are all written in full.
TEST_F(CliTest, SmootherThatDoesNotConvergeSaysWhatToTryAndTheKfRtsResultsAreWritten) {
  // A heading 3 deg off and a KF initial guess leave the smoother work to do.
  ConfigAt(ConfigLine("  attitude_rpy_deg:")) = "  attitude_rpy_deg: [0, 0, 3]";
  ConfigAt(ConfigLine("  attitude_ned_deg:")) = "  attitude_ned_deg: [0.5, 0.5, 5.0]";
  ConfigAt(ConfigLine("  enabled: false")) = "  enabled: true";
  config_.push_back("  max_iterations: 1");
  config_.push_back("  init_from: kf");
  WriteAll();
  const RunResult r = Run({"compare", ConfigPath().string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.err.find("warning: the smoother did not converge in 1 iterations"), std::string::npos)
      << r;
  EXPECT_NE(r.err.find("try smoother.max_iterations higher"), std::string::npos) << r;
  for (const char* name : {"kf.nav", "rts.nav", "fg.nav"}) {
    EXPECT_EQ(DataLines(OutDir() / name).size(), static_cast<size_t>(kImuRecords)) << name;
  }
  const nlohmann::json c = ReadJson(OutDir() / "comparison.json");
  EXPECT_FALSE(c["estimators"]["fg"]["solver"]["converged"].get<bool>()) << c["estimators"]["fg"];
  EXPECT_EQ(c["estimators"]["fg"]["solver"]["iterations"].get<int>(), 1);
}

// `smooth` streams an i2Nav IMU file (read to check it, then by the KF, the preintegration
// and the output) where `compare` holds it: the same smoothed trajectory, every IMU epoch in
// fg.nav, and the other formats (here CSV) written from the same epochs.
TEST_F(CliTest, SmoothStreamsTheImuAndAgreesWithCompare) {
  ConfigAt(ConfigLine("  enabled: false")) = "  enabled: true";
  config_.insert(config_.begin() + ConfigLine("  dir: out"), "  formats: [nav, csv]");
  WriteAll();
  const RunResult s = Run({"smooth", ConfigPath().string(), "--out", (dir_ / "s").string()});
  ASSERT_EQ(s.exit_code, 0) << s;
  EXPECT_NE(s.out.find("(read as a stream)"), std::string::npos) << s;
  const RunResult c = Run({"compare", ConfigPath().string(), "--out", (dir_ / "c").string()});
  ASSERT_EQ(c.exit_code, 0) << c;
  const std::vector<std::string> a = DataLines(dir_ / "s" / "fg.nav");
  const std::vector<std::string> b = DataLines(dir_ / "c" / "fg.nav");
  ASSERT_EQ(a.size(), static_cast<size_t>(kImuRecords));
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(DataLines(dir_ / "s" / "fg.csv").size(), DataLines(dir_ / "c" / "fg.csv").size());
  double max_dpos_deg = 0.0, max_dh_m = 0.0, max_datt_deg = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    std::istringstream x(a[k]), y(b[k]);
    std::vector<double> u(11), v(11);
    for (int i = 0; i < 11; ++i) x >> u[i], y >> v[i];
    ASSERT_EQ(u[1], v[1]) << k;  // the same epochs
    max_dpos_deg = std::max({max_dpos_deg, std::abs(u[2] - v[2]), std::abs(u[3] - v[3])});
    max_dh_m = std::max(max_dh_m, std::abs(u[4] - v[4]));
    for (int i = 8; i < 11; ++i) max_datt_deg = std::max(max_datt_deg, std::abs(u[i] - v[i]));
  }
  EXPECT_LT(max_dpos_deg, 1e-8);  // 1 mm
  EXPECT_LT(max_dh_m, 1e-3);
  EXPECT_LT(max_datt_deg, 1e-4);
  EXPECT_TRUE(Temporaries(dir_ / "s").empty());
}

// Not on a terminal: no progress line (no carriage return, no "NN %") on stderr, and the
// summary on stdout.
TEST_F(CliTest, NoProgressOutputWhenStderrIsNotATerminal) {
  ConfigAt(ConfigLine("  enabled: false")) = "  enabled: true";
  WriteAll();
  const RunResult r = Run({"compare", ConfigPath().string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r;
  EXPECT_EQ(r.err.find(" %"), std::string::npos) << r;
  EXPECT_NE(r.out.find("memsgins compare: "), std::string::npos) << r;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << r;
}

// --quiet on a terminal: nothing at all for a clean run (no summary, no progress), and the
// results are written.
TEST_F(CliTest, QuietRunOnATerminalPrintsNothing) {
  SKIP_WITHOUT_PSEUDO_TERMINALS();
  ConfigAt(ConfigLine("  enabled: false")) = "  enabled: true";
  WriteAll();
  const RunResult r = RunOnATerminal(dir_, {"--quiet", "compare", ConfigPath().string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(r.out, "") << r;
  EXPECT_EQ(DataLines(OutDir() / "fg.nav").size(), static_cast<size_t>(kImuRecords));
}

// --quiet keeps errors: a bad input on a terminal still prints its message and exits 2.
TEST_F(CliTest, QuietRunOnATerminalStillReportsErrors) {
  SKIP_WITHOUT_PSEUDO_TERMINALS();
  GnssAt(GnssLine(3)) = GnssRecord(kT0Sow + 4.0, kLatDeg, kLonDeg, kHeightM, "0");
  WriteAll();
  const RunResult r = RunOnATerminal(dir_, {"--quiet", "filter", ConfigPath().string()});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_NE(r.out.find("memsgins filter: error: "), std::string::npos) << r;
  EXPECT_NE(r.out.find(fmt::format("gnss.txt:{}: expected a position std > 0 m", GnssLine(3))),
            std::string::npos)
      << r;
}

// On a terminal without --quiet the summary is shown, and --verbose adds detail (the KF's
// state count and GNSS use, the smoother's nodes and cost).
TEST_F(CliTest, VerboseRunOnATerminalAddsDetail) {
  SKIP_WITHOUT_PSEUDO_TERMINALS();
  ConfigAt(ConfigLine("  enabled: false")) = "  enabled: true";
  WriteAll();
  const RunResult normal = RunOnATerminal(dir_, {"compare", ConfigPath().string()});
  ASSERT_EQ(normal.exit_code, 0) << normal;
  EXPECT_NE(normal.out.find("memsgins compare: "), std::string::npos) << normal;
  EXPECT_EQ(normal.out.find("kf: "), std::string::npos) << normal;
  const RunResult verbose = RunOnATerminal(dir_, {"--verbose", "compare", ConfigPath().string()});
  ASSERT_EQ(verbose.exit_code, 0) << verbose;
  EXPECT_NE(verbose.out.find("kf: "), std::string::npos) << verbose;
  EXPECT_NE(verbose.out.find("fg: "), std::string::npos) << verbose;
}

// Progress lines on a terminal ("stage  42 %" rewritten in place with '\r') for the long
// stages: reading, filtering, preintegration, solver iterations (issue 7, item 5).
// Disabled: pipeline::Log::Progress exists but no stage of the pipeline calls it yet.
TEST_F(CliTest, ProgressIsShownOnATerminal) {
  SKIP_WITHOUT_PSEUDO_TERMINALS();
  ConfigAt(ConfigLine("  enabled: false")) = "  enabled: true";
  WriteAll();
  const RunResult r = RunOnATerminal(dir_, {"compare", ConfigPath().string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.out.find('\r'), std::string::npos) << r;
  EXPECT_NE(r.out.find(" %"), std::string::npos) << r;
}

}  // namespace
}  // namespace memsgins::cli_test

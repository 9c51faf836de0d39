// The real recording end to end: `memsgins compare data/real/walk_0827.yaml` (rtklibexplorer's
// handheld walk: low-cost IMU in a CSV of its own, RTKLIB fixed and float epochs, no initial
// attitude), checked against what the data themselves say, since there is no truth: the
// RTKLIB fixes withheld by the configured 15 s outage, and the fixed and float epochs the
// estimators used. Skipped when ../shared/data/rtklibexplorer_walk_0827 is absent.
#include <algorithm>
#include <nlohmann/json.hpp>

#include <cstdio>

#include "cli/cli_fixture.h"
#include "memsgins/io/nav_file.h"
#include "memsgins/io/rtklib_pos.h"

namespace memsgins::cli_test {
namespace {

const std::string kSource = MEMSGINS_SOURCE_DIR;
const std::string kData = kSource + "/../shared/data/rtklibexplorer_walk_0827";
// The configured outage, GPS seconds of week 2381.
constexpr double kOutageStart = 408700.0, kOutageEnd = 408715.0;

// Horizontal distance [m] between a trajectory (interpolated linearly at t) and a fix.
double HorizontalError(const ins::Trajectory& x, const ins::GnssSample& g) {
  const auto it = std::lower_bound(x.begin(), x.end(), g.t_s,
                                   [](const ins::NavState& s, double t) { return s.t_s < t; });
  if (it == x.begin() || it == x.end()) return -1.0;
  const ins::NavState &b = *it, &a = *(it - 1);
  const double w = (g.t_s - a.t_s) / (b.t_s - a.t_s);
  const math::Vec3 llh = a.llh + w * (b.llh - a.llh);
  return earth::NedOffset(g.llh, llh).head<2>().norm();
}

struct Residuals {
  double outage_max = 0.0, outage_rms = 0.0;  // at the withheld fixes
  double fixed_rms = 0.0, float_rms = 0.0;    // at the fixes used, Q = 1 and Q = 2
  int outage_fixes = 0;
};

Residuals ResidualsOf(const ins::Trajectory& x, const ins::GnssSeries& fixes) {
  Residuals r;
  double s_out = 0.0, s_fixed = 0.0, s_float = 0.0;
  int n_fixed = 0, n_float = 0;
  for (const ins::GnssSample& g : fixes) {
    const double e = HorizontalError(x, g);
    if (e < 0.0) continue;
    if (g.t_s > kOutageStart && g.t_s < kOutageEnd) {
      r.outage_max = std::max(r.outage_max, e);
      s_out += e * e;
      ++r.outage_fixes;
    } else if (g.quality == 1) {
      s_fixed += e * e;
      ++n_fixed;
    } else {
      s_float += e * e;
      ++n_float;
    }
  }
  r.outage_rms = std::sqrt(s_out / std::max(r.outage_fixes, 1));
  r.fixed_rms = std::sqrt(s_fixed / std::max(n_fixed, 1));
  r.float_rms = std::sqrt(s_float / std::max(n_float, 1));
  return r;
}

class WalkTest : public CliTest {
 protected:
  void SetUp() override {
    std::error_code ec;
    if (!fs::is_regular_file(kData + "/imu_1730_sf.csv", ec) ||
        !fs::is_regular_file(kData + "/gnss_1730_sf.pos", ec)) {
      GTEST_SKIP() << "the recording is not in " << kData;
    }
    CliTest::SetUp();
  }
};

TEST_F(WalkTest, CompareAlignsBridgesTheOutageAndWeightsFloatEpochs) {
  const fs::path out = dir_ / "walk";
  const RunResult r =
      Run({"compare", kSource + "/data/real/walk_0827.yaml", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  // No initial attitude in the configuration: the alignment found one (levelling on the
  // still start, heading from the GNSS course).
  EXPECT_NE(r.out.find("alignment (static_level_gnss_heading): "), std::string::npos) << r;
  EXPECT_EQ(r.err.find("did not converge"), std::string::npos) << r;
  for (const char* f : {"kf.nav", "rts.nav", "fg.nav", "fg.csv", "fg.kml", "fg.sbet",
                        "trajectory.png", "differences.png", "report.md"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const nlohmann::json c = nlohmann::json::parse(ReadText(out / "comparison.json"));
  ASSERT_EQ(c["outages"].size(), 1u) << c["outages"];
  EXPECT_NEAR(c["outages"][0][0].get<double>(), kOutageStart, 0.3);
  EXPECT_NEAR(c["outages"][0][1].get<double>(), kOutageEnd, 0.3);
  EXPECT_TRUE(c["estimators"]["fg"]["solver"]["converged"].get<bool>());

  // Every RTKLIB epoch, withheld ones included, read as the configuration reads them.
  io::RtklibReadOptions o;
  o.quality = {1, 2};
  const ins::GnssSeries fixes = io::ReadRtklibPos(kData + "/gnss_1730_sf.pos", o).fixes;
  const Residuals kf = ResidualsOf(io::ReadNavFile((out / "kf.nav").string()), fixes);
  const Residuals rts = ResidualsOf(io::ReadNavFile((out / "rts.nav").string()), fixes);
  const Residuals fg = ResidualsOf(io::ReadNavFile((out / "fg.nav").string()), fixes);
  ASSERT_EQ(fg.outage_fixes, 60);  // 4 Hz inside (408700, 408715)
  std::printf("outage max: kf %.3f rts %.3f fg %.3f m; fg fixed / float RMS %.3f / %.3f m\n",
              kf.outage_max, rts.outage_max, fg.outage_max, fg.fixed_rms, fg.float_rms);
  // Bridged: the smoothers stay within decimetres of the withheld fixes (measured 0.23 m at
  // worst for both), the forward KF drifts by metres (1.85 m at the end of the outage).
  EXPECT_LT(fg.outage_max, 0.4);
  EXPECT_LT(rts.outage_max, 0.5);
  EXPECT_GT(kf.outage_max, 3.0 * fg.outage_max);
  // Fixed epochs (std floor 3 cm) are followed closely, float ones (floor 30 cm) loosely:
  // measured 3.2 and 9.9 cm RMS for the smoother. The 5 cm IMU-antenna offset, unknown and
  // left at 0, is part of both.
  EXPECT_LT(fg.fixed_rms, 0.08);
  EXPECT_GT(fg.float_rms, 1.5 * fg.fixed_rms);
  EXPECT_LT(fg.float_rms, 0.3);

  // The imposed outage is scored as a holdout window against the same withheld fixes (no lever
  // arm here): its maxima are the ones above.
  ASSERT_EQ(c["holdout_windows"].size(), 1u) << c;
  EXPECT_EQ(c["holdout_windows"][0]["source"], "gnss.outages");
  EXPECT_EQ(c["holdout_windows"][0]["fixes_withheld"].get<int>(), 60);
  for (const auto& [name, res] : {std::pair<const char*, const Residuals*>{"kf", &kf},
                                  {"rts", &rts},
                                  {"fg", &fg}}) {
    const nlohmann::json& h = c["estimators"][name]["holdout"];
    EXPECT_EQ(h["epochs"].get<int>(), 60) << name;
    EXPECT_NEAR(h["windows"][0]["max_horizontal_m"].get<double>(), res->outage_max, 2e-3) << name;
    ASSERT_TRUE(h["ratio_ned"].is_array()) << name;
    EXPECT_GT(h["ratio_ned"][0].get<double>(), 0.0) << name;
  }
}

}  // namespace
}  // namespace memsgins::cli_test

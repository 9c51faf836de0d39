// `--vehicle car | none` through the real binary on the fixture's 60 s static data set
// (cli_fixture.h), for every configuration kind: a KF-GINS file gets the still detection,
// the zero-velocity updates and their outputs (still_intervals.txt, summary.json without a
// truth); the smoother and compare on memsgins and OB_GINS files; --vehicle none switches a
// configured vehicle section off; an unknown preset and a bad vehicle key fail the CLI's way.
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.h"

namespace memsgins::cli_test {
namespace {

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadText(p)); }

class VehicleCliTest : public CliTest {
 protected:
  // A KF-GINS configuration on the fixture's files.
  void WriteKfGins() {
    WriteLines(dir_ / "kf-gins.yaml",
               {"imupath: imu.txt", "gnsspath: gnss.txt", "outputpath: out", "imudatalen: 7",
                "imudatarate: 100",
                fmt::format("initpos: [{}, {}, {}]", kLatDeg, kLonDeg, kHeightM),
                "initvel: [0, 0, 0]", "initatt: [0, 0, 0]", "initposstd: [1, 1, 1]",
                "initvelstd: [0.1, 0.1, 0.1]", "initattstd: [0.5, 0.5, 1.0]", "imunoise:",
                "  arw: [0.2, 0.2, 0.2]", "  vrw: [0.1, 0.1, 0.1]", "  gbstd: [10, 10, 10]",
                "  abstd: [100, 100, 100]", "  gsstd: [0, 0, 0]", "  asstd: [0, 0, 0]",
                "  corrtime: 1.0", "antlever: [0, 0, 0]"});
  }
  void WriteObGins() {
    WriteLines(dir_ / "ob-gins.yaml",
               {"imufile: imu.txt", "gnssfile: gnss.txt", "outputpath: out", "imudatalen: 7",
                "imudatarate: 100", "initvel: [0, 0, 0]", "initatt: [0, 0, 0]",
                "imumodel: {arw: 0.2, vrw: 0.1, gbstd: 10, abstd: 100, corrtime: 1.0}"});
  }
  std::vector<std::string> StillLines() const { return DataLines(OutDir() / "still_intervals.txt"); }
};

TEST_F(VehicleCliTest, KfGinsConfigGetsZuptFromTheFlag) {
  WriteAll();
  WriteKfGins();
  const RunResult r = Run({"filter", "kf-gins.yaml", "--vehicle", "car"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.out.find("still intervals: 1,"), std::string::npos) << r;
  // The whole static record is one still interval (less the first record's interval).
  const std::vector<std::string> lines = StillLines();
  ASSERT_EQ(lines.size(), 1u);
  double t0, t1, len;
  ASSERT_EQ(std::sscanf(lines[0].c_str(), "%lf %lf %lf", &t0, &t1, &len), 3);
  EXPECT_NEAR(t0, kT0Sow - 0.01, 0.02);
  EXPECT_NEAR(t1, ImuSow(kImuRecords - 1), 1e-6);
  EXPECT_NEAR(len, t1 - t0, 1e-3);
  EXPECT_NE(ReadText(OutDir() / "still_intervals.txt").find("# t_start_s t_end_s duration_s"),
            std::string::npos);
  // No truth, but the vehicle outputs make a summary.
  const nlohmann::json s = ReadJson(OutDir() / "summary.json");
  EXPECT_EQ(s["config_kind"], "KF-GINS");
  EXPECT_EQ(s["vehicle"]["still_intervals"]["count"].get<int>(), 1);
  EXPECT_GT(s["vehicle"]["still_intervals"]["total_s"].get<double>(), 59.0);
  EXPECT_TRUE(s["vehicle"]["zupt"].get<bool>());
  EXPECT_TRUE(s["vehicle"]["nhc"].get<bool>());
  const nlohmann::json& kf = s["estimators"]["kf"]["vehicle"];
  EXPECT_GT(kf["zupt"]["used"].get<int>(), 500) << kf;
  EXPECT_EQ(kf["zupt"]["rejected"].get<int>(), 0) << kf;
  EXPECT_GT(kf["zero_rate"]["used"].get<int>(), 500) << kf;
  // NHC only outside the still interval: in its margins (0.3 s) at both ends.
  EXPECT_LE(kf["nhc"]["used"].get<int>(), 8) << kf;
  // Standing still, the KF's velocity is held at zero.
  const std::vector<std::string> nav = DataLines(OutDir() / "kf.nav");
  ASSERT_FALSE(nav.empty());
  double v[11];
  ASSERT_EQ(std::sscanf(nav.back().c_str(), "%lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &v[0],
                        &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10]),
            11);
  EXPECT_LT(std::hypot(v[5], v[6], v[7]), 0.01);
  // Without the flag the same file has no vehicle outputs.
  fs::remove_all(OutDir());
  const RunResult plain = Run({"filter", "kf-gins.yaml"});
  ASSERT_EQ(plain.exit_code, 0) << plain;
  EXPECT_FALSE(fs::exists(OutDir() / "still_intervals.txt"));
  EXPECT_FALSE(fs::exists(OutDir() / "summary.json"));
}

TEST_F(VehicleCliTest, SmoothAndCompareOnMemsginsAndObGinsConfigs) {
  WriteAll();
  const RunResult r = Run({"smooth", ConfigPath().string(), "--vehicle", "car"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(StillLines().size(), 1u);
  const nlohmann::json s = ReadJson(OutDir() / "summary.json");
  const nlohmann::json& fg = s["estimators"]["fg"]["vehicle"];
  EXPECT_GT(fg["zupt_factors"].get<int>(), 500) << fg;
  EXPECT_GT(fg["zero_rate_factors"].get<int>(), 50) << fg;
  fs::remove_all(OutDir());
  WriteObGins();
  const RunResult c = Run({"compare", "ob-gins.yaml", "--vehicle", "car"});
  ASSERT_EQ(c.exit_code, 0) << c;
  const nlohmann::json doc = ReadJson(OutDir() / "comparison.json");
  EXPECT_EQ(doc["config_kind"], "OB_GINS");
  EXPECT_EQ(doc["vehicle"]["still_intervals"]["count"].get<int>(), 1);
  for (const char* e : {"kf", "rts", "fg"}) {
    EXPECT_TRUE(doc["estimators"][e].contains("vehicle")) << e;
  }
  const std::string md = ReadText(OutDir() / "report.md");
  EXPECT_NE(md.find("Land-vehicle constraints: ZUPT, zero rate, NHC"), std::string::npos) << md;
  EXPECT_NE(md.find("1 still intervals"), std::string::npos) << md;
}

TEST_F(VehicleCliTest, NoneSwitchesAConfiguredSectionOff) {
  config_.insert(config_.end(), {"vehicle:", "  zupt: true", "  nhc: true"});
  WriteAll();
  const RunResult on = Run({"filter", ConfigPath().string()});
  ASSERT_EQ(on.exit_code, 0) << on;
  EXPECT_TRUE(fs::exists(OutDir() / "still_intervals.txt"));
  fs::remove_all(OutDir());
  const RunResult off = Run({"filter", ConfigPath().string(), "--vehicle", "none"});
  ASSERT_EQ(off.exit_code, 0) << off;
  EXPECT_FALSE(fs::exists(OutDir() / "still_intervals.txt"));
  EXPECT_EQ(off.out.find("still intervals"), std::string::npos) << off;
}

TEST_F(VehicleCliTest, BadPresetAndBadVehicleKeysFail) {
  WriteAll();
  const RunResult r = Run({"filter", ConfigPath().string(), "--vehicle", "truck"});
  EXPECT_NE(r.exit_code, 0) << r;
  EXPECT_NE((r.err + r.out).find("--vehicle"), std::string::npos) << r;
  config_.insert(config_.end(), {"vehicle:", "  zupt: true", "  zupt_std_mps: -1"});
  const long line = static_cast<long>(config_.size());
  WriteAll();
  ExpectInputError(Run({"filter", ConfigPath().string()}), "filter", "config.yaml", line,
                   {"key 'vehicle.zupt_std_mps': expected a number > 0"});
  config_.back() = "  zupt_sdt_mps: 0.1";
  WriteAll();
  ExpectInputError(Run({"compare", ConfigPath().string(), "--vehicle", "car"}), "compare",
                   "config.yaml", line,
                   {"unknown key 'zupt_sdt_mps'; did you mean 'zupt_std_mps'?"});
}

}  // namespace
}  // namespace memsgins::cli_test

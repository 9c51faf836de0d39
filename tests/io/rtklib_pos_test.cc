// RTKLIB .pos solutions: round trips through hand-written files in each position layout and
// time scale, quality selection and std floors, and one test per class of bad input.
#include "memsgins/io/rtklib_pos.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "io/io_test_util.h"
#include "memsgins/earth/earth.h"
#include "memsgins/io/gps_time.h"
#include "memsgins/math/so3.h"

namespace memsgins::io {
namespace {

using math::Mat3;
using math::Vec3;
using testing::ExpectError;
using testing::TempDir;
using testing::WriteText;

constexpr const char* kHeaderDeg =
    "%  GPST            latitude(deg) longitude(deg) height(m) Q  ns  sdn(m)  sde(m)  sdu(m)  "
    "sdne(m) sdeu(m) sdun(m) age(s) ratio vn(m/s) ve(m/s) vu(m/s) sdvn sdve sdvu sdvne sdveu "
    "sdvun\n";

struct Fix {
  int day = 28, hour = 17, minute = 30;
  double second = 0.0;
  double lat_deg = 0.0, lon_deg = 0.0, h_m = 0.0;
  int q = 1;
  Vec3 sd = Vec3(0.01, 0.01, 0.02);
};

std::string Date(const Fix& f) {
  return fmt::format("2025/08/{:02d} {:02d}:{:02d}:{:06.3f}", f.day, f.hour, f.minute, f.second);
}

std::string LineDeg(const Fix& f) {
  return fmt::format(
      "{} {:.11f} {:.11f} {:.4f} {} 12 {:.4f} {:.4f} {:.4f} 0.0 0.0 0.0 0.00 0.0 "
      "0.1 0.2 0.3 0.01 0.01 0.01 0 0 0\n",
      Date(f), f.lat_deg, f.lon_deg, f.h_m, f.q, f.sd.x(), f.sd.y(), f.sd.z());
}

std::vector<Fix> RandomFixes(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Fix> out;
  double sec = 0.0;
  for (int i = 0; i < n; ++i) {
    Fix f;
    f.minute = 30 + static_cast<int>(sec / 60.0);
    f.second = std::fmod(sec, 60.0);
    f.lat_deg = 89.0 * u(rng);
    f.lon_deg = 179.0 * u(rng);
    f.h_m = 1000.0 * u(rng);
    f.q = 1 + static_cast<int>(rng() % 6);
    f.sd = Vec3(0.01 + std::abs(u(rng)), 0.01 + std::abs(u(rng)), 0.02 + std::abs(u(rng)));
    out.push_back(f);
    sec += 0.25;
  }
  return out;
}

double Sow(const Fix& f) {
  return 4 * 86400.0 + f.hour * 3600.0 + f.minute * 60.0 + f.second;  // Thursday, week 2381
}

TEST(RtklibPosTest, DegreeLayoutRoundTripOverRandomFixes) {
  TempDir dir;
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(seed);
    const std::vector<Fix> fixes = RandomFixes(rng, 100);
    std::string text =
        "% program   : RTKPOST ver.demo5\n% (lat/lon/height=WGS84/ellipsoidal,"
        "Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n";
    text += kHeaderDeg;
    for (const Fix& f : fixes) text += LineDeg(f);
    const std::string path = dir.File("sol.pos");
    WriteText(path, text);
    const RtklibData d = ReadRtklibPos(path);
    ASSERT_EQ(d.fixes.size(), fixes.size());
    EXPECT_EQ(d.gps_week, 2381);
    EXPECT_TRUE(d.warnings.empty());
    for (size_t i = 0; i < fixes.size(); ++i) {
      const ins::GnssSample& g = d.fixes[i];
      ASSERT_NEAR(g.t_s, Sow(fixes[i]), 1e-9);
      ASSERT_NEAR(g.llh.x() * math::kRadToDeg, fixes[i].lat_deg, 1e-10);
      ASSERT_NEAR(g.llh.y() * math::kRadToDeg, fixes[i].lon_deg, 1e-10);
      ASSERT_NEAR(g.llh.z(), fixes[i].h_m, 1e-4);
      ASSERT_EQ(g.quality, fixes[i].q);
      ASSERT_LT((g.std_ned_m - fixes[i].sd).norm(), 1e-4);  // sdu is the down std
    }
  }
}

TEST(RtklibPosTest, TimeScalesAndTheWeekTowForm) {
  TempDir dir;
  Fix f;
  f.lat_deg = 40.0;
  f.lon_deg = -105.0;
  f.second = 39.749;
  const std::string path = dir.File("t.pos");
  std::string header = kHeaderDeg;
  // UTC: GPS = UTC + 18 s.
  header.replace(header.find("GPST"), 4, "UTC ");
  WriteText(path, header + LineDeg(f));
  EXPECT_NEAR(ReadRtklibPos(path).fixes[0].t_s, Sow(f) + 18.0, 1e-9);
  RtklibReadOptions o;
  o.leap_seconds = 17.0;
  EXPECT_NEAR(ReadRtklibPos(path, o).fixes[0].t_s, Sow(f) + 17.0, 1e-9);
  // JST = UTC + 9 h.
  header = kHeaderDeg;
  header.replace(header.find("GPST"), 4, "JST ");
  WriteText(path, header + LineDeg(f));
  EXPECT_NEAR(ReadRtklibPos(path).fixes[0].t_s, Sow(f) + 18.0 - 9 * 3600.0, 1e-9);
  // GPS week and time of week.
  std::string line = LineDeg(f);
  line.replace(0, Date(f).size(), fmt::format("2381 {:.3f}", Sow(f)));
  WriteText(path, kHeaderDeg + line);
  const RtklibData d = ReadRtklibPos(path);
  EXPECT_EQ(d.gps_week, 2381);
  EXPECT_NEAR(d.fixes[0].t_s, Sow(f), 1e-9);
}

TEST(RtklibPosTest, DmsLayout) {
  TempDir dir;
  const std::string path = dir.File("dms.pos");
  WriteText(path,
            "%  GPST          latitude(d'\")   longitude(d'\")  height(m)   Q  ns   sdn(m)   sde(m)"
            "   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
            "2025/08/28 17:30:39.749  40 05 48.08976 -105 08 49.79940  1601.4350   1  25   "
            "0.0099   0.0099   0.0100   0.0000   0.0000   0.0000   0.00    0.0\n"
            "2025/08/28 17:30:39.999  -0 30 00.00000    0 15 00.00000  10.0   2  25   0.5   0.5"
            "   1.0   0.0   0.0   0.0   0.00    0.0\n");
  const RtklibData d = ReadRtklibPos(path);
  ASSERT_EQ(d.fixes.size(), 2u);
  EXPECT_NEAR(d.fixes[0].llh.x() * math::kRadToDeg, 40.0 + 5.0 / 60 + 48.08976 / 3600, 1e-12);
  EXPECT_NEAR(d.fixes[0].llh.y() * math::kRadToDeg, -(105.0 + 8.0 / 60 + 49.7994 / 3600), 1e-12);
  EXPECT_NEAR(d.fixes[1].llh.x() * math::kRadToDeg, -0.5, 1e-12);  // the sign of "-0"
  EXPECT_NEAR(d.fixes[1].llh.y() * math::kRadToDeg, 0.25, 1e-12);
  EXPECT_EQ(d.fixes[1].quality, 2);
}

// ECEF solutions: the covariance from sdx sdy sdz and the signed square roots of the
// off-diagonal terms, rotated into NED, gives back the NED std it was made from.
TEST(RtklibPosTest, EcefLayoutRotatesTheCovarianceIntoNed) {
  TempDir dir;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::string text =
      "%  GPST                  x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   "
      "sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n";
  std::vector<Vec3> llh, sd_ned;
  for (int i = 0; i < 50; ++i) {
    const Vec3 p(1.5 * u(rng), 3.1 * u(rng), 500.0 * u(rng));
    const Vec3 s(0.01 + std::abs(u(rng)), 0.01 + std::abs(u(rng)), 0.02 + std::abs(u(rng)));
    llh.push_back(p);
    sd_ned.push_back(s);
    const Mat3 R_en = earth::RotationEcefFromNed(p.x(), p.y());
    const Mat3 c_e = R_en * Vec3(s.cwiseProduct(s)).asDiagonal() * R_en.transpose();
    auto ssqrt = [](double c) { return std::copysign(std::sqrt(std::abs(c)), c); };
    const Vec3 r = earth::EcefFromGeodetic(p);
    Fix f;
    f.second = 0.25 * i;
    text += fmt::format(
        "{} {:.5f} {:.5f} {:.5f} 1 10 {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} "
        "0.0 0.0\n",
        Date(f), r.x(), r.y(), r.z(), std::sqrt(c_e(0, 0)), std::sqrt(c_e(1, 1)),
        std::sqrt(c_e(2, 2)), ssqrt(c_e(0, 1)), ssqrt(c_e(1, 2)), ssqrt(c_e(2, 0)));
  }
  const std::string path = dir.File("xyz.pos");
  WriteText(path, text);
  const RtklibData d = ReadRtklibPos(path);
  ASSERT_EQ(d.fixes.size(), llh.size());
  for (size_t i = 0; i < llh.size(); ++i) {
    ASSERT_LT(earth::NedOffset(llh[i], d.fixes[i].llh).norm(), 1e-4);  // printed to 10 um
    ASSERT_LT((d.fixes[i].std_ned_m - sd_ned[i]).norm(), 1e-6);
  }
}

// A lat/lon/height line with the given velocity columns (vn ve vu sdvn sdve sdvu).
std::string LineDegVelocity(const Fix& f, const Vec3& v_neu, const Vec3& sdv) {
  return fmt::format(
      "{} {:.11f} {:.11f} {:.4f} {} 12 {:.4f} {:.4f} {:.4f} 0.0 0.0 0.0 0.00 0.0 "
      "{:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} 0 0 0\n",
      Date(f), f.lat_deg, f.lon_deg, f.h_m, f.q, f.sd.x(), f.sd.y(), f.sd.z(), v_neu.x(), v_neu.y(),
      v_neu.z(), sdv.x(), sdv.y(), sdv.z());
}

TEST(RtklibPosTest, VelocityColumnsGiveTheNedVelocityAndItsStd) {
  TempDir dir;
  const std::string path = dir.File("vel.pos");
  Fix f;
  f.lat_deg = 40.0;
  std::string text = kHeaderDeg;
  text += LineDegVelocity(f, Vec3(1.25, -0.5, 0.125), Vec3(0.05, 0.06, 0.07));
  f.second = 1.0;
  text += LineDegVelocity(f, Vec3(-3.0, 2.0, -0.25), Vec3(0.01, 0.02, 0.03));
  WriteText(path, text);
  const RtklibData d = ReadRtklibPos(path);
  ASSERT_EQ(d.fixes.size(), 2u);
  EXPECT_TRUE(d.warnings.empty());
  EXPECT_EQ(d.epochs_without_velocity, 0);
  EXPECT_TRUE(d.fixes[0].has_velocity);
  EXPECT_EQ(d.fixes[0].v_ned_mps, Vec3(1.25, -0.5, -0.125));  // up -> down
  EXPECT_EQ(d.fixes[0].vel_std_ned_mps, Vec3(0.05, 0.06, 0.07));
  EXPECT_EQ(d.fixes[1].v_ned_mps, Vec3(-3.0, 2.0, 0.25));
  EXPECT_EQ(d.fixes[1].vel_std_ned_mps, Vec3(0.01, 0.02, 0.03));
  // Without the velocity columns in the header: positions only.
  const std::string pos_only = dir.File("pos.pos");
  WriteText(pos_only,
            "%  GPST  latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) "
            "sdeu(m) sdun(m) age(s) ratio\n"
            "2025/08/28 17:30:00.000 40.0 -105.0 10.0 1 12 0.01 0.01 0.02 0 0 0 0 0\n");
  EXPECT_FALSE(ReadRtklibPos(pos_only).fixes.front().has_velocity);
}

TEST(RtklibPosTest, ZeroVelocityStdTakesTheConfiguredStdOrIsAnError) {
  TempDir dir;
  const std::string path = dir.File("vel.pos");
  Fix f;
  f.lat_deg = 40.0;
  std::string text = kHeaderDeg + LineDegVelocity(f, Vec3(1, 2, 3), Vec3(0.05, 0.05, 0.05));
  f.second = 1.0;
  text += LineDegVelocity(f, Vec3(1, 2, 3), Vec3(0.05, 0.0, 0.05));
  WriteText(path, text);
  ExpectError([&] { ReadRtklibPos(path); },
              {path + ":3:", "velocity std >= 0.0001 m/s", "field 20 (sdve)", "got 0",
               "input.gnss_velocity_std_mps"});
  RtklibReadOptions o;
  o.velocity_std_ned_mps = Vec3(0.1, 0.2, 0.3);
  const RtklibData d = ReadRtklibPos(path, o);
  ASSERT_EQ(d.fixes.size(), 2u);
  EXPECT_EQ(d.fixes[0].vel_std_ned_mps, Vec3(0.05, 0.05, 0.05));  // the file's, kept
  EXPECT_EQ(d.fixes[1].vel_std_ned_mps, Vec3(0.05, 0.2, 0.05));   // only the zero one replaced
  // A negative std is an error whatever the configuration.
  f.second = 2.0;
  WriteText(path, text + LineDegVelocity(f, Vec3(1, 2, 3), Vec3(0.05, 0.05, -0.05)));
  ExpectError([&] { ReadRtklibPos(path, o); },
              {path + ":4:", "velocity std >= 0 m/s in field 21 (sdvu), got -0.05"});
  // All zero (RTKLIB found no velocity): a fix without velocity, counted and warned about.
  WriteText(path, text + LineDegVelocity(f, Vec3::Zero(), Vec3::Zero()));
  const RtklibData z = ReadRtklibPos(path, o);
  ASSERT_EQ(z.fixes.size(), 3u);
  EXPECT_FALSE(z.fixes[2].has_velocity);
  EXPECT_EQ(z.epochs_without_velocity, 1);
  ASSERT_EQ(z.warnings.size(), 1u);
  EXPECT_THAT(z.warnings[0], ::testing::HasSubstr("1 of the kept epochs have a zero velocity"));
  // Velocity columns without their std: the configured std, else an error.
  const std::string no_std = dir.File("nostd.pos");
  WriteText(no_std,
            "%  GPST  latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) "
            "sdeu(m) sdun(m) age(s) ratio vn(m/s) ve(m/s) vu(m/s)\n"
            "2025/08/28 17:30:00.000 40.0 -105.0 10.0 1 12 0.01 0.01 0.02 0 0 0 0 0 1 2 3\n");
  ExpectError([&] { ReadRtklibPos(no_std); },
              {no_std + ":2:", "velocity std columns (sdvn sdve sdvu)", "gnss_velocity_std_mps"});
  const RtklibData c = ReadRtklibPos(no_std, o);
  EXPECT_EQ(c.fixes[0].v_ned_mps, Vec3(1, 2, -3));
  EXPECT_EQ(c.fixes[0].vel_std_ned_mps, Vec3(0.1, 0.2, 0.3));
  // Two of the three velocity columns: the header is refused.
  WriteText(no_std,
            "%  GPST  latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) "
            "sdeu(m) sdun(m) age(s) ratio vn(m/s) ve(m/s)\n"
            "2025/08/28 17:30:00.000 40.0 -105.0 10.0 1 12 0.01 0.01 0.02 0 0 0 0 0 1 2\n");
  ExpectError([&] { ReadRtklibPos(no_std, o); }, {no_std, "vn ve vu all three or none"});
}

TEST(RtklibPosTest, EcefVelocityIsRotatedIntoNed) {
  TempDir dir;
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::string text =
      "%  GPST                  x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   "
      "sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio    vx(m/s)    vy(m/s)    "
      "vz(m/s)      sdvx     sdvy     sdvz    sdvxy    sdvyz    sdvzx\n";
  std::vector<Vec3> v_ned, sdv_ned;
  for (int i = 0; i < 30; ++i) {
    const Vec3 p(1.5 * u(rng), 3.1 * u(rng), 500.0 * u(rng));
    const Vec3 v(20.0 * u(rng), 20.0 * u(rng), 2.0 * u(rng));
    const Vec3 s(0.01 + std::abs(u(rng)), 0.01 + std::abs(u(rng)), 0.02 + std::abs(u(rng)));
    v_ned.push_back(v);
    sdv_ned.push_back(s);
    const Mat3 R_en = earth::RotationEcefFromNed(p.x(), p.y());
    const Mat3 c_e = R_en * Vec3(s.cwiseProduct(s)).asDiagonal() * R_en.transpose();
    auto ssqrt = [](double c) { return std::copysign(std::sqrt(std::abs(c)), c); };
    const Vec3 r = earth::EcefFromGeodetic(p);
    const Vec3 v_e = R_en * v;
    Fix f;
    f.second = 0.25 * i;
    text += fmt::format(
        "{} {:.5f} {:.5f} {:.5f} 1 10 0.01 0.01 0.01 0 0 0 0.0 0.0 {:.9f} {:.9f} {:.9f} "
        "{:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}\n",
        Date(f), r.x(), r.y(), r.z(), v_e.x(), v_e.y(), v_e.z(), std::sqrt(c_e(0, 0)),
        std::sqrt(c_e(1, 1)), std::sqrt(c_e(2, 2)), ssqrt(c_e(0, 1)), ssqrt(c_e(1, 2)),
        ssqrt(c_e(2, 0)));
  }
  const std::string path = dir.File("xyz.pos");
  WriteText(path, text);
  const RtklibData d = ReadRtklibPos(path);
  ASSERT_EQ(d.fixes.size(), v_ned.size());
  for (size_t i = 0; i < v_ned.size(); ++i) {
    ASSERT_TRUE(d.fixes[i].has_velocity);
    ASSERT_LT((d.fixes[i].v_ned_mps - v_ned[i]).norm(), 1e-6);
    ASSERT_LT((d.fixes[i].vel_std_ned_mps - sdv_ned[i]).norm(), 1e-6);
  }
}

TEST(RtklibPosTest, QualitySelectionAndStdFloors) {
  TempDir dir;
  std::string text = kHeaderDeg;
  for (int i = 0; i < 12; ++i) {
    Fix f;
    f.second = i;
    f.lat_deg = 40.0;
    f.q = 1 + i % 6;  // two epochs of each Q
    text += LineDeg(f);
  }
  const std::string path = dir.File("q.pos");
  WriteText(path, text);
  RtklibReadOptions o;
  o.quality = {1, 2};
  o.min_std_m = {0.0, 0.03, 0.3, 0.0, 0.0, 0.0, 0.0};
  const RtklibData d = ReadRtklibPos(path, o);
  ASSERT_EQ(d.fixes.size(), 4u);
  for (const ins::GnssSample& g : d.fixes) {
    ASSERT_TRUE(g.quality == 1 || g.quality == 2);
    // Reported (0.01, 0.01, 0.02); the floors 0.03 for Q=1 and 0.3 for Q=2.
    const Vec3 want = g.quality == 1 ? Vec3(0.03, 0.03, 0.03) : Vec3(0.3, 0.3, 0.3);
    ASSERT_LT((g.std_ned_m - want).norm(), 1e-12);
  }
  for (size_t q = 1; q <= 6; ++q) {
    EXPECT_EQ(d.read_by_quality[q], 2);
    EXPECT_EQ(d.kept_by_quality[q], q <= 2 ? 2 : 0);
  }
  o.quality = {4};
  o.start_s = Sow(Fix()) + 0.5;  // drops the first epoch (Q=1)
  EXPECT_EQ(ReadRtklibPos(path, o).fixes.size(), 2u);
}

TEST(RtklibPosTest, BadInput) {
  TempDir dir;
  const std::string path = dir.File("bad.pos");
  Fix f;
  f.lat_deg = 40.0;
  WriteText(path, "% only a header\n");
  ExpectError([&] { ReadRtklibPos(path); }, {path, "expected RTKLIB solution epochs"});
  WriteText(path,
            "%  GPST     e-baseline(m)  n-baseline(m)  u-baseline(m)   Q  ns   sde(m)   sdn(m)"
            "   sdu(m)\n" +
                LineDeg(f));
  ExpectError([&] { ReadRtklibPos(path); }, {"baseline", "out-solformat=llh"});
  Fix zero = f;
  zero.sd = Vec3(0.0, 0.01, 0.01);
  zero.second = 1.0;
  WriteText(path, kHeaderDeg + LineDeg(f) + LineDeg(zero));
  ExpectError([&] { ReadRtklibPos(path); }, {path + ":3:", "std > 0", "gnss_min_std_m"});
  RtklibReadOptions floor;
  floor.min_std_m[1] = 0.02;
  EXPECT_EQ(ReadRtklibPos(path, floor).fixes.size(), 2u);
  // A positive std too small to weight (its inverse square overflows near 1e-154 m) is
  // refused like a zero one, and floored the same way.
  Fix tiny = f;
  tiny.second = 1.0;
  std::string tiny_line = LineDeg(tiny);
  tiny_line.replace(tiny_line.find(" 0.0100 "), 8, " 1e-200 ");
  WriteText(path, kHeaderDeg + LineDeg(f) + tiny_line);
  ExpectError([&] { ReadRtklibPos(path); },
              {path + ":3:", "std >= 0.0001 m (0.1 mm)", "1e-200", "gnss_min_std_m"});
  EXPECT_EQ(ReadRtklibPos(path, floor).fixes.size(), 2u);
  std::string line = LineDeg(f);
  line.replace(5, 2, "13");  // month 13
  WriteText(path, kHeaderDeg + line);
  ExpectError([&] { ReadRtklibPos(path); }, {path + ":2:", "yyyy/mm/dd"});
  Fix north = f;
  north.lat_deg = 91.0;
  WriteText(path, kHeaderDeg + LineDeg(north));
  ExpectError([&] { ReadRtklibPos(path); }, {path + ":2:", "latitude in [-90, 90]", "91"});
  WriteText(path, kHeaderDeg + LineDeg(f) + LineDeg(f));
  ExpectError([&] { ReadRtklibPos(path); }, {path + ":3:", "duplicated epoch"});
  WriteText(path, std::string(kHeaderDeg) + "2025/08/28 17:30:00.000 40.0 -105.0 10.0 1 12\n");
  ExpectError([&] { ReadRtklibPos(path); }, {path + ":2:", "at least 21 fields", "got 7"});
  // Integer fields far beyond int (Q = 2.3556e9 overflowed the int it was cast to: found by
  // fuzz/rtklib_pos_fuzz) are refused with their field.
  for (const char* q : {"2.3556e9", "-1e300", "1e10"}) {
    SCOPED_TRACE(q);
    std::string big = LineDeg(f);
    const size_t at = big.find(" 1 12 ");  // Q = 1, ns = 12
    ASSERT_NE(at, std::string::npos);
    big.replace(at, 3, std::string(" ") + q + " ");
    WriteText(path, kHeaderDeg + big);
    ExpectError([&] { ReadRtklibPos(path); }, {path + ":2:", "expected an integer", "(Q)"});
  }
  f.q = 5;
  WriteText(path, kHeaderDeg + LineDeg(f));
  RtklibReadOptions q12;
  q12.quality = {1, 2};
  ExpectError([&] { ReadRtklibPos(path, q12); }, {"Q in [1, 2]", "1 with Q=5"});
  // No header at all: RTKLIB's default layout is assumed, with a warning.
  f.q = 1;
  WriteText(path, LineDeg(f));
  const RtklibData d = ReadRtklibPos(path);
  EXPECT_EQ(d.fixes.size(), 1u);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], ::testing::HasSubstr("no RTKLIB column header"));
}

}  // namespace
}  // namespace memsgins::io

#include "memsgins/sim/motion_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "memsgins/error.h"
#include "memsgins/sim/trajectory.h"

namespace memsgins::sim {
namespace {

using math::kDegToRad;
using math::kRadToDeg;

const char* kHeader1 =
    "ini lat (deg),ini lon (deg),ini alt (m),ini vx_body (m/s),ini vy_body (m/s),"
    "ini vz_body (m/s),ini yaw (deg),ini pitch (deg),ini roll (deg)\n";
const char* kHeader2 =
    "command type,yaw (deg),pitch (deg),roll (deg),vx_body (m/s),vy_body (m/s),"
    "vz_body (m/s),command duration (s),GPS visibility\n";

std::string Motion(const std::string& ini, const std::string& commands) {
  return std::string(kHeader1) + ini + "\n" + kHeader2 + commands;
}

// The state at the end of the profile, with yaw unwrapped (from the channel) and the speed
// from the trajectory's NED velocity.
struct EndState {
  double yaw_deg, pitch_deg, roll_deg, speed_mps, duration_s;
};
EndState End(const MotionProfile& p) {
  ReferenceTrajectory traj(p);
  const TrueState s = traj.At(p.duration_s);
  return {s.rpy_rad.z() * kRadToDeg, s.rpy_rad.y() * kRadToDeg, s.rpy_rad.x() * kRadToDeg,
          s.v_n.norm(), p.duration_s};
}

// Type 1: rates for a duration. 10 s static, 5 s at 2 m/s^2 (10 m/s), a 9 s turn at
// 10 deg/s (90 deg), 10 s cruise: heading +90 deg, speed 10 m/s, duration 34 s.
TEST(GnssInsSimMotion, RateCommandsReachTheirIntegrals) {
  const MotionProfile p = ParseGnssInsSimMotion(
      Motion("32,120,0,0,0,0,45,0,0",
             "1,0,0,0,0,0,0,10,1\n1,0,0,0,2,0,0,5,1\n1,10,0,0,0,0,0,9,1\n1,0,0,0,0,0,0,10,1\n"),
      "rates.csv");
  const EndState e = End(p);
  EXPECT_NEAR(e.duration_s, 34.0, 1e-12);
  EXPECT_NEAR(e.yaw_deg, 45.0 + 90.0, 1e-9);
  EXPECT_NEAR(e.speed_mps, 10.0, 1e-9);
  EXPECT_NEAR(p.llh0.x(), 32.0 * kDegToRad, 1e-15);
  // Straight north-east, then east: the path bends by the 90 deg turn.
  ReferenceTrajectory traj(p);
  const Vec3 v_mid = traj.At(14.99).v_n;  // before the turn: heading 45 deg
  EXPECT_NEAR(std::atan2(v_mid.y(), v_mid.x()) * kRadToDeg, 45.0, 1e-6);
  const Vec3 v_end = traj.At(34.0).v_n;
  EXPECT_NEAR(std::atan2(v_end.y(), v_end.x()) * kRadToDeg, 135.0, 1e-6);
}

// Types 2-5: targets within the mobility limits, executed in the time they need (the
// duration column is a maximum), reached exactly.
TEST(GnssInsSimMotion, TargetCommandsReachTheTarget) {
  const MotionProfile p = ParseGnssInsSimMotion(
      Motion("30,114,10,0,0,0,350,0,0",
             "2,20,0,0,15,0,0,100,1\n"   // absolute yaw 20 (the short way: +30), 15 m/s
             "3,-90,5,0,0,0,0,60,1\n"    // yaw -90, pitch +5
             "4,0,0,0,-5,0,0,60,0\n"     // absolute att (level, yaw 0), speed -5
             "5,0,0,10,20,0,0,60,1\n"),  // roll +10, absolute speed 20
      "targets.csv");
  const EndState e = End(p);
  EXPECT_NEAR(math::WrapPi(e.yaw_deg * kDegToRad), 0.0, 1e-9);
  EXPECT_NEAR(e.pitch_deg, 0.0, 1e-9);
  EXPECT_NEAR(e.roll_deg, 10.0, 1e-9);
  EXPECT_NEAR(e.speed_mps, 20.0, 1e-9);
  EXPECT_NEAR(p.channels[kYaw].moves().front().delta * kRadToDeg, 30.0, 1e-9);
  // Each command took less than its maximum time, so the profile is shorter than 280 s;
  // the 15 m/s change at 1 m/s^2 needs about 16.6 s.
  EXPECT_LT(p.duration_s, 280.0);
  const Move& speed_up = p.channels[kVelX].moves().front();
  EXPECT_NEAR(speed_up.delta / (speed_up.duration_s - speed_up.ramp_s), 1.0, 1e-12);
  // The 4th row hid GNSS for its span.
  ASSERT_EQ(p.gnss_blocked.size(), 1u);
  EXPECT_GT(p.gnss_blocked[0].end_s, p.gnss_blocked[0].start_s);
}

// A command too big for its maximum time is squeezed into it and still reaches the target.
TEST(GnssInsSimMotion, SqueezedCommandStillReachesTarget) {
  const MotionProfile p =
      ParseGnssInsSimMotion(Motion("0,0,0,0,0,0,0,0,0", "2,0,0,0,30,0,0,5,1\n"), "fast.csv");
  EXPECT_NEAR(p.duration_s, 5.0, 1e-12);
  EXPECT_NEAR(End(p).speed_mps, 30.0, 1e-9);
}

TEST(GnssInsSimMotion, ParsesTheDocumentedExampleAndMissingVisibility) {
  const MotionProfile p = ParseGnssInsSimMotion(
      Motion("32,120,0,0,0,0,0,0,0",
             "1,0,0,0,0,0,0,200,1\n5,0,45,0,10,0,0,250,1\n1,0,0,0,0,0,0,10,1\n"
             "3,90,-45,0,0,0,0,25,1\n1,0,0,0,0,0,0,50\n"),
      "example.csv");
  const EndState e = End(p);
  EXPECT_NEAR(e.yaw_deg, 90.0, 1e-9);
  EXPECT_NEAR(e.pitch_deg, 0.0, 1e-9);
  EXPECT_NEAR(e.speed_mps, 10.0, 1e-9);
  EXPECT_TRUE(p.gnss_blocked.empty());
}

// Errors name the file and line.
TEST(GnssInsSimMotion, ErrorsNameFileAndLine) {
  auto message = [](const std::string& text) {
    try {
      ParseGnssInsSimMotion(text, "bad.csv");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(Motion("32,120,0,0,0,0,0,0,0", "7,0,0,0,0,0,0,10,1\n")).find("bad.csv:4:"),
            std::string::npos);
  EXPECT_NE(message(Motion("32,120,0,0,0,0,0,0,0", "1,0,x,0,0,0,0,10,1\n")).find("bad.csv:4:"),
            std::string::npos);
  EXPECT_NE(message(Motion("32,120,0,0,0,0,0", "1,0,0,0,0,0,0,10,1\n")).find("bad.csv:2:"),
            std::string::npos);
  EXPECT_NE(message(Motion("32,120,0,0,0,0,0,0,0", "1,0,0,0,0,0,0,-1,1\n")).find("duration"),
            std::string::npos);
  EXPECT_NE(message(Motion("32,120,0,0,0,0,0,0,0", "1,0,0,0,0,0,0,10,2\n")).find("visibility"),
            std::string::npos);
  EXPECT_NE(message(Motion("32,120,0,0,0,0,0,0,0", "3,0,95,0,0,0,0,100,1\n")).find("pitch"),
            std::string::npos);
  // Command types that are not 1-5, huge ones included (3e45 overflowed the int it was cast to;
  // found by fuzz/motion_csv_fuzz).
  for (const char* type : {"3E+45", "-1e300", "2.5", "0", "6", "nan"}) {
    SCOPED_TRACE(type);
    const std::string m =
        message(Motion("32,120,0,0,0,0,0,0,0", std::string(type) + ",0,0,0,0,0,0,10,1\n"));
    EXPECT_NE(m.find("bad.csv:4:"), std::string::npos) << m;
    EXPECT_NE(m.find("expected a"), std::string::npos) << m;
  }
  EXPECT_NE(message("hello\n1,2,3\n").find("bad.csv"), std::string::npos);
  EXPECT_THROW(LoadGnssInsSimMotion("/nonexistent/motion.csv"), Error);
}

}  // namespace
}  // namespace memsgins::sim

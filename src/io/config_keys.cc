#include "config_keys.h"

#include <cmath>

#include "memsgins/imu/units.h"

namespace memsgins::io::internal {

const std::vector<EnumWord<FilterMode>> kFilterModeWords = {
    {FilterMode::kInsOnly, "ins_only"},
    {FilterMode::kGnssUncompensated, "gnss_uncompensated"},
    {FilterMode::kGnssCompensated, "gnss_compensated"}};
const std::vector<EnumWord<Discretization>> kDiscretizationWords = {
    {Discretization::kRectangular, "rectangular"}, {Discretization::kTrapezoidal, "trapezoidal"}};
const std::vector<EnumWord<RobustLoss>> kRobustLossWords = {
    {RobustLoss::kNone, "none"}, {RobustLoss::kHuber, "huber"}, {RobustLoss::kCauchy, "cauchy"}};
const std::vector<EnumWord<SmootherInit>> kSmootherInitWords = {{SmootherInit::kKf, "kf"},
                                                                {SmootherInit::kRts, "rts"}};
const std::vector<EnumWord<OutputFormat>> kOutputFormatWords = {{OutputFormat::kNav, "nav"},
                                                                {OutputFormat::kCsv, "csv"},
                                                                {OutputFormat::kKml, "kml"},
                                                                {OutputFormat::kSbet, "sbet"}};
const std::vector<EnumWord<PositionSource>> kPositionSourceWords = {
    {PositionSource::kGiven, "given"}, {PositionSource::kFirstGnss, "first_gnss"}};
const std::vector<EnumWord<InputFormat>> kInputFormatWords = {
    {InputFormat::kFiles, "files"}, {InputFormat::kGnssInsSim, "gnss_ins_sim"}};

namespace {

// The member behind a key: MEMSGINS_MEMBER(filter.run_rts) is a function returning a
// reference to c.filter.run_rts; MEMSGINS_ENUM reads and writes an enum member as its word.
#define MEMSGINS_MEMBER(expr) (+[](ProcessingConfig& c) -> decltype(auto) { return (c.expr); })
#define MEMSGINS_ENUM(expr, table)                                                        \
  EnumRef {                                                                               \
    [](const ProcessingConfig& c) { return std::string(WordOf(table, c.expr)); },         \
        [](ProcessingConfig& c, const std::string& w) { c.expr = ValueOf(table, w); },    \
        [] { return WordsOf(table); }                                                     \
  }

Limits OpenUnit() {  // (0, 1)
  Limits l = Between(0.0, 1.0);
  l.lo_open = l.hi_open = true;
  return l;
}
Limits Probability() {  // [0, 1)
  Limits l = Between(0.0, 1.0);
  l.hi_open = true;
  return l;
}

std::vector<KeySpec> MakeKeys() {
  using imu::DegPerHourToRadPerS;
  using imu::DegToRad;
  using imu::MGalToMps2;
  using imu::Mps2ToMGal;
  using imu::PpmToUnit;
  using imu::RadPerSToDegPerHour;
  using imu::RadToDeg;
  using imu::UnitToPpm;
  const Limits nn = NonNegative();
  const Limits pos = Positive();
  std::vector<KeySpec> k = {
      {"output", "kml_max_points", MEMSGINS_MEMBER(output.kml_max_points), nullptr, nullptr, {},
       false, 2, 100000000},
      {"output", "kml_outages", MEMSGINS_MEMBER(output.kml_outages)},
      {"time", "start_s", MEMSGINS_MEMBER(start_time_s), nullptr, nullptr, WithInfinity({})},
      {"time", "end_s", MEMSGINS_MEMBER(end_time_s), nullptr, nullptr, WithInfinity({})},

      {"initial_std", "position_ned_m", MEMSGINS_MEMBER(initial_std.position_ned_m), nullptr,
       nullptr, nn, true},
      {"initial_std", "velocity_ned_mps", MEMSGINS_MEMBER(initial_std.velocity_ned_mps), nullptr,
       nullptr, nn, true},
      {"initial_std", "attitude_ned_deg", MEMSGINS_MEMBER(initial_std.attitude_ned_rad), DegToRad,
       RadToDeg, nn, true},

      {"initial_sensor_errors", "gyro_bias_deg_per_h",
       MEMSGINS_MEMBER(initial_sensor_errors.gyro_bias_rad_per_s), DegPerHourToRadPerS,
       RadPerSToDegPerHour},
      {"initial_sensor_errors", "accel_bias_mgal",
       MEMSGINS_MEMBER(initial_sensor_errors.accel_bias_mps2), MGalToMps2, Mps2ToMGal},
      {"initial_sensor_errors", "gyro_scale_ppm", MEMSGINS_MEMBER(initial_sensor_errors.gyro_scale),
       PpmToUnit, UnitToPpm},
      {"initial_sensor_errors", "accel_scale_ppm",
       MEMSGINS_MEMBER(initial_sensor_errors.accel_scale), PpmToUnit, UnitToPpm},

      {"gnss", "lever_arm_frd_m", MEMSGINS_MEMBER(lever_arm_b_m)},
      {"gnss", "threshold_m", MEMSGINS_MEMBER(gnss_threshold_m), nullptr, nullptr,
       WithInfinity(pos)},
      {"gnss", "use_velocity", MEMSGINS_MEMBER(gnss_model.use_velocity)},

      {"filter", "mode", MEMSGINS_ENUM(filter.mode, kFilterModeWords)},
      {"filter", "discretization", MEMSGINS_ENUM(filter.discretization, kDiscretizationWords)},
      {"filter", "estimate_scale_factors", MEMSGINS_MEMBER(filter.estimate_scale_factors)},
      {"filter", "estimate_lever_arm", MEMSGINS_MEMBER(filter.estimate_lever_arm)},
      {"filter", "gating_probability", MEMSGINS_MEMBER(gnss_model.gating_probability), nullptr,
       nullptr, Probability()},
      {"filter", "covariance_interval_s", MEMSGINS_MEMBER(filter.covariance_interval_s), nullptr,
       nullptr, nn},
      {"filter", "rts", MEMSGINS_MEMBER(filter.run_rts)},

      {"smoother", "enabled", MEMSGINS_MEMBER(smoother.enabled)},
      {"smoother", "node_interval_s", MEMSGINS_MEMBER(smoother.node_interval_s), nullptr, nullptr,
       nn},
      {"smoother", "robust_loss", MEMSGINS_ENUM(gnss_model.loss.loss, kRobustLossWords)},
      {"smoother", "robust_loss_scale", MEMSGINS_MEMBER(gnss_model.loss.scale_sigma), nullptr,
       nullptr, pos},
      {"smoother", "earth_rotation", MEMSGINS_MEMBER(smoother.earth_rotation)},
      {"smoother", "init_from", MEMSGINS_ENUM(smoother.init_from, kSmootherInitWords)},
      {"smoother", "max_iterations", MEMSGINS_MEMBER(smoother.max_iterations), nullptr, nullptr,
       {}, false, 1, 100000},
      {"smoother", "compute_covariance", MEMSGINS_MEMBER(smoother.compute_covariance)},
      {"smoother", "outlier_culling", MEMSGINS_MEMBER(smoother.outlier_culling)},
      {"smoother", "sliding_window_nodes", MEMSGINS_MEMBER(smoother.sliding_window_nodes),
       nullptr, nullptr, {}, false, 0, 100000000},

      {"vehicle", "zupt", MEMSGINS_MEMBER(vehicle.zero_velocity)},
      {"vehicle", "zupt_std_mps", MEMSGINS_MEMBER(vehicle.zero_velocity_std_mps), nullptr,
       nullptr, pos},
      {"vehicle", "zero_rate", MEMSGINS_MEMBER(vehicle.zero_angular_rate)},
      {"vehicle", "zero_rate_std_deg_per_h",
       MEMSGINS_MEMBER(vehicle.zero_angular_rate_std_rad_per_s), DegPerHourToRadPerS,
       RadPerSToDegPerHour, pos},
      {"vehicle", "still_interval_s", MEMSGINS_MEMBER(vehicle.still_update_interval_s), nullptr,
       nullptr, nn},
      {"vehicle", "still_margin_s", MEMSGINS_MEMBER(vehicle.still_margin_s), nullptr, nullptr, nn},
      {"vehicle", "nhc", MEMSGINS_MEMBER(vehicle.non_holonomic)},
      {"vehicle", "nhc_lateral_std_mps", MEMSGINS_MEMBER(vehicle.nhc_lateral_std_mps), nullptr,
       nullptr, pos},
      {"vehicle", "nhc_vertical_std_mps", MEMSGINS_MEMBER(vehicle.nhc_vertical_std_mps), nullptr,
       nullptr, pos},
      {"vehicle", "nhc_interval_s", MEMSGINS_MEMBER(vehicle.nhc_interval_s), nullptr, nullptr, nn},
      {"vehicle", "lever_arm_frd_m", MEMSGINS_MEMBER(vehicle.constraint_point_b_m)},
      {"vehicle", "mounting_rpy_deg", MEMSGINS_MEMBER(vehicle.mounting_rpy_rad), DegToRad,
       RadToDeg},
      {"vehicle", "estimate_mounting", MEMSGINS_MEMBER(vehicle.estimate_mounting)},
      {"vehicle", "mounting_std_deg", MEMSGINS_MEMBER(vehicle.mounting_std_rad), DegToRad,
       RadToDeg, pos, true},

      {"vehicle.odometer", "use", MEMSGINS_MEMBER(vehicle.odometer.use)},
      {"vehicle.odometer", "std_mps", MEMSGINS_MEMBER(vehicle.odometer.std_mps), nullptr, nullptr,
       pos},
      {"vehicle.odometer", "interval_s", MEMSGINS_MEMBER(vehicle.odometer.interval_s), nullptr,
       nullptr, nn},
      {"vehicle.odometer", "scale_std_ppm", MEMSGINS_MEMBER(vehicle.odometer.scale_std), PpmToUnit,
       UnitToPpm, nn},

      {"vehicle.still_detector", "window_s", MEMSGINS_MEMBER(vehicle.still_detector.window_s),
       nullptr, nullptr, Between(1e-3, 60.0)},
      {"vehicle.still_detector", "false_alarm_probability",
       MEMSGINS_MEMBER(vehicle.still_detector.false_alarm_probability), nullptr, nullptr,
       OpenUnit()},
      {"vehicle.still_detector", "vibration_accel_mps2",
       MEMSGINS_MEMBER(vehicle.still_detector.vibration_accel_mps2), nullptr, nullptr, nn},
      {"vehicle.still_detector", "vibration_gyro_deg_per_s",
       MEMSGINS_MEMBER(vehicle.still_detector.vibration_gyro_rad_per_s), DegToRad, RadToDeg, nn},
      {"vehicle.still_detector", "vibration_min_hz",
       MEMSGINS_MEMBER(vehicle.still_detector.vibration_min_hz), nullptr, nullptr,
       Between(0.1, 1000.0)},
      {"vehicle.still_detector", "min_still_s",
       MEMSGINS_MEMBER(vehicle.still_detector.min_still_s), nullptr, nullptr, nn},
      {"vehicle.still_detector", "max_speed_mps",
       MEMSGINS_MEMBER(vehicle.still_detector.max_speed_mps), nullptr, nullptr, WithInfinity(pos)},
      {"vehicle.still_detector", "max_still_odometer_mps",
       MEMSGINS_MEMBER(vehicle.still_detector.max_still_odometer_mps), nullptr, nullptr, nn},

      {"alignment", "min_gnss_speed_mps", MEMSGINS_MEMBER(alignment.min_gnss_speed_mps), nullptr,
       nullptr, pos},
      {"alignment", "min_still_s", MEMSGINS_MEMBER(alignment.min_still_s), nullptr, nullptr, pos},
      {"alignment", "course_model_std_deg", MEMSGINS_MEMBER(alignment.course_model_std_rad),
       DegToRad, RadToDeg, Between(0.0, 180.0)},
  };
  return k;
}

#undef MEMSGINS_MEMBER
#undef MEMSGINS_ENUM

double ToSi(const KeySpec& k, double x) { return k.to_si ? k.to_si(x) : x; }
double FromSi(const KeySpec& k, double x) { return k.from_si ? k.from_si(x) : x; }

}  // namespace

const std::vector<KeySpec>& MemsginsKeys() {
  static const std::vector<KeySpec> keys = MakeKeys();
  return keys;
}

std::string NumberText(double x) {
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", x);
}

void ReadKeys(Section& s, ProcessingConfig* c) {
  for (const KeySpec& k : MemsginsKeys()) {
    if (s.name() != k.section) continue;
    std::visit(
        [&](auto ref) {
          using R = decltype(ref);
          if constexpr (std::is_same_v<R, bool& (*)(ProcessingConfig&)>) {
            if (auto v = s.Bool(k.key)) ref(*c) = *v;
          } else if constexpr (std::is_same_v<R, double& (*)(ProcessingConfig&)>) {
            if (auto v = s.Number(k.key, k.limits)) ref(*c) = ToSi(k, *v);
          } else if constexpr (std::is_same_v<R, int& (*)(ProcessingConfig&)>) {
            if (auto v = s.Integer(k.key, k.lo, k.hi)) ref(*c) = static_cast<int>(*v);
          } else if constexpr (std::is_same_v<R, Vec3& (*)(ProcessingConfig&)>) {
            if (auto v = s.Vector(k.key, k.limits, k.allow_scalar)) {
              ref(*c) = Vec3(ToSi(k, v->x()), ToSi(k, v->y()), ToSi(k, v->z()));
            }
          } else {
            if (auto v = s.Word(k.key, ref.words())) ref.set(*c, *v);
          }
        },
        k.member);
  }
}

void WriteKeys(const ProcessingConfig& config, const std::string& section, int indent,
               fmt::memory_buffer* out) {
  ProcessingConfig c = config;  // the members are reached through non-const references
  const std::string pad(static_cast<size_t>(indent), ' ');
  auto it = std::back_inserter(*out);
  for (const KeySpec& k : MemsginsKeys()) {
    if (section != k.section) continue;
    std::string text;
    std::visit(
        [&](auto ref) {
          using R = decltype(ref);
          if constexpr (std::is_same_v<R, bool& (*)(ProcessingConfig&)>) {
            text = ref(c) ? "true" : "false";
          } else if constexpr (std::is_same_v<R, double& (*)(ProcessingConfig&)>) {
            text = NumberText(FromSi(k, ref(c)));
          } else if constexpr (std::is_same_v<R, int& (*)(ProcessingConfig&)>) {
            text = fmt::format("{}", ref(c));
          } else if constexpr (std::is_same_v<R, Vec3& (*)(ProcessingConfig&)>) {
            const Vec3& v = ref(c);
            text = fmt::format("[{}, {}, {}]", NumberText(FromSi(k, v.x())),
                               NumberText(FromSi(k, v.y())), NumberText(FromSi(k, v.z())));
          } else {
            text = ref.get(c);
          }
        },
        k.member);
    fmt::format_to(it, "{}{}: {}\n", pad, k.key, text);
  }
}

}  // namespace memsgins::io::internal

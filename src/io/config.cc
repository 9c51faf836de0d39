#include "memsgins/io/config.h"
#include "memsgins/imu/presets.h"

#include <fmt/format.h>

#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config_keys.h"
#include "config_reader.h"
#include "memsgins/error.h"
#include "memsgins/imu/units.h"
#include "memsgins/io/atomic_file.h"
#include "memsgins/io/formats.h"
#include "memsgins/io/gnss_file.h"

namespace memsgins::io {
namespace {
// The grade `imu_noise: auto` starts from: the most pessimistic MEMS preset.
constexpr const char* kAutoNoisePreset = "consumer";
}  // namespace

namespace {

namespace fs = std::filesystem;
using internal::Between;
using internal::ConfigContext;
using internal::Limits;
using internal::NonNegative;
using internal::Positive;
using internal::Section;
using internal::ReadKeys;
using internal::ValueOf;
using internal::WithInfinity;
using internal::WordOf;
using internal::WordsOf;
using internal::WriteKeys;
using internal::kOutputFormatWords;
using internal::kPositionSourceWords;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kFormatVersion = 1;

// Applies f to each component.
template <typename F>
Vec3 Map3(const Vec3& v, F f) {
  return Vec3(f(v.x()), f(v.y()), f(v.z()));
}

Vec3 DegToRadVec(const Vec3& v) { return Map3(v, imu::DegToRad); }
// f(*v) when the key was given, else the default (already in SI).
template <typename F>
double ConvertOr(const std::optional<double>& v, F f, double default_si) {
  return v ? f(*v) : default_si;
}
Vec3 DegPerHourToRadPerSVec(const Vec3& v) { return Map3(v, imu::DegPerHourToRadPerS); }
Vec3 MGalToMps2Vec(const Vec3& v) { return Map3(v, imu::MGalToMps2); }
Vec3 PpmToUnitVec(const Vec3& v) { return Map3(v, imu::PpmToUnit); }

const Limits kLatitudeDeg = Between(-90.0, 90.0);
Limits LongitudeDeg() {
  Limits l = Between(-180.0, 360.0);
  l.hi_open = true;
  return l;
}
const Limits kHeightM = Between(-1.0e4, 1.0e6);

// The sections read so far, kept alive for the unknown-key check.
class Document {
 public:
  Document(ConfigContext* ctx, const YAML::Node& root) : ctx_(ctx) {
    sections_.emplace_back(ctx, root, "");
  }
  Section& root() { return sections_.front(); }
  Section& Child(Section& parent, const std::string& key) {
    sections_.push_back(parent.Child(key));
    return sections_.back();
  }
  void CheckUnknown() {
    std::vector<const Section*> all;
    for (const Section& s : sections_) all.push_back(&s);
    internal::CheckUnknownKeys(*ctx_, all);
  }

 private:
  ConfigContext* ctx_;
  std::deque<Section> sections_;
};

// ---------------------------------------------------------------------------------------
// memsgins format
// ---------------------------------------------------------------------------------------

// input.imu_format: the column mapping of a generic IMU file (io/imu_csv.h).
ImuColumnFormat ReadImuFormat(Section& s, Section& input) {
  ImuColumnFormat f;
  f.header_lines = static_cast<int>(s.Integer("header_lines", 0, 1000000).value_or(0));
  f.time_column = static_cast<int>(s.Integer("time_column", 1, 1000).value_or(1));
  const std::string time =
      s.Word("time", {"gps_sow", "gps_week_sow", "unix_utc", "unix_gps"}).value_or("gps_sow");
  f.time_system = time == "gps_week_sow" ? ImuTimeSystem::kGpsWeekSow
                  : time == "unix_utc"   ? ImuTimeSystem::kUnixUtc
                  : time == "unix_gps"   ? ImuTimeSystem::kUnixGps
                                         : ImuTimeSystem::kGpsSow;
  f.week_column = static_cast<int>(s.Integer("week_column", 1, 1000).value_or(0));
  if (f.time_system == ImuTimeSystem::kGpsWeekSow && f.week_column == 0) {
    s.FailMissing("week_column");
  }
  if (f.time_system != ImuTimeSystem::kGpsWeekSow && f.week_column != 0) {
    s.Fail("week_column", fmt::format("expected no week column with time {}, got column {} "
                                      "(use time: gps_week_sow)",
                                      time, f.week_column));
  }
  f.leap_seconds = s.Number("leap_seconds", Between(0.0, 100.0)).value_or(18.0);
  if (s.Has("leap_seconds") && f.time_system != ImuTimeSystem::kUnixUtc) {
    s.Fail("leap_seconds",
           fmt::format("expected leap seconds only with time unix_utc, got time {}", time));
  }
  f.time_offset_s = s.Number("time_offset_s").value_or(0.0);
  auto columns = [&](const std::string& key) {
    const std::vector<long> v = s.Required(key, s.Integers(key, 3, 1, 1000));
    std::array<int, 3> out{};
    if (v.size() == 3) {
      for (size_t k = 0; k < 3; ++k) out[k] = static_cast<int>(v[k]);
    }
    return out;
  };
  f.gyro_columns = columns("gyro_columns");
  f.accel_columns = columns("accel_columns");
  const std::string gu =
      s.Required("gyro_unit", s.Word("gyro_unit", {"rad/s", "deg/s", "rad", "deg"}));
  f.gyro_unit = gu == "deg/s" ? GyroUnit::kDegPerS
                : gu == "rad" ? GyroUnit::kRad
                : gu == "deg" ? GyroUnit::kDeg
                              : GyroUnit::kRadPerS;
  const std::string au = s.Required("accel_unit", s.Word("accel_unit", {"m/s^2", "g", "m/s"}));
  f.accel_unit = au == "g" ? AccelUnit::kG : au == "m/s" ? AccelUnit::kMps : AccelUnit::kMps2;
  const std::optional<Vec3> rpy = s.Vector("mounting_rpy_deg");
  const std::optional<math::Mat3> R = s.Matrix("r_body_sensor");
  if (rpy && R) {
    s.Fail("r_body_sensor", "expected either mounting_rpy_deg or r_body_sensor, got both");
  }
  if (rpy) f.R_body_sensor = math::DcmFromEuler(DegToRadVec(*rpy));
  if (R) f.R_body_sensor = *R;
  if (f.gyro_columns[0] > 0 && f.accel_columns[0] > 0) {
    try {
      ValidateImuColumnFormat(f, "");
    } catch (const Error& e) {
      input.Fail("imu_format", e.what());
    }
  }
  return f;
}

void ReadInputSection(Document& doc, Section& input, ProcessingConfig* c) {
  if (auto w = input.Word("format", WordsOf(internal::kInputFormatWords))) {
    c->input_format = ValueOf(internal::kInputFormatWords, *w);
  }
  const bool sim = c->input_format == InputFormat::kGnssInsSim;
  // Keys of one input format only.
  for (const char* key : {"folder", "run", "gnss_std_ned_m", "time_offset_s"}) {
    if (input.Has(key) && !sim) {
      input.Fail(key, fmt::format("expected '{}' with input.format gnss_ins_sim only, got "
                                  "input.format {}",
                                  key, ToString(c->input_format)));
    }
  }
  for (const char* key : {"imu_path", "gnss_path", "imu_format", "imu_columns", "imu_data",
                          "gnss_format", "gnss_quality", "gnss_min_std_m", "gnss_leap_seconds"}) {
    if (input.Has(key) && sim) {
      input.Fail(key, fmt::format("expected no '{}' with input.format gnss_ins_sim (the folder "
                                  "holds every input)",
                                  key));
    }
  }
  c->imu_rate_hz = input.Required("imu_rate_hz", input.Number("imu_rate_hz", Between(1e-3, 1e5)));
  c->imu_max_gap_s =
      input.Number("imu_max_gap_s", WithInfinity(Positive())).value_or(c->imu_max_gap_s);
  c->paths.truth_nav = input.Path("truth_nav_path", true).value_or("");
  c->paths.truth_imu_errors = input.Path("truth_imu_errors_path", true).value_or("");
  if (sim) {
    c->paths.gnss_ins_sim_dir = input.Required("folder", input.Folder("folder"));
    GnssInsSimSettings& g = c->gnss_ins_sim;
    g.run = static_cast<int>(input.Integer("run", 0, 1000000).value_or(0));
    g.gnss_std_ned_m = input.Vector("gnss_std_ned_m", Between(kMinGnssStdM, 1e6), true)
                           .value_or(g.gnss_std_ned_m);
    g.time_offset_s = input.Number("time_offset_s").value_or(0.0);
    return;
  }
  c->paths.imu = input.Required("imu_path", input.Path("imu_path", true));
  c->imu_columns = static_cast<int>(input.Integer("imu_columns", 7, 9).value_or(7));
  c->imu_input_is_rates =
      input.Word("imu_data", {"increments", "rates"}).value_or("increments") == "rates";
  Section& imu_format = doc.Child(input, "imu_format");
  if (imu_format.present()) {
    if (input.Has("imu_data")) {
      input.Fail("imu_data",
                 "expected no imu_data with imu_format: the units in imu_format "
                 "(gyro_unit, accel_unit) tell rates from increments");
    }
    if (input.Has("imu_columns")) {
      input.Fail("imu_columns",
                 "expected no imu_columns with imu_format (the column mapping "
                 "names the columns used)");
    }
    c->imu_format = ReadImuFormat(imu_format, input);
  }
  c->paths.gnss = input.Path("gnss_path", true).value_or("");
  GnssInputSettings& g = c->gnss_input;
  g.format = GnssFormatFromWord(
      input.Word("gnss_format", GnssFormatWords()).value_or(GnssFormatWord(GnssFormat::kI2nav)));
  for (const char* key :
       {"gnss_quality", "gnss_min_std_m", "gnss_leap_seconds", "gnss_velocity_std_mps"}) {
    if (input.Has(key) && g.format != GnssFormat::kRtklibPos) {
      input.Fail(key, fmt::format("expected '{}' with gnss_format rtklib_pos only", key));
    }
  }
  if (auto q = input.Integers("gnss_quality", 0, 1, 6)) {
    g.quality.assign(q->begin(), q->end());
  }
  if (auto m = input.Numbers("gnss_min_std_m", 6, NonNegative())) {
    for (size_t k = 0; k < 6; ++k) g.min_std_m[k + 1] = (*m)[k];
  }
  g.leap_seconds = input.Number("gnss_leap_seconds", Between(0.0, 100.0)).value_or(18.0);
  g.velocity_std_ned_mps =
      input.Vector("gnss_velocity_std_mps", Between(kMinGnssVelocityStdMps, 1e3), true);
}

// vehicle: the land-vehicle constraints (docs/CONFIG.md). Returns its odometer section.
Section& ReadVehicleSection(Document& doc, Section& root, ProcessingConfig* c) {
  Section& v = doc.Child(root, "vehicle");
  ReadKeys(v, c);
  if (std::abs(c->vehicle.mounting_rpy_rad.y()) > imu::DegToRad(60.0)) {
    v.Fail("mounting_rpy_deg",
           fmt::format("expected a mounting pitch within +-60 deg (the Euler angles are "
                       "singular at 90), got {}",
                       imu::RadToDeg(c->vehicle.mounting_rpy_rad.y())));
  }
  Section& odo = doc.Child(v, "odometer");
  ReadKeys(odo, c);
  ReadKeys(doc.Child(v, "still_detector"), c);
  return odo;
}

void ReadMemsgins(Document& doc, ProcessingConfig* c) {
  Section& root = doc.root();
  const long version = root.Required("memsgins", root.Integer("memsgins", 0, 1000000));
  if (version != kFormatVersion) {
    root.Fail("memsgins",
              fmt::format("expected format version {}, got {}", kFormatVersion, version));
  }

  Section& input = doc.Child(root, "input");
  if (!input.present()) root.Missing("input");
  ReadInputSection(doc, input, c);

  Section& output = doc.Child(root, "output");
  if (!output.present()) root.Missing("output");
  c->paths.output_dir = output.Required("dir", output.Path("dir", false));
  if (auto words = output.Words("formats", WordsOf(kOutputFormatWords))) {
    c->output.formats.clear();
    for (const std::string& w : *words) c->output.formats.push_back(ValueOf(kOutputFormatWords, w));
  }
  ReadKeys(output, c);

  Section& time = doc.Child(root, "time");
  ReadKeys(time, c);
  if (!(c->start_time_s < c->end_time_s)) {
    time.Fail("end_s",
              fmt::format("expected end_s > start_s ({}), got {}", c->start_time_s, c->end_time_s));
  }

  Section& init = doc.Child(root, "initial_state");
  const bool has_lat = init.Has("latitude_deg");
  init.Has("longitude_deg");
  init.Has("height_m");
  init.Has("velocity_ned_mps");
  init.Has("attitude_rpy_deg");
  if (init.present()) {
    InitialState s;
    if (auto w = init.Word("position_source", WordsOf(kPositionSourceWords))) {
      s.position_source = ValueOf(kPositionSourceWords, *w);
    }
    if (s.position_source == PositionSource::kGiven || has_lat) {
      const double lat = init.Required("latitude_deg", init.Number("latitude_deg", kLatitudeDeg));
      const double lon =
          init.Required("longitude_deg", init.Number("longitude_deg", LongitudeDeg()));
      const double h = init.Required("height_m", init.Number("height_m", kHeightM));
      s.llh = Vec3(imu::DegToRad(lat), math::WrapPi(imu::DegToRad(lon)), h);
    }
    s.v_n = init.Vector("velocity_ned_mps").value_or(Vec3::Zero());
    if (!init.IsScalarValue("attitude_rpy_deg", "auto")) {
      const std::optional<Vec3> rpy = init.Vector("attitude_rpy_deg");
      if (rpy) s.rpy_rad = DegToRadVec(*rpy);
    }
    c->initial_state = s;
  }

  // The noise block first: the sensor-error std default to it. `imu_noise: auto` starts the
  // estimation from the consumer preset's noise (pipeline/tune.h); `imu_noise.auto: true`
  // from the block's values.
  const auto nn = NonNegative();
  imu::ImuNoise& n = c->noise;
  const bool noise_preset = root.IsScalarValue("imu_noise", "auto");
  Section& noise = doc.Child(root, noise_preset ? "" : "imu_noise");
  if (noise_preset) {
    n = imu::NoiseFromModel(imu::Preset(kAutoNoisePreset));
    c->noise_auto = true;
  } else if (!noise.present()) {
    root.Missing("imu_noise");
  }
  if (!noise_preset) {
  c->noise_auto = noise.Bool("auto").value_or(false);
  n.arw = Map3(noise.Required("arw_deg_per_sqrt_h", noise.Vector("arw_deg_per_sqrt_h", nn, true)),
               imu::DegPerSqrtHourToRadPerSqrtS);
  n.vrw = Map3(noise.Required("vrw_mps_per_sqrt_h", noise.Vector("vrw_mps_per_sqrt_h", nn, true)),
               imu::MpsPerSqrtHourToMpsPerSqrtS);
  n.gyro_bias_std = DegPerHourToRadPerSVec(
      noise.Required("gyro_bias_std_deg_per_h", noise.Vector("gyro_bias_std_deg_per_h", nn, true)));
  n.accel_bias_std = MGalToMps2Vec(
      noise.Required("accel_bias_std_mgal", noise.Vector("accel_bias_std_mgal", nn, true)));
  n.gyro_scale_std =
      PpmToUnitVec(noise.Vector("gyro_scale_std_ppm", nn, true).value_or(Vec3::Zero()));
  n.accel_scale_std =
      PpmToUnitVec(noise.Vector("accel_scale_std_ppm", nn, true).value_or(Vec3::Zero()));
  n.corr_time_s = imu::HoursToSeconds(
      noise.Required("corr_time_h", noise.Number("corr_time_h", WithInfinity(Positive()))));
  n.gyro_bias_rw =
      Map3(noise.Vector("gyro_bias_rw_deg_per_h_per_sqrt_h", nn, true).value_or(Vec3::Zero()),
           imu::DegPerHourPerSqrtHourToRadPerSPerSqrtS);
  n.accel_bias_rw =
      Map3(noise.Vector("accel_bias_rw_ug_per_sqrt_h", nn, true).value_or(Vec3::Zero()),
           imu::UgPerSqrtHourToMps2PerSqrtS);
  }

  Section& std_s = doc.Child(root, "initial_std");
  InitialStd& is = c->initial_std;
  ReadKeys(std_s, c);
  is.gyro_bias_rad_per_s = n.gyro_bias_std;
  is.accel_bias_mps2 = n.accel_bias_std;
  is.gyro_scale = n.gyro_scale_std;
  is.accel_scale = n.accel_scale_std;
  if (auto v = std_s.Vector("gyro_bias_deg_per_h", nn, true)) {
    is.gyro_bias_rad_per_s = DegPerHourToRadPerSVec(*v);
  }
  if (auto v = std_s.Vector("accel_bias_mgal", nn, true)) is.accel_bias_mps2 = MGalToMps2Vec(*v);
  if (auto v = std_s.Vector("gyro_scale_ppm", nn, true)) is.gyro_scale = PpmToUnitVec(*v);
  if (auto v = std_s.Vector("accel_scale_ppm", nn, true)) is.accel_scale = PpmToUnitVec(*v);

  Section& se = doc.Child(root, "initial_sensor_errors");
  ReadKeys(se, c);

  Section& cal = doc.Child(root, "calibration");
  if (cal.present()) {
    imu::ImuErrorModel m;
    m.name = cal.String("name").value_or("calibration");
    m.gyro.bias = DegPerHourToRadPerSVec(cal.Vector("gyro_bias_deg_per_h").value_or(Vec3::Zero()));
    m.gyro.scale_factor = PpmToUnitVec(cal.Vector("gyro_scale_ppm").value_or(Vec3::Zero()));
    m.gyro.misalignment = cal.Matrix("gyro_misalignment").value_or(math::Mat3::Identity());
    m.accel.bias = MGalToMps2Vec(cal.Vector("accel_bias_mgal").value_or(Vec3::Zero()));
    m.accel.scale_factor = PpmToUnitVec(cal.Vector("accel_scale_ppm").value_or(Vec3::Zero()));
    m.accel.misalignment = cal.Matrix("accel_misalignment").value_or(math::Mat3::Identity());
    m.accel.nonlinearity = Map3(cal.Vector("accel_nonlinearity_ug_per_g2").value_or(Vec3::Zero()),
                                imu::UgPerG2ToPerMps2);
    c->calibration = m;
  }

  Section& gnss = doc.Child(root, "gnss");
  ReadKeys(gnss, c);
  c->outages.windows = gnss.Windows("outages").value_or(std::vector<OutageWindow>{});
  if (gnss.IsScalarValue("std_scale_ned", "auto")) {
    c->gnss_std_auto = true;
  } else {
    c->gnss_input.std_scale_ned = gnss.Vector("std_scale_ned", Positive()).value_or(Vec3::Ones());
  }
  Section& by_quality = doc.Child(gnss, "std_scale_by_quality");
  for (int q = 0; q < 7; ++q) {
    c->gnss_input.std_scale_by_quality[static_cast<size_t>(q)] =
        by_quality.Vector(QualityClassName(q), Positive()).value_or(Vec3::Ones());
  }
  Section& periodic = doc.Child(gnss, "periodic_outage");
  if (periodic.present()) {
    c->outages.periodic_start_s = periodic.Required("start_s", periodic.Number("start_s"));
    c->outages.periodic_duration_s =
        periodic.Required("duration_s", periodic.Number("duration_s", Positive()));
    Limits period = Positive();
    period.lo = c->outages.periodic_duration_s;
    c->outages.period_s = periodic.Required("period_s", periodic.Number("period_s", period));
  }

  Section& filter = doc.Child(root, "filter");
  ReadKeys(filter, c);
  ReadKeys(doc.Child(root, "smoother"), c);

  Section& align = doc.Child(root, "alignment");
  ReadKeys(align, c);

  // The vehicle section, and the odometer section of configurations written before it
  // moved into vehicle.odometer.
  Section* odo = &ReadVehicleSection(doc, root, c);
  Section& legacy_odo = doc.Child(root, "odometer");
  if (legacy_odo.present()) {
    if (odo->present()) {
      legacy_odo.Fail("use", "expected the odometer in section 'vehicle.odometer' only, got it "
                             "there and in the top-level 'odometer' section");
    }
    ins::OdometerModel& o = c->vehicle.odometer;
    o.use = legacy_odo.Bool("use").value_or(false);
    o.std_mps = legacy_odo.Vector("std_mps", Positive(), true).value_or(Vec3::Constant(0.1)).x();
    o.scale_std =
        imu::PpmToUnit(legacy_odo.Number("scale_std_ppm", NonNegative()).value_or(0.0));
    if (auto l = legacy_odo.Vector("lever_arm_frd_m")) c->vehicle.constraint_point_b_m = *l;
    if (auto m = legacy_odo.Vector("mounting_rpy_deg")) c->vehicle.mounting_rpy_rad = DegToRadVec(*m);
    c->warnings.push_back(fmt::format(
        "{}: the top-level 'odometer' section is read as 'vehicle.odometer' (lever arm and "
        "mounting as vehicle.lever_arm_frd_m, vehicle.mounting_rpy_deg); SaveConfig writes the "
        "new form",
        c->source_path));
    odo = &legacy_odo;
  }

  // Cross-key rules. A gnss-ins-sim folder brings its GNSS (if the simulation made any).
  const bool files = c->input_format == InputFormat::kFiles;
  if (files && c->filter.mode != FilterMode::kInsOnly && c->paths.gnss.empty()) {
    input.FailMissing("gnss_path");
  }
  if (files && c->initial_state &&
      c->initial_state->position_source == PositionSource::kFirstGnss && c->paths.gnss.empty()) {
    input.FailMissing("gnss_path");
  }
  if (c->vehicle.odometer.use && (c->imu_format || !files)) {
    odo->Fail("use",
             "expected an i2Nav IMU file with wheel-speed columns with the odometer in "
             "use, got a generic column IMU file or a gnss-ins-sim folder");
  }
  if (c->vehicle.odometer.use && c->imu_columns < 8) {
    odo->Fail("use", fmt::format("expected input.imu_columns 8 or 9 (wheel-speed columns) with "
                                "the odometer in use, got imu_columns {}",
                                c->imu_columns));
  }
}

// ---------------------------------------------------------------------------------------
// KF-GINS
// ---------------------------------------------------------------------------------------

void ReadKfGins(Document& doc, ProcessingConfig* c) {
  Section& r = doc.root();
  const auto nn = NonNegative();
  c->paths.imu = r.Required("imupath", r.Path("imupath", true));
  c->paths.gnss = r.Required("gnsspath", r.Path("gnsspath", true));
  c->paths.output_dir = r.Required("outputpath", r.Path("outputpath", false));
  c->imu_columns = static_cast<int>(r.Integer("imudatalen", 7, 9).value_or(7));
  c->imu_rate_hz = r.Required("imudatarate", r.Number("imudatarate", Between(1e-3, 1e5)));
  c->start_time_s = r.Number("starttime").value_or(-kInf);
  const double end = r.Number("endtime").value_or(-1.0);
  c->end_time_s = end < 0.0 ? kInf : end;  // -1: to the end of the IMU file
  if (!(c->start_time_s < c->end_time_s)) {
    r.Fail("endtime",
           fmt::format("expected endtime > starttime ({}) or -1, got {}", c->start_time_s, end));
  }

  InitialState s;
  const Vec3 pos = r.Required("initpos", r.Vector("initpos"));
  if (!(pos.x() >= -90.0 && pos.x() <= 90.0)) {
    r.Fail("initpos", fmt::format("expected latitude in [-90, 90] deg, got {}", pos.x()));
  }
  if (!(pos.y() >= -180.0 && pos.y() < 360.0)) {
    r.Fail("initpos", fmt::format("expected longitude in [-180, 360) deg, got {}", pos.y()));
  }
  s.llh = Vec3(imu::DegToRad(pos.x()), math::WrapPi(imu::DegToRad(pos.y())), pos.z());
  s.v_n = r.Required("initvel", r.Vector("initvel"));
  if (auto att = r.Vector("initatt")) s.rpy_rad = DegToRadVec(*att);
  c->initial_state = s;

  SensorErrorValues& e = c->initial_sensor_errors;
  e.gyro_bias_rad_per_s = DegPerHourToRadPerSVec(r.Vector("initgyrbias").value_or(Vec3::Zero()));
  e.accel_bias_mps2 = MGalToMps2Vec(r.Vector("initaccbias").value_or(Vec3::Zero()));
  e.gyro_scale = PpmToUnitVec(r.Vector("initgyrscale").value_or(Vec3::Zero()));
  e.accel_scale = PpmToUnitVec(r.Vector("initaccscale").value_or(Vec3::Zero()));

  Section& noise = doc.Child(r, "imunoise");
  if (!noise.present()) r.Missing("imunoise");
  imu::ImuNoise& n = c->noise;
  n.arw =
      Map3(noise.Required("arw", noise.Vector("arw", nn, true)), imu::DegPerSqrtHourToRadPerSqrtS);
  n.vrw =
      Map3(noise.Required("vrw", noise.Vector("vrw", nn, true)), imu::MpsPerSqrtHourToMpsPerSqrtS);
  n.gyro_bias_std =
      DegPerHourToRadPerSVec(noise.Required("gbstd", noise.Vector("gbstd", nn, true)));
  n.accel_bias_std = MGalToMps2Vec(noise.Required("abstd", noise.Vector("abstd", nn, true)));
  n.gyro_scale_std = PpmToUnitVec(noise.Required("gsstd", noise.Vector("gsstd", nn, true)));
  n.accel_scale_std = PpmToUnitVec(noise.Required("asstd", noise.Vector("asstd", nn, true)));
  n.corr_time_s = imu::HoursToSeconds(
      noise.Required("corrtime", noise.Number("corrtime", WithInfinity(Positive()))));

  InitialStd& is = c->initial_std;
  is.position_ned_m = r.Required("initposstd", r.Vector("initposstd", nn));
  is.velocity_ned_mps = r.Required("initvelstd", r.Vector("initvelstd", nn));
  is.attitude_ned_rad = DegToRadVec(r.Required("initattstd", r.Vector("initattstd", nn)));
  is.gyro_bias_rad_per_s = n.gyro_bias_std;
  is.accel_bias_mps2 = n.accel_bias_std;
  is.gyro_scale = n.gyro_scale_std;
  is.accel_scale = n.accel_scale_std;
  if (auto v = r.Vector("initbgstd", nn)) is.gyro_bias_rad_per_s = DegPerHourToRadPerSVec(*v);
  if (auto v = r.Vector("initbastd", nn)) is.accel_bias_mps2 = MGalToMps2Vec(*v);
  if (auto v = r.Vector("initsgstd", nn)) is.gyro_scale = PpmToUnitVec(*v);
  if (auto v = r.Vector("initsastd", nn)) is.accel_scale = PpmToUnitVec(*v);

  c->lever_arm_b_m = r.Vector("antlever").value_or(Vec3::Zero());

  // What KF-GINS does: 21 states (biases and scale factors), first-order transition matrix,
  // covariance propagated at every IMU sample, no gate.
  c->filter.mode = FilterMode::kGnssCompensated;
  c->filter.estimate_scale_factors = true;
  c->filter.discretization = Discretization::kRectangular;
  c->filter.covariance_interval_s = 0.0;
  c->gnss_model.gating_probability = 0.0;
}

// ---------------------------------------------------------------------------------------
// OB_GINS
// ---------------------------------------------------------------------------------------

void ReadObGins(Document& doc, ProcessingConfig* c) {
  Section& r = doc.root();
  const auto nn = NonNegative();
  c->paths.imu = r.Required("imufile", r.Path("imufile", true));
  c->paths.gnss = r.Required("gnssfile", r.Path("gnssfile", true));
  c->paths.output_dir = r.Required("outputpath", r.Path("outputpath", false));
  c->smoother.sliding_window_nodes =
      static_cast<int>(r.Integer("windows", 1, 100000000).value_or(0));
  c->start_time_s = r.Number("starttime").value_or(-kInf);
  const double end = r.Number("endtime", WithInfinity({})).value_or(kInf);
  c->end_time_s = end < 0.0 ? kInf : end;  // -1 as in KF-GINS: to the end
  if (!(c->start_time_s < c->end_time_s)) {
    r.Fail("endtime",
           fmt::format("expected endtime > starttime ({}) or -1, got {}", c->start_time_s, end));
  }
  c->smoother.max_iterations =
      static_cast<int>(r.Integer("num_iterations", 1, 100000).value_or(50));
  c->smoother.outlier_culling = r.Bool("is_outlier_culling").value_or(false);

  InitialState s;
  s.position_source = PositionSource::kFirstGnss;
  s.v_n = r.Vector("initvel").value_or(Vec3::Zero());
  if (auto att = r.Vector("initatt")) s.rpy_rad = DegToRadVec(*att);
  c->initial_state = s;
  c->initial_sensor_errors.gyro_bias_rad_per_s =
      DegPerHourToRadPerSVec(r.Vector("initgb").value_or(Vec3::Zero()));
  c->initial_sensor_errors.accel_bias_mps2 =
      MGalToMps2Vec(r.Vector("initab").value_or(Vec3::Zero()));

  c->imu_columns = static_cast<int>(r.Integer("imudatalen", 7, 9).value_or(7));
  c->imu_rate_hz = r.Required("imudatarate", r.Number("imudatarate", Between(1e-3, 1e5)));
  c->smoother.earth_rotation = r.Bool("isearth").value_or(true);
  c->lever_arm_b_m = r.Vector("antlever").value_or(Vec3::Zero());

  // OB_GINS's odometer is a vehicle-frame velocity measurement: the wheel speed forward and
  // zero across and up, with the std of each (its `std`): odometer plus NHC here.
  VehicleSettings& veh = c->vehicle;
  veh.constraint_point_b_m = r.Vector("odolever").value_or(Vec3::Zero());
  veh.mounting_rpy_rad = DegToRadVec(r.Vector("bodyangle").value_or(Vec3::Zero()));
  Section& odo = doc.Child(r, "odometer");
  ins::OdometerModel& o = veh.odometer;
  o.use = odo.Bool("isuseodo").value_or(false);
  const Vec3 odo_std = odo.Vector("std", Positive(), true).value_or(Vec3::Constant(o.std_mps));
  o.std_mps = odo_std.x();
  o.scale_std = imu::PpmToUnit(odo.Number("srw", nn).value_or(0.0));
  if (o.use) {
    veh.non_holonomic = true;
    veh.nhc_lateral_std_mps = odo_std.y();
    veh.nhc_vertical_std_mps = odo_std.z();
  }
  if (o.use && c->imu_columns < 8) {
    odo.Fail("isuseodo", fmt::format("expected imudatalen 8 or 9 (wheel-speed columns) with "
                                     "the odometer in use, got imudatalen {}",
                                     c->imu_columns));
  }

  Section& model = doc.Child(r, "imumodel");
  if (!model.present()) r.Missing("imumodel");
  imu::ImuNoise& n = c->noise;
  n.arw =
      Map3(model.Required("arw", model.Vector("arw", nn, true)), imu::DegPerSqrtHourToRadPerSqrtS);
  n.vrw =
      Map3(model.Required("vrw", model.Vector("vrw", nn, true)), imu::MpsPerSqrtHourToMpsPerSqrtS);
  n.gyro_bias_std =
      DegPerHourToRadPerSVec(model.Required("gbstd", model.Vector("gbstd", nn, true)));
  n.accel_bias_std = MGalToMps2Vec(model.Required("abstd", model.Vector("abstd", nn, true)));
  n.corr_time_s = imu::HoursToSeconds(
      model.Required("corrtime", model.Number("corrtime", WithInfinity(Positive()))));
  c->initial_std.gyro_bias_rad_per_s = n.gyro_bias_std;
  c->initial_std.accel_bias_mps2 = n.accel_bias_std;

  const bool use_outage = r.Bool("isuseoutage").value_or(false);
  const std::optional<double> outage_time = r.Number("outagetime");
  const std::optional<double> outage_len = r.Number("outagelen", nn);
  const std::optional<double> outage_period = r.Number("outageperiod", nn);
  if (use_outage) {
    c->outages.periodic_start_s = r.Required("outagetime", outage_time);
    c->outages.periodic_duration_s = r.Required("outagelen", outage_len);
    c->outages.period_s = r.Required("outageperiod", outage_period);
    if (!(c->outages.periodic_duration_s > 0.0)) {
      r.Fail("outagelen", "expected an outage length > 0 s with isuseoutage true, got 0");
    }
    if (!(c->outages.period_s >= c->outages.periodic_duration_s)) {
      r.Fail("outageperiod", fmt::format("expected an outage period >= outagelen ({} s), got {}",
                                         c->outages.periodic_duration_s, c->outages.period_s));
    }
  }
  c->gnss_threshold_m = r.Number("gnssthreshold", WithInfinity(Positive())).value_or(kInf);

  // What OB_GINS does: Huber loss of scale 1 on the GNSS factors; no scale-factor states.
  c->gnss_model.loss.loss = RobustLoss::kHuber;
  c->gnss_model.loss.scale_sigma = 1.0;
  c->filter.estimate_scale_factors = false;
}

ConfigKind DetectKind(const std::string& path, const YAML::Node& root) {
  if (!root.IsMap()) {
    const YAML::Mark m = root.Mark();
    throw InputError(path, m.is_null() ? 0 : m.line + 1,
                     "expected a YAML map of configuration keys, got " +
                         std::string(root.IsSequence() ? "a sequence"
                                     : root.IsScalar() ? "a scalar"
                                                       : "an empty document"));
  }
  const YAML::Node& r = root;
  if (r["memsgins"]) return ConfigKind::kMemsgins;
  if (r["imupath"] || r["gnsspath"] || r["imunoise"]) return ConfigKind::kKfGins;
  if (r["imufile"] || r["gnssfile"] || r["imumodel"]) return ConfigKind::kObGins;
  throw InputError(path, 1,
                   "expected a memsgins configuration (a top-level 'memsgins: 1' key), a "
                   "KF-GINS configuration (imupath, gnsspath, imunoise, ...) or an OB_GINS "
                   "configuration (imufile, gnssfile, imumodel, ...), got none of their keys");
}

// ---------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------

std::string Num(double x) { return internal::NumberText(x); }

template <typename F>
std::string Seq(const Vec3& v, F to_file) {
  return fmt::format("[{}, {}, {}]", Num(to_file(v.x())), Num(to_file(v.y())), Num(to_file(v.z())));
}
std::string Seq(const Vec3& v) {
  return Seq(v, [](double x) { return x; });
}
std::string MatrixText(const math::Mat3& m) {
  return fmt::format("[{}, {}, {}]", Seq(m.row(0).transpose()), Seq(m.row(1).transpose()),
                     Seq(m.row(2).transpose()));
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out.push_back('\\');
    out.push_back(ch);
  }
  out.push_back('"');
  return out;
}

// A path as written into a configuration in folder: relative when inside it.
std::string PathText(const std::string& p, const fs::path& folder) {
  if (p.empty()) return "";
  const fs::path abs = fs::absolute(p).lexically_normal();
  const fs::path rel = abs.lexically_relative(folder);
  if (!rel.empty() && *rel.begin() != "..") return Quote(rel.string());
  return Quote(abs.string());
}

}  // namespace

const char* QualityClassName(int q) {
  static const char* kNames[7] = {"unknown", "fixed", "float", "sbas", "dgps", "single", "ppp"};
  return q >= 0 && q < 7 ? kNames[q] : "unknown";
}

const char* ToString(ConfigKind kind) {
  switch (kind) {
    case ConfigKind::kMemsgins:
      return "memsgins";
    case ConfigKind::kKfGins:
      return "KF-GINS";
    case ConfigKind::kObGins:
      return "OB_GINS";
  }
  return "?";
}
const char* ToString(FilterMode mode) { return WordOf(internal::kFilterModeWords, mode); }
const char* ToString(Discretization d) { return WordOf(internal::kDiscretizationWords, d); }
const char* ToString(RobustLoss loss) { return WordOf(internal::kRobustLossWords, loss); }
const char* ToString(SmootherInit init) { return WordOf(internal::kSmootherInitWords, init); }
const char* ToString(InputFormat f) {
  return WordOf(internal::kInputFormatWords, f);
}
const char* ToString(GnssFormat f) { return GnssFormatWord(f); }
const char* ToString(OutputFormat f) { return WordOf(kOutputFormatWords, f); }

std::vector<std::string> VehiclePresetNames() { return {"car", "none"}; }

void ApplyVehiclePreset(const std::string& name, ProcessingConfig* c) {
  VehicleSettings& v = c->vehicle;
  if (name == "car") {
    v.zero_velocity = true;
    v.zero_angular_rate = true;
    v.non_holonomic = true;
    v.estimate_mounting = true;
  } else if (name == "none") {
    v.zero_velocity = false;
    v.zero_angular_rate = false;
    v.non_holonomic = false;
    v.estimate_mounting = false;
    v.odometer.use = false;
  } else {
    std::string list;
    for (const std::string& n : VehiclePresetNames()) list += (list.empty() ? "" : ", ") + n;
    throw Error(fmt::format("unknown vehicle preset '{}': expected one of {}", name, list));
  }
}

ProcessingConfig LoadConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the configuration file for reading");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.is_null() ? 0 : e.mark.line + 1,
                     fmt::format("expected valid YAML: {}", e.msg));
  }
  ProcessingConfig c;
  c.source_path = path;
  ConfigContext ctx;
  ctx.path = path;
  std::error_code ec;
  const fs::path folder = fs::absolute(fs::path(path), ec).parent_path();
  ctx.folder = folder.string();
  ctx.warnings = &c.warnings;
  ctx.kind = DetectKind(path, root);
  c.kind = ctx.kind;
  internal::CheckDuplicateKeys(ctx, root);
  Document doc(&ctx, root);
  try {
    switch (c.kind) {
      case ConfigKind::kMemsgins:
        ReadMemsgins(doc, &c);
        break;
      case ConfigKind::kKfGins:
        ReadKfGins(doc, &c);
        break;
      case ConfigKind::kObGins:
        ReadObGins(doc, &c);
        break;
    }
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.is_null() ? 0 : e.mark.line + 1,
                     fmt::format("unexpected YAML structure: {}", e.msg));
  } catch (const Error&) {
    // A later check may have tripped over a value left at zero by a missing key: the missing
    // key is the error to report.
    internal::ReportMissing(ctx);
    throw;
  }
  internal::ReportMissing(ctx);
  doc.CheckUnknown();
  return c;
}

void SaveConfig(const ProcessingConfig& c, const std::string& path) {
  const fs::path folder = fs::absolute(fs::path(path)).parent_path().lexically_normal();
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  const auto deg = [](double x) { return imu::RadToDeg(x); };
  const auto deg_h = [](double x) { return imu::RadPerSToDegPerHour(x); };
  const auto mgal = [](double x) { return imu::Mps2ToMGal(x); };
  const auto ppm = [](double x) { return imu::UnitToPpm(x); };

  fmt::format_to(out, "# memsgins processing configuration (docs/CONFIG.md).\n");
  fmt::format_to(out, "# Relative paths are relative to this file's folder.\n");
  fmt::format_to(out, "memsgins: {}\n\n", kFormatVersion);

  fmt::format_to(out, "input:\n");
  fmt::format_to(out, "  format: {}\n", ToString(c.input_format));
  fmt::format_to(out, "  imu_rate_hz: {}\n", Num(c.imu_rate_hz));
  fmt::format_to(out, "  imu_max_gap_s: {}\n", Num(c.imu_max_gap_s));
  if (c.input_format == InputFormat::kGnssInsSim) {
    fmt::format_to(out, "  folder: {}\n", PathText(c.paths.gnss_ins_sim_dir, folder));
    fmt::format_to(out, "  run: {}\n", c.gnss_ins_sim.run);
    fmt::format_to(out, "  gnss_std_ned_m: {}\n", Seq(c.gnss_ins_sim.gnss_std_ned_m));
    fmt::format_to(out, "  time_offset_s: {}\n", Num(c.gnss_ins_sim.time_offset_s));
  } else {
    fmt::format_to(out, "  imu_path: {}\n", PathText(c.paths.imu, folder));
    if (c.imu_format) {
      const ImuColumnFormat& f = *c.imu_format;
      fmt::format_to(out, "  imu_format:\n");
      fmt::format_to(out, "    header_lines: {}\n", f.header_lines);
      fmt::format_to(out, "    time_column: {}\n", f.time_column);
      fmt::format_to(out, "    time: {}\n", ToString(f.time_system));
      if (f.time_system == ImuTimeSystem::kGpsWeekSow) {
        fmt::format_to(out, "    week_column: {}\n", f.week_column);
      }
      if (f.time_system == ImuTimeSystem::kUnixUtc) {
        fmt::format_to(out, "    leap_seconds: {}\n", Num(f.leap_seconds));
      }
      fmt::format_to(out, "    time_offset_s: {}\n", Num(f.time_offset_s));
      fmt::format_to(out, "    gyro_columns: [{}, {}, {}]\n", f.gyro_columns[0], f.gyro_columns[1],
                     f.gyro_columns[2]);
      fmt::format_to(out, "    accel_columns: [{}, {}, {}]\n", f.accel_columns[0],
                     f.accel_columns[1], f.accel_columns[2]);
      fmt::format_to(out, "    gyro_unit: {}\n", ToString(f.gyro_unit));
      fmt::format_to(out, "    accel_unit: {}\n", ToString(f.accel_unit));
      fmt::format_to(out, "    r_body_sensor: {}\n", MatrixText(f.R_body_sensor));
    } else {
      fmt::format_to(out, "  imu_columns: {}\n", c.imu_columns);
      fmt::format_to(out, "  imu_data: {}\n", c.imu_input_is_rates ? "rates" : "increments");
    }
    if (!c.paths.gnss.empty()) {
      fmt::format_to(out, "  gnss_path: {}\n", PathText(c.paths.gnss, folder));
      fmt::format_to(out, "  gnss_format: {}\n", ToString(c.gnss_input.format));
      if (c.gnss_input.format == GnssFormat::kRtklibPos) {
        if (!c.gnss_input.quality.empty()) {
          std::string q;
          for (int v : c.gnss_input.quality) q += fmt::format("{}{}", q.empty() ? "" : ", ", v);
          fmt::format_to(out, "  gnss_quality: [{}]\n", q);
        }
        std::string m;
        for (size_t k = 1; k < 7; ++k) {
          m += fmt::format("{}{}", k == 1 ? "" : ", ", Num(c.gnss_input.min_std_m[k]));
        }
        fmt::format_to(out, "  gnss_min_std_m: [{}]\n", m);
        fmt::format_to(out, "  gnss_leap_seconds: {}\n", Num(c.gnss_input.leap_seconds));
        if (c.gnss_input.velocity_std_ned_mps) {
          fmt::format_to(out, "  gnss_velocity_std_mps: {}\n",
                         Seq(*c.gnss_input.velocity_std_ned_mps));
        }
      }
    }
  }
  if (!c.paths.truth_nav.empty()) {
    fmt::format_to(out, "  truth_nav_path: {}\n", PathText(c.paths.truth_nav, folder));
  }
  if (!c.paths.truth_imu_errors.empty()) {
    fmt::format_to(out, "  truth_imu_errors_path: {}\n",
                   PathText(c.paths.truth_imu_errors, folder));
  }
  fmt::format_to(out, "\noutput:\n  dir: {}\n", PathText(c.paths.output_dir, folder));
  {
    std::string f;
    for (OutputFormat o : c.output.formats)
      f += fmt::format("{}{}", f.empty() ? "" : ", ", ToString(o));
    fmt::format_to(out, "  formats: [{}]\n", f);
  }
  WriteKeys(c, "output", 2, &b);
  fmt::format_to(out, "\ntime:\n");
  WriteKeys(c, "time", 2, &b);
  b.push_back('\n');

  if (c.initial_state) {
    const InitialState& s = *c.initial_state;
    fmt::format_to(out, "initial_state:\n");
    fmt::format_to(out, "  position_source: {}\n", WordOf(kPositionSourceWords, s.position_source));
    if (s.position_source == PositionSource::kGiven) {
      fmt::format_to(out, "  latitude_deg: {}\n  longitude_deg: {}\n  height_m: {}\n",
                     Num(deg(s.llh.x())), Num(deg(s.llh.y())), Num(s.llh.z()));
    }
    fmt::format_to(out, "  velocity_ned_mps: {}\n", Seq(s.v_n));
    fmt::format_to(out, "  attitude_rpy_deg: {}\n\n", s.rpy_rad ? Seq(*s.rpy_rad, deg) : "auto");
  }

  const InitialStd& is = c.initial_std;
  fmt::format_to(out, "initial_std:\n");
  WriteKeys(c, "initial_std", 2, &b);
  fmt::format_to(out, "  gyro_bias_deg_per_h: {}\n", Seq(is.gyro_bias_rad_per_s, deg_h));
  fmt::format_to(out, "  accel_bias_mgal: {}\n", Seq(is.accel_bias_mps2, mgal));
  fmt::format_to(out, "  gyro_scale_ppm: {}\n", Seq(is.gyro_scale, ppm));
  fmt::format_to(out, "  accel_scale_ppm: {}\n\n", Seq(is.accel_scale, ppm));

  fmt::format_to(out, "initial_sensor_errors:\n");
  WriteKeys(c, "initial_sensor_errors", 2, &b);
  b.push_back('\n');

  const imu::ImuNoise& n = c.noise;
  fmt::format_to(out, "imu_noise:\n");
  if (c.noise_auto) fmt::format_to(out, "  auto: true\n");
  fmt::format_to(out, "  arw_deg_per_sqrt_h: {}\n", Seq(n.arw, imu::RadPerSqrtSToDegPerSqrtHour));
  fmt::format_to(out, "  vrw_mps_per_sqrt_h: {}\n", Seq(n.vrw, imu::MpsPerSqrtSToMpsPerSqrtHour));
  fmt::format_to(out, "  gyro_bias_std_deg_per_h: {}\n", Seq(n.gyro_bias_std, deg_h));
  fmt::format_to(out, "  accel_bias_std_mgal: {}\n", Seq(n.accel_bias_std, mgal));
  fmt::format_to(out, "  gyro_scale_std_ppm: {}\n", Seq(n.gyro_scale_std, ppm));
  fmt::format_to(out, "  accel_scale_std_ppm: {}\n", Seq(n.accel_scale_std, ppm));
  fmt::format_to(out, "  corr_time_h: {}\n", Num(imu::SecondsToHours(n.corr_time_s)));
  fmt::format_to(out, "  gyro_bias_rw_deg_per_h_per_sqrt_h: {}\n",
                 Seq(n.gyro_bias_rw, imu::RadPerSPerSqrtSToDegPerHourPerSqrtHour));
  fmt::format_to(out, "  accel_bias_rw_ug_per_sqrt_h: {}\n\n",
                 Seq(n.accel_bias_rw, imu::Mps2PerSqrtSToUgPerSqrtHour));

  if (c.calibration) {
    const imu::ImuErrorModel& m = *c.calibration;
    fmt::format_to(out, "calibration:\n");
    fmt::format_to(out, "  name: {}\n", Quote(m.name.empty() ? "calibration" : m.name));
    fmt::format_to(out, "  gyro_bias_deg_per_h: {}\n", Seq(m.gyro.bias, deg_h));
    fmt::format_to(out, "  gyro_scale_ppm: {}\n", Seq(m.gyro.scale_factor, ppm));
    fmt::format_to(out, "  gyro_misalignment: {}\n", MatrixText(m.gyro.misalignment));
    fmt::format_to(out, "  accel_bias_mgal: {}\n", Seq(m.accel.bias, mgal));
    fmt::format_to(out, "  accel_scale_ppm: {}\n", Seq(m.accel.scale_factor, ppm));
    fmt::format_to(out, "  accel_misalignment: {}\n", MatrixText(m.accel.misalignment));
    fmt::format_to(out, "  accel_nonlinearity_ug_per_g2: {}\n\n",
                   Seq(m.accel.nonlinearity, imu::PerMps2ToUgPerG2));
  }

  fmt::format_to(out, "gnss:\n");
  WriteKeys(c, "gnss", 2, &b);
  fmt::format_to(out, "  std_scale_ned: {}\n",
                 c.gnss_std_auto ? std::string("auto") : Seq(c.gnss_input.std_scale_ned));
  {
    std::string q;
    for (int k = 0; k < 7; ++k) {
      const Vec3& f = c.gnss_input.std_scale_by_quality[static_cast<size_t>(k)];
      if (f != Vec3::Ones()) q += fmt::format("    {}: {}\n", QualityClassName(k), Seq(f));
    }
    if (!q.empty()) fmt::format_to(out, "  std_scale_by_quality:\n{}", q);
  }
  fmt::format_to(out, "  outages: [");
  for (size_t i = 0; i < c.outages.windows.size(); ++i) {
    fmt::format_to(out, "{}[{}, {}]", i ? ", " : "", Num(c.outages.windows[i].start_s),
                   Num(c.outages.windows[i].end_s));
  }
  fmt::format_to(out, "]\n");
  if (c.outages.period_s > 0.0) {
    fmt::format_to(out,
                   "  periodic_outage:\n    start_s: {}\n    duration_s: {}\n"
                   "    period_s: {}\n",
                   Num(c.outages.periodic_start_s), Num(c.outages.periodic_duration_s),
                   Num(c.outages.period_s));
  }
  b.push_back('\n');

  for (const char* section : {"filter", "smoother"}) {
    fmt::format_to(out, "{}:\n", section);
    WriteKeys(c, section, 2, &b);
    b.push_back('\n');
  }
  fmt::format_to(out, "vehicle:\n");
  WriteKeys(c, "vehicle", 2, &b);
  fmt::format_to(out, "  odometer:\n");
  WriteKeys(c, "vehicle.odometer", 4, &b);
  fmt::format_to(out, "  still_detector:\n");
  WriteKeys(c, "vehicle.still_detector", 4, &b);
  fmt::format_to(out, "\nalignment:\n");
  WriteKeys(c, "alignment", 2, &b);

  WriteFileAtomically(path, std::string_view(b.data(), b.size()));
}

}  // namespace memsgins::io

#include "memsgins/sim/scenario.h"

#include "memsgins/io/suggest.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/imu/presets.h"
#include "memsgins/imu/random.h"
#include "memsgins/imu/units.h"
#include "memsgins/ins/vehicle_frame.h"
#include "memsgins/io/gnss_file.h"
#include "memsgins/io/imu_file.h"
#include "memsgins/io/nav_file.h"
#include "memsgins/sim/motion_csv.h"

namespace memsgins::sim {
namespace {

namespace fs = std::filesystem;
using math::kDegToRad;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Stream ids of the three random sources (scenario.h).
constexpr std::uint64_t kImuStream = 1;
constexpr std::uint64_t kGnssStream = 2;
constexpr std::uint64_t kInitialStream = 3;
constexpr std::uint64_t kOdometerStream = 4;

long LineOf(const YAML::Node& n) { return n.IsDefined() ? n.Mark().line + 1 : 0; }

// A map key as written: its text when it is a plain scalar; otherwise (a sequence or a map
// used as a key, `[preset]: x`, `{}: 1`, or an empty key) its flow-style YAML, for messages.
bool IsWordKey(const YAML::Node& key) { return key.IsScalar(); }
std::string KeyText(const YAML::Node& key) {
  if (key.IsScalar()) return key.Scalar();
  if (!key.IsDefined() || key.IsNull()) return "(empty)";
  YAML::Emitter e;
  e << YAML::Flow << key;
  return e.good() ? std::string(e.c_str()) : std::string("?");
}
std::string KeyKind(const YAML::Node& key) {
  if (key.IsSequence()) return "a sequence";
  if (key.IsMap()) return "a map";
  return "an empty key";
}

// Typed access to one YAML map with file:line messages. Every key read is registered;
// Finish() rejects the keys nobody asked for, listing the valid ones.
class Map {
 public:
  Map(const YAML::Node& node, const std::string& path, std::string name)
      : node_(node), path_(path), name_(std::move(name)) {
    if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
      Fail(node_, "expected a map of keys");
    }
  }

  bool Present() const { return node_.IsDefined() && node_.IsMap(); }
  long Line() const { return LineOf(node_); }
  const std::string& path() const { return path_; }

  bool Has(const std::string& key) {
    known_.insert(key);
    if (!Present()) return false;
    const YAML::Node v = node_[key];
    return v.IsDefined() && !v.IsNull();
  }
  YAML::Node Raw(const std::string& key) {
    known_.insert(key);
    return Present() ? node_[key] : YAML::Node();
  }
  Map Child(const std::string& key) { return Map(Raw(key), path_, Dotted(key)); }

  std::optional<double> Number(const std::string& key, double lo = -kInf, double hi = kInf,
                               bool lo_open = false, bool allow_inf = false) {
    if (!Has(key)) return std::nullopt;
    const YAML::Node v = node_[key];
    const double x = ToNumber(v, key);
    if ((!std::isfinite(x) && !allow_inf) || std::isnan(x) || x < lo || x > hi ||
        (lo_open && x == lo)) {
      Fail(v, Dotted(key) + ": expected a number in " + (lo_open ? "(" : "[") + Fmt(lo) + ", " +
                  Fmt(hi) + "]: got '" + Scalar(v) + "'");
    }
    return x;
  }
  double NumberOr(const std::string& key, double def, double lo = -kInf, double hi = kInf,
                  bool lo_open = false) {
    return Number(key, lo, hi, lo_open).value_or(def);
  }
  double Required(const std::string& key, double lo = -kInf, double hi = kInf,
                  bool lo_open = false) {
    auto x = Number(key, lo, hi, lo_open);
    if (!x) Fail(node_, Dotted(key) + ": missing (a number is required)" + UnknownNote({key}));
    return *x;
  }
  // A sequence of 3 numbers, or one number for all three when allow_scalar.
  std::optional<Vec3> Vector(const std::string& key, bool allow_scalar, double lo = -kInf,
                             double hi = kInf) {
    if (!Has(key)) return std::nullopt;
    const YAML::Node v = node_[key];
    Vec3 out;
    if (v.IsScalar() && allow_scalar) {
      out = Vec3::Constant(ToNumber(v, key));
    } else if (v.IsSequence() && v.size() == 3) {
      for (int i = 0; i < 3; ++i) out[i] = ToNumber(v[i], key);
    } else {
      Fail(v, Dotted(key) + ": expected a list of 3 numbers" +
                  (allow_scalar ? std::string(" (or one number for all axes)") : ""));
    }
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(out[i]) || out[i] < lo || out[i] > hi) {
        Fail(v, Dotted(key) + ": expected finite values in [" + Fmt(lo) + ", " + Fmt(hi) + "]");
      }
    }
    return out;
  }
  std::optional<std::string> String(const std::string& key) {
    if (!Has(key)) return std::nullopt;
    const YAML::Node v = node_[key];
    if (!v.IsScalar()) Fail(v, Dotted(key) + ": expected a string");
    return v.Scalar();
  }
  std::optional<std::string> Word(const std::string& key, const std::vector<std::string>& valid) {
    if (!Has(key)) return std::nullopt;
    const YAML::Node v = node_[key];
    std::string list;
    for (const std::string& w : valid) {
      if (v.IsScalar() && v.Scalar() == w) return w;
      list += (list.empty() ? "" : ", ") + w;
    }
    Fail(v, Dotted(key) + ": expected one of " + list + ": got '" + Scalar(v) + "'");
  }
  std::optional<bool> Bool(const std::string& key) {
    if (!Has(key)) return std::nullopt;
    const YAML::Node v = node_[key];
    bool b = false;
    if (!v.IsScalar() || !YAML::convert<bool>::decode(v, b)) {
      Fail(v, Dotted(key) + ": expected true or false: got '" + Scalar(v) + "'");
    }
    return b;
  }
  std::optional<long> Integer(const std::string& key, long lo, long hi) {
    auto x = Number(key, static_cast<double>(lo), static_cast<double>(hi));
    if (!x) return std::nullopt;
    if (*x != std::floor(*x)) Fail(node_[key], Dotted(key) + ": expected an integer");
    return static_cast<long>(*x);
  }

  // Exactly one of the keys present (returns it), or none when !required.
  std::optional<std::string> OneOf(const std::vector<std::string>& keys, bool required) {
    std::optional<std::string> found;
    std::string list;
    for (const std::string& k : keys) {
      list += (list.empty() ? "" : ", ") + k;
      if (Has(k)) {
        if (found) Fail(node_, name_ + ": give only one of " + list + "...");
        found = k;
      }
    }
    if (!found && required) {
      Fail(node_, (name_.empty() ? "" : name_ + ": ") + "needs one of " + list + UnknownNote(keys));
    }
    return found;
  }

  void Finish() const {
    if (!Present()) return;
    for (const auto& kv : node_) {
      if (!IsWordKey(kv.first)) {
        // `[preset]: x` is usually a key written in brackets by mistake.
        std::string near;
        if (kv.first.IsSequence() && kv.first.size() == 1 && kv.first[0].IsScalar()) {
          near = io::NearestKey(kv.first[0].Scalar(),
                                std::vector<std::string>(known_.begin(), known_.end()));
        }
        Fail(kv.first, (name_.empty() ? std::string("top level") : "'" + name_ + "'") +
                           ": expected a key that is a word, got " + KeyKind(kv.first) +
                           " used as a key: '" + KeyText(kv.first) + "'" +
                           (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
      const std::string key = kv.first.Scalar();
      if (known_.count(key)) continue;
      std::string valid;
      for (const std::string& k : known_) valid += (valid.empty() ? "" : ", ") + k;
      const std::string near =
          io::NearestKey(key, std::vector<std::string>(known_.begin(), known_.end()));
      Fail(kv.first, "unknown key '" + Dotted(key) + "'" +
                         (near.empty() ? "" : "; did you mean '" + near + "'?") +
                         " (valid here: " + valid + ")");
    }
  }

  // "; unknown key 'x': did you mean 'y'?" for a key not asked for so far that is near one
  // of the missing keys (a misspelt key is the usual reason for a missing one).
  std::string UnknownNote(const std::vector<std::string>& missing) const {
    std::string note;
    if (!Present()) return note;
    for (const auto& kv : node_) {
      if (!IsWordKey(kv.first)) continue;  // Finish() names it
      const std::string key = kv.first.Scalar();
      if (known_.count(key)) continue;
      const std::string near = io::NearestKey(key, missing);
      if (!near.empty()) {
        note += "; unknown key '" + Dotted(key) + "': did you mean '" + near + "'?";
      }
    }
    return note;
  }

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& what) const {
    throw InputError(path_, LineOf(at) > 0 ? LineOf(at) : Line(), what);
  }
  std::string Dotted(const std::string& key) const {
    return name_.empty() ? key : name_ + "." + key;
  }

 private:
  static std::string Scalar(const YAML::Node& v) { return v.IsScalar() ? v.Scalar() : "?"; }
  static std::string Fmt(double x) {
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    std::ostringstream s;
    s << x;
    return s.str();
  }
  double ToNumber(const YAML::Node& v, const std::string& key) const {
    double x = 0.0;
    if (!v.IsScalar() || !YAML::convert<double>::decode(v, x)) {
      Fail(v, Dotted(key) + ": expected a number: got '" + Scalar(v) + "'");
    }
    return x;
  }

  YAML::Node node_;
  std::string path_;
  std::string name_;
  std::set<std::string> known_;
};

// ---- Trajectory segments ----

struct SegmentContext {
  MotionBuilder* builder;
  double transition_s;
};

void CheckPitch(const Map& m, const YAML::Node& at, double pitch_rad) {
  if (std::abs(pitch_rad) >= 85.0 * kDegToRad) {
    m.Fail(at, "the pitch would reach 85 deg or more (Euler-angle singularity)");
  }
}

void ParseSegments(const YAML::Node& list, const std::string& path, SegmentContext& ctx, int depth);

void ParseSegment(const YAML::Node& item, const std::string& path, SegmentContext& ctx, int depth) {
  if (!item.IsMap() || item.size() != 1) {
    throw InputError(path, LineOf(item),
                     "trajectory segment: expected one map entry 'type: {parameters}' (types: "
                     "static, cruise, accelerate, decelerate, turn, coordinated_turn, climb, "
                     "descend, roll, figure_eight, command, repeat)");
  }
  if (!IsWordKey(item.begin()->first)) {
    throw InputError(path, LineOf(item.begin()->first),
                     "trajectory segment: expected a segment type (a word: static, cruise, "
                     "accelerate, decelerate, turn, coordinated_turn, climb, descend, roll, "
                     "figure_eight, command, repeat), got " +
                         KeyKind(item.begin()->first) + " used as a key: '" +
                         KeyText(item.begin()->first) + "'");
  }
  const std::string type = item.begin()->first.Scalar();
  const YAML::Node params = item.begin()->second;
  Map p(params, path, type);
  MotionBuilder& b = *ctx.builder;
  const bool visible = p.Bool("gnss").value_or(true);
  const double transition = p.NumberOr("transition_s", ctx.transition_s, 0.0, 600.0, true);
  const long line = LineOf(item);
  auto wrap = [&](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      const std::string what = e.what();
      if (what.rfind(path, 0) == 0) throw;  // already located
      throw InputError(path, line, type + ": " + what);
    }
  };

  if (type == "static" || type == "cruise") {
    const double d = p.Required("duration_s", 0.0, 1e7, true);
    if (type == "static" && b.forward_speed_mps() != 0.0) {
      p.Fail(params, "static: the vehicle is moving (speed " +
                         std::to_string(b.forward_speed_mps()) +
                         " m/s); decelerate to 0 first or use cruise");
    }
    b.Hold(d, visible);
  } else if (type == "accelerate" || type == "decelerate") {
    const double target = p.Required("speed_mps", 0.0, 400.0);
    const auto how = p.OneOf({"accel_mps2", "duration_s"}, true);
    if (type == "accelerate" && target < b.forward_speed_mps()) {
      p.Fail(params, "accelerate: speed_mps is below the current speed; use decelerate");
    }
    if (type == "decelerate" && target > b.forward_speed_mps()) {
      p.Fail(params, "decelerate: speed_mps is above the current speed; use accelerate");
    }
    if (*how == "accel_mps2") {
      const double a = p.Required("accel_mps2", 0.0, 100.0, true);
      wrap([&] { b.ChangeSpeed(target, a, transition, visible); });
    } else {
      const double d = p.Required("duration_s", 0.0, 1e6, true);
      wrap([&] { b.ChangeSpeedIn(target, d, std::min(transition, 0.5 * d), visible); });
    }
  } else if (type == "turn" || type == "coordinated_turn") {
    const double angle = p.Required("angle_deg", -3600.0, 3600.0) * kDegToRad;
    const bool coordinated = p.Bool("coordinated").value_or(type == "coordinated_turn");
    const auto how = p.OneOf({"rate_deg_s", "duration_s"}, true);
    double rate = 0.0;
    double r = transition;
    if (*how == "rate_deg_s") {
      rate = p.Required("rate_deg_s", 0.0, 360.0, true) * kDegToRad;
    } else {
      const double d = p.Required("duration_s", 0.0, 1e6, true);
      r = std::min(transition, 0.5 * d);
      rate = std::abs(angle) / (d - r);
    }
    if (coordinated && b.forward_speed_mps() <= 0.0) {
      p.Fail(params, type + ": a coordinated turn needs a forward speed > 0");
    }
    wrap([&] { b.Turn(angle, rate, r, coordinated, visible); });
    if (coordinated && std::abs(b.Current(kRoll)) > 1e-9) {
      p.Fail(params, "internal: roll not restored after the turn");
    }
  } else if (type == "climb" || type == "descend") {
    const double pitch_abs = p.Required("pitch_deg", 0.0, 60.0, true) * kDegToRad;
    const double pitch = (type == "climb" ? 1.0 : -1.0) * pitch_abs;
    const auto how = p.OneOf({"duration_s", "height_m"}, true);
    double d = 0.0;
    const double r = transition;
    if (*how == "duration_s") {
      d = p.Required("duration_s", 0.0, 1e6, true);
    } else {
      const double height = p.Required("height_m", 0.0, 1e5, true);
      const double v = b.forward_speed_mps();
      if (v <= 0.0) p.Fail(params, type + ": height_m needs a forward speed > 0");
      // The pitch ramps in and out over r each (smoothsteps average half the pitch):
      // height ~= v sin(pitch) (d - r).
      d = height / (v * std::sin(pitch_abs)) + r;
    }
    CheckPitch(p, params, b.Current(kPitch) + pitch);
    wrap([&] { b.PitchExcursion(b.Current(kPitch) + pitch, d, std::min(r, 0.5 * d), visible); });
  } else if (type == "roll") {
    const double angle = p.Required("angle_deg", -180.0, 180.0) * kDegToRad;
    const double d = p.Required("duration_s", 0.0, 1e6, true);
    std::array<double, kNumChannels> delta{}, ramp{};
    delta[kRoll] = angle;
    ramp.fill(0.5 * d);
    wrap([&] { b.Command(d, delta, ramp, visible); });
  } else if (type == "figure_eight") {
    const double v = b.forward_speed_mps();
    if (v <= 0.0) p.Fail(params, "figure_eight needs a forward speed > 0");
    const auto how = p.OneOf({"radius_m", "rate_deg_s"}, true);
    const double rate = *how == "radius_m" ? v / p.Required("radius_m", 0.0, 1e6, true)
                                           : p.Required("rate_deg_s", 0.0, 360.0, true) * kDegToRad;
    const bool coordinated = p.Bool("coordinated").value_or(false);
    const auto first = p.String("first").value_or("right");
    if (first != "right" && first != "left") {
      p.Fail(p.Raw("first"), "figure_eight.first: expected right or left");
    }
    const double sign = first == "right" ? 1.0 : -1.0;
    wrap([&] {
      b.Turn(sign * 2.0 * math::kPi, rate, transition, coordinated, visible);
      b.Turn(-sign * 2.0 * math::kPi, rate, transition, coordinated, visible);
    });
  } else if (type == "command") {
    const double d = p.Required("duration_s", 0.0, 1e6, true);
    const Vec3 d_rpy = p.Vector("d_rpy_deg", false).value_or(Vec3::Zero()) * kDegToRad;
    const Vec3 d_v = p.Vector("d_v_body_mps", false, -400.0, 400.0).value_or(Vec3::Zero());
    std::array<double, kNumChannels> delta{}, ramp{};
    for (int i = 0; i < 3; ++i) {
      delta[kRoll + i] = d_rpy[i];
      delta[kVelX + i] = d_v[i];
    }
    ramp.fill(std::min(transition, 0.5 * d));
    CheckPitch(p, params, b.Current(kPitch) + d_rpy.y());
    wrap([&] { b.Command(d, delta, ramp, visible); });
  } else if (type == "repeat") {
    const long count = p.Integer("count", 1, 100000).value_or(0);
    if (count == 0) p.Fail(params, "repeat: missing count");
    const YAML::Node inner = p.Raw("segments");
    if (!inner.IsSequence() || inner.size() == 0) {
      p.Fail(params, "repeat: expected a non-empty list 'segments'");
    }
    if (depth > 8) p.Fail(params, "repeat: nested too deeply");
    p.Finish();
    SegmentContext inner_ctx = ctx;
    inner_ctx.transition_s = transition;
    for (long i = 0; i < count; ++i) ParseSegments(inner, path, inner_ctx, depth + 1);
    return;
  } else {
    throw InputError(path, line,
                     "unknown trajectory segment '" + type +
                         "' (types: static, cruise, accelerate, decelerate, turn, "
                         "coordinated_turn, climb, descend, roll, figure_eight, command, repeat)");
  }
  p.Finish();
}

void ParseSegments(const YAML::Node& list, const std::string& path, SegmentContext& ctx,
                   int depth) {
  for (const YAML::Node& item : list) ParseSegment(item, path, ctx, depth);
}

// ---- IMU model overrides in datasheet units ----

void ParseMisalignment(Map& m, const std::string& key, Mat3* M) {
  if (!m.Has(key)) return;
  const YAML::Node v = m.Raw(key);
  if (!v.IsSequence() || v.size() != 6) {
    m.Fail(v, m.Dotted(key) + ": expected 6 numbers [xy, xz, yx, yz, zx, zy] (arcsec)");
  }
  const int rc[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
  *M = Mat3::Identity();
  for (int i = 0; i < 6; ++i) {
    double x = 0.0;
    if (!YAML::convert<double>::decode(v[i], x) || !std::isfinite(x)) {
      m.Fail(v[i], m.Dotted(key) + ": expected a number");
    }
    (*M)(rc[i][0], rc[i][1]) = imu::ArcsecToRad(x);
  }
}

double CorrTime(Map& m, double current) {
  const auto key = m.OneOf({"bias_corr_time_s", "bias_corr_time_h"}, false);
  if (!key) return current;
  const double x = *m.Number(*key, 0.0, kInf, true, true);
  return *key == "bias_corr_time_h" ? imu::HoursToSeconds(x) : x;
}

void ParseGyro(Map m, imu::TriadErrorModel* g) {
  using namespace imu;
  if (auto v = m.Vector("arw_deg_per_sqrt_h", true, 0.0)) {
    g->white_noise = v->unaryExpr([](double x) { return DegPerSqrtHourToRadPerSqrtS(x); });
  }
  if (auto v = m.Vector("bias_deg_per_h", true)) {
    g->bias = v->unaryExpr([](double x) { return DegPerHourToRadPerS(x); });
  }
  if (auto v = m.Vector("bias_instability_deg_per_h", true, 0.0)) {
    g->bias_instability = v->unaryExpr([](double x) { return DegPerHourToRadPerS(x); });
  }
  g->bias_corr_time_s = CorrTime(m, g->bias_corr_time_s);
  if (auto v = m.Vector("bias_random_walk_deg_per_h_per_sqrt_h", true, 0.0)) {
    g->bias_random_walk =
        v->unaryExpr([](double x) { return DegPerHourPerSqrtHourToRadPerSPerSqrtS(x); });
  }
  if (auto v = m.Vector("scale_factor_ppm", true)) {
    g->scale_factor = v->unaryExpr([](double x) { return PpmToUnit(x); });
  }
  if (auto v = m.Vector("scale_factor_std_ppm", true, 0.0)) {
    g->scale_factor_std = v->unaryExpr([](double x) { return PpmToUnit(x); });
  }
  ParseMisalignment(m, "misalignment_arcsec", &g->misalignment);
  if (auto q = m.Number("quantization_rad", 0.0, 1.0)) g->quantization = *q;
  m.Finish();
}

void ParseAccel(Map m, imu::TriadErrorModel* a) {
  using namespace imu;
  if (auto v = m.Vector("vrw_mps_per_sqrt_h", true, 0.0)) {
    a->white_noise = v->unaryExpr([](double x) { return MpsPerSqrtHourToMpsPerSqrtS(x); });
  }
  if (auto v = m.Vector("bias_mg", true)) {
    a->bias = v->unaryExpr([](double x) { return MgToMps2(x); });
  }
  if (auto v = m.Vector("bias_instability_ug", true, 0.0)) {
    a->bias_instability = v->unaryExpr([](double x) { return UgToMps2(x); });
  }
  a->bias_corr_time_s = CorrTime(m, a->bias_corr_time_s);
  if (auto v = m.Vector("bias_random_walk_ug_per_sqrt_h", true, 0.0)) {
    a->bias_random_walk = v->unaryExpr([](double x) { return UgPerSqrtHourToMps2PerSqrtS(x); });
  }
  if (auto v = m.Vector("scale_factor_ppm", true)) {
    a->scale_factor = v->unaryExpr([](double x) { return PpmToUnit(x); });
  }
  if (auto v = m.Vector("scale_factor_std_ppm", true, 0.0)) {
    a->scale_factor_std = v->unaryExpr([](double x) { return PpmToUnit(x); });
  }
  ParseMisalignment(m, "misalignment_arcsec", &a->misalignment);
  if (auto v = m.Vector("nonlinearity_ug_per_g2", true)) {
    a->nonlinearity = v->unaryExpr([](double x) { return UgPerG2ToPerMps2(x); });
  }
  if (auto q = m.Number("quantization_mps", 0.0, 1.0)) a->quantization = *q;
  m.Finish();
}

std::string ResolvePath(const std::string& scenario_path, const std::string& p) {
  const fs::path rel(p);
  if (rel.is_absolute()) return p;
  return (fs::path(scenario_path).parent_path() / rel).lexically_normal().string();
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "YAML syntax: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path, 0, "expected a YAML map (docs/SCENARIOS.md)");
  Map top(root, path, "");
  Scenario sc;
  sc.source_path = path;
  sc.name = top.String("name").value_or(fs::path(path).stem().string());
  top.String("description");
  if (auto s = top.Number("seed", 0.0, 9007199254740992.0)) {
    if (*s != std::floor(*s)) top.Fail(top.Raw("seed"), "seed: expected a non-negative integer");
    sc.seed = static_cast<std::uint64_t>(*s);
  }

  // Start.
  Map start = top.Child("start");
  sc.start_sow = start.NumberOr("sow", 0.0, 0.0, 604800.0 * 10);

  // Trajectory.
  Map traj = top.Child("trajectory");
  if (!traj.Present()) top.Fail(root, "missing the 'trajectory' map");
  sc.trajectory_step_s = traj.NumberOr("step_s", 0.005, 1e-4, 0.05);
  const double transition = traj.NumberOr("transition_s", 1.0, 0.0, 600.0, true);
  MobilityLimits mob;
  {
    Map m = traj.Child("mobility");
    mob.max_accel_mps2 = m.NumberOr("max_accel_mps2", mob.max_accel_mps2, 0.0, 1000.0, true);
    mob.max_jerk_mps3 = m.NumberOr("max_jerk_mps3", mob.max_jerk_mps3, 0.0, 1e4, true);
    mob.max_rate_rad_per_s =
        m.NumberOr("max_rate_deg_s", mob.max_rate_rad_per_s / kDegToRad, 0.0, 3600.0, true) *
        kDegToRad;
    mob.max_angular_accel_rad_per_s2 =
        m.NumberOr("max_angular_accel_deg_s2", mob.max_angular_accel_rad_per_s2 / kDegToRad, 0.0,
                   1e5, true) *
        kDegToRad;
    m.Finish();
  }
  const auto source = traj.OneOf({"segments", "gnss_ins_sim_csv"}, true);
  if (*source == "gnss_ins_sim_csv") {
    if (start.Has("llh_deg") || start.Has("rpy_deg") || start.Has("speed_mps") ||
        start.Has("v_body_mps")) {
      start.Fail(top.Raw("start"),
                 "start: llh_deg, rpy_deg and the velocity come from the gnss-ins-sim file; "
                 "give only start.sow");
    }
    const std::string csv = ResolvePath(path, *traj.String("gnss_ins_sim_csv"));
    MotionCsvOptions o;
    o.mobility = mob;
    o.transition_s = traj.NumberOr("csv_transition_s", 0.5, 0.0, 60.0, true);
    sc.motion = LoadGnssInsSimMotion(csv, o);
  } else {
    traj.Number("csv_transition_s");
    const Vec3 llh_deg = [&] {
      auto v = start.Vector("llh_deg", false);
      if (!v) start.Fail(top.Raw("start"), "start.llh_deg: missing [lat deg, lon deg, h m]");
      return *v;
    }();
    if (std::abs(llh_deg.x()) > 89.0 || std::abs(llh_deg.y()) > 360.0 ||
        std::abs(llh_deg.z()) > 1e5) {
      start.Fail(start.Raw("llh_deg"),
                 "start.llh_deg: expected |lat| <= 89 deg, |lon| <= 360 deg, |h| <= 100 km");
    }
    const Vec3 rpy =
        start.Vector("rpy_deg", false, -360.0, 360.0).value_or(Vec3::Zero()) * kDegToRad;
    CheckPitch(start, start.Raw("rpy_deg"), rpy.y());
    Vec3 v_b = Vec3::Zero();
    if (auto k = start.OneOf({"speed_mps", "v_body_mps"}, false)) {
      v_b = *k == "speed_mps" ? Vec3(*start.Number("speed_mps", 0.0, 400.0), 0.0, 0.0)
                              : *start.Vector("v_body_mps", false, -400.0, 400.0);
    }
    MotionBuilder builder(Vec3(llh_deg.x() * kDegToRad, llh_deg.y() * kDegToRad, llh_deg.z()), rpy,
                          v_b);
    const YAML::Node segs = traj.Raw("segments");
    if (!segs.IsSequence() || segs.size() == 0) {
      traj.Fail(segs, "trajectory.segments: expected a non-empty list");
    }
    SegmentContext ctx{&builder, transition};
    ParseSegments(segs, path, ctx, 0);
    sc.motion = builder.Build();
  }
  if (!(sc.motion.duration_s > 0.0)) top.Fail(top.Raw("trajectory"), "the trajectory lasts 0 s");
  start.Finish();
  traj.Finish();

  // IMU.
  Map imu_map = top.Child("imu");
  if (!imu_map.Present()) top.Fail(root, "missing the 'imu' map (rate_hz, preset)");
  sc.imu_rate_hz = imu_map.Required("rate_hz", 1.0, 10000.0);
  sc.gauss_points = static_cast<int>(imu_map.Integer("gauss_points", 1, 5).value_or(3));
  // The IMU in the vehicle: R_vb = Rz(yaw) Ry(pitch) Rx(roll) (MotionProfile).
  sc.motion.imu_mounting_rpy_rad =
      imu_map.Vector("mounting_rpy_deg", false, -60.0, 60.0).value_or(Vec3::Zero()) *
      math::kDegToRad;
  {
    const std::string preset = imu_map.String("preset").value_or("ideal");
    try {
      sc.imu_model = imu::Preset(preset);
    } catch (const Error& e) {
      imu_map.Fail(imu_map.Raw("preset"), std::string("imu.preset: ") + e.what());
    }
    const bool custom = imu_map.Has("gyro") || imu_map.Has("accel");
    ParseGyro(imu_map.Child("gyro"), &sc.imu_model.gyro);
    ParseAccel(imu_map.Child("accel"), &sc.imu_model.accel);
    if (custom) sc.imu_model.name = preset == "ideal" ? "custom" : preset + "+custom";
    try {
      imu::ValidateErrorModel(sc.imu_model, path + ": imu");
      imu::NoiseFromModel(sc.imu_model);
    } catch (const Error& e) {
      throw InputError(path, imu_map.Line(), e.what());
    }
  }
  imu_map.Finish();

  // GNSS.
  Map g = top.Child("gnss");
  sc.gnss_enabled = g.Bool("enabled").value_or(g.Present());
  sc.gnss.rate_hz = g.NumberOr("rate_hz", 1.0, 0.0, 100.0, true);
  sc.gnss.offset_s = g.NumberOr("offset_s", 0.0, -604800.0, 604800.0);
  sc.gnss.white_std_ned_m =
      g.Vector("std_ned_m", true, 1e-6, 1e4).value_or(sc.gnss.white_std_ned_m);
  sc.gnss.lever_arm_b_m = g.Vector("lever_arm_m", false, -100.0, 100.0).value_or(Vec3::Zero());
  // NED velocity white noise [m/s]; 0 = fixes without velocity (7-column gnss.txt).
  sc.gnss.velocity_white_std_ned_mps =
      g.Vector("velocity_std_mps", true, 0.0, 100.0).value_or(Vec3::Zero());
  if (sc.gnss.HasVelocity() && !(sc.gnss.velocity_white_std_ned_mps.minCoeff() > 0.0)) {
    g.Fail(g.Raw("velocity_std_mps"),
           g.Dotted("velocity_std_mps") +
               ": expected 0 (no velocity) or values > 0 on every axis");
  }
  {
    Map gm = g.Child("gauss_markov");
    sc.gnss.gauss_markov_std_ned_m = gm.Vector("std_ned_m", true, 0.0, 1e4).value_or(Vec3::Zero());
    sc.gnss.gauss_markov_corr_time_s = gm.NumberOr("corr_time_s", 300.0, 0.0, 1e7, true);
    gm.Finish();
    Map o = g.Child("outliers");
    sc.gnss.outlier_probability = o.NumberOr("probability", 0.0, 0.0, 1.0);
    sc.gnss.outlier_magnitude_m = o.NumberOr("magnitude_m", 10.0, 0.0, 1e6);
    o.Finish();
  }
  g.Finish();

  // Odometer (wheel speed).
  Map od = top.Child("odometer");
  OdometerSimSettings& odo = sc.odometer;
  odo.enabled = od.Bool("enabled").value_or(od.Present());
  odo.std_mps = od.NumberOr("std_mps", odo.std_mps, 0.0, 10.0, true);
  odo.scale = imu::PpmToUnit(od.NumberOr("scale_ppm", 0.0, -2e5, 2e5));
  odo.scale_std = imu::PpmToUnit(od.NumberOr("scale_std_ppm", 1e4, 0.0, 2e5));
  odo.constraint_point_b_m = od.Vector("lever_arm_m", false, -10.0, 10.0).value_or(Vec3::Zero());
  od.Finish();

  // Outages.
  Map out = top.Child("outages");
  if (out.Has("windows_s")) {
    const YAML::Node w = out.Raw("windows_s");
    if (!w.IsSequence()) out.Fail(w, "outages.windows_s: expected a list of [start, end]");
    for (const YAML::Node& item : w) {
      double a = 0.0, b = 0.0;
      if (!item.IsSequence() || item.size() != 2 || !YAML::convert<double>::decode(item[0], a) ||
          !YAML::convert<double>::decode(item[1], b) || !std::isfinite(a) || !std::isfinite(b)) {
        out.Fail(item, "outages.windows_s: expected [start_s, end_s] (seconds from the start)");
      }
      if (!(b > a)) out.Fail(item, "outages.windows_s: the end must come after the start");
      sc.outage_windows.push_back(TimeSpan{a, b});
    }
  }
  {
    Map p = out.Child("periodic");
    if (p.Present()) {
      PeriodicOutages po;
      po.start_s = p.Required("start_s", 0.0, 1e7);
      po.length_s = p.Required("length_s", 0.0, 1e7, true);
      po.period_s = p.Required("period_s", 0.0, 1e7, true);
      if (!(po.length_s < po.period_s)) {
        p.Fail(p.Raw("length_s"), "outages.periodic: length_s must be shorter than period_s");
      }
      sc.periodic_outages = po;
    }
    p.Finish();
  }
  out.Finish();

  // Initial errors of the processing configuration.
  Map ie = top.Child("initial_errors");
  sc.initial_errors.position_std_ned_m =
      ie.Vector("position_std_m", true, 0.0, 1e4).value_or(sc.initial_errors.position_std_ned_m);
  sc.initial_errors.velocity_std_ned_mps = ie.Vector("velocity_std_mps", true, 0.0, 100.0)
                                               .value_or(sc.initial_errors.velocity_std_ned_mps);
  if (auto a = ie.Vector("attitude_std_deg", true, 0.0, 30.0)) {
    sc.initial_errors.attitude_std_ned_rad = *a * kDegToRad;
  }
  ie.Finish();

  Map o = top.Child("output");
  sc.imu_errors_rate_hz = o.NumberOr("imu_errors_rate_hz", 1.0, 0.0, 10000.0, true);
  if (auto w = o.Word("calibration", {"none", "lab", "full", "false", "true"})) {
    sc.calibration = (*w == "lab")                   ? Scenario::Calibration::kLab
                     : (*w == "full" || *w == "true") ? Scenario::Calibration::kFull
                                                      : Scenario::Calibration::kNone;
  }
  o.Finish();

  top.Finish();
  return sc;
}

Scenario LoadScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), path);
}

namespace {

// The wheel speed at every IMU record (OdometerSimSettings): the true forward speed of the
// constraint point into ideal->odometer_mps, the measured one into raw->odometer_mps. One
// noise draw per record, moving or not, so the stop pattern does not shift the noise.
void SimulateOdometer(const ReferenceTrajectory& traj, const Scenario& sc, std::uint64_t seed,
                      imu::ImuSeries* ideal, imu::ImuSeries* raw) {
  const OdometerSimSettings& o = sc.odometer;
  imu::GaussianRng rng(imu::MixSeed(seed, kOdometerStream));
  for (size_t k = 0; k < ideal->size(); ++k) {
    const double noise_mps = o.std_mps * rng.Normal();
    const TrueState s = traj.At(static_cast<double>(k) / sc.imu_rate_hz);
    const Mat3 R_bn = s.R_nb.transpose();
    const Vec3 omega_eb_b =
        s.omega_nb_b + R_bn * earth::TransportRateNed(s.llh.x(), s.llh.z(), s.v_n);
    const Vec3 v_v = ins::ConstraintPointVelocityVehicle(s.R_nb, s.v_n, omega_eb_b,
                                                         o.constraint_point_b_m,
                                                         sc.motion.imu_mounting_rpy_rad);
    const bool moving = v_v.norm() > OdometerSimSettings::kStillSpeedMps;
    (*ideal)[k].odometer_mps = moving ? v_v.x() : 0.0;
    (*raw)[k].odometer_mps = moving ? v_v.x() / (1.0 + o.scale) + noise_mps : 0.0;
  }
}

}  // namespace

SimulationData Simulate(const Scenario& sc, std::optional<std::uint64_t> seed_override) {
  SimulationData d;
  d.seed = seed_override.value_or(sc.seed);
  const double pre_roll = std::max(1.0, 2.0 / sc.imu_rate_hz);
  ReferenceTrajectory traj(sc.motion, sc.trajectory_step_s, pre_roll);

  d.ideal_imu = IdealImu(traj, sc.imu_rate_hz, sc.start_sow, sc.gauss_points);
  d.truth = TruthAtRate(traj, sc.imu_rate_hz, sc.start_sow);

  // Raw IMU and the true sensor errors.
  imu::ImuCorruptor corruptor(sc.imu_model, imu::MixSeed(d.seed, kImuStream), 1.0 / sc.imu_rate_hz);
  d.raw_imu.resize(d.ideal_imu.size());
  const size_t stride = std::max<size_t>(
      1, static_cast<size_t>(std::llround(sc.imu_rate_hz / sc.imu_errors_rate_hz)));
  for (size_t k = 0; k < d.ideal_imu.size(); ++k) {
    d.raw_imu[k] = corruptor.Apply(d.ideal_imu[k]);
    if (k % stride == 0 || k + 1 == d.ideal_imu.size()) {
      const imu::TrueErrors e = corruptor.CurrentErrors();
      io::ImuErrorRecord r;
      r.t_s = d.ideal_imu[k].t_s;
      r.gyro_bias_rad_per_s = e.gyro.bias;
      r.accel_bias_mps2 = e.accel.bias;
      r.gyro_scale = e.gyro.scale_factor;
      r.accel_scale = e.accel.scale_factor;
      d.true_errors.push_back(r);
    }
  }

  if (sc.odometer.enabled) SimulateOdometer(traj, sc, d.seed, &d.ideal_imu, &d.raw_imu);

  d.outages =
      OutageWindows(sc.outage_windows, sc.periodic_outages ? &*sc.periodic_outages : nullptr,
                    sc.motion.gnss_blocked, sc.motion.duration_s);
  if (sc.gnss_enabled) {
    d.gnss =
        SimulateGnss(traj, sc.gnss, d.outages, sc.start_sow, imu::MixSeed(d.seed, kGnssStream));
  }

  // Initial estimate: truth at t = 0 perturbed; position error e_p, velocity e_v, attitude
  // R_true = Exp(phi) R_est.
  imu::GaussianRng rng(imu::MixSeed(d.seed, kInitialStream));
  auto draw = [&](const Vec3& std) {
    Vec3 z(rng.Normal(), rng.Normal(), rng.Normal());
    return Vec3(z.cwiseProduct(std));
  };
  const ins::NavState& t0 = d.truth.front();
  d.initial_position_error_ned_m = draw(sc.initial_errors.position_std_ned_m);
  d.initial_velocity_error_ned_mps = draw(sc.initial_errors.velocity_std_ned_mps);
  d.initial_attitude_error_phi_rad = draw(sc.initial_errors.attitude_std_ned_rad);
  d.initial_estimate = t0;
  d.initial_estimate.llh = earth::GeodeticAddNed(t0.llh, d.initial_position_error_ned_m);
  d.initial_estimate.v_n = t0.v_n + d.initial_velocity_error_ned_mps;
  d.initial_estimate.q_nb =
      math::Canonical(math::ExpQuat(-d.initial_attitude_error_phi_rad) * t0.q_nb);
  return d;
}

io::ProcessingConfig MakeProcessingConfig(const Scenario& sc, const SimulationData& d,
                                          const std::string& out_dir) {
  io::ProcessingConfig c;
  c.kind = io::ConfigKind::kMemsgins;
  const fs::path dir(out_dir);
  c.paths.imu = (dir / "imu.txt").string();
  c.paths.gnss = sc.gnss_enabled ? (dir / "gnss.txt").string() : std::string();
  c.paths.truth_nav = (dir / "truth.nav").string();
  c.paths.truth_imu_errors = (dir / "truth_imu_errors.txt").string();
  c.paths.output_dir = (dir / "output").string();
  c.imu_columns = sc.odometer.enabled ? 8 : 7;
  c.imu_rate_hz = sc.imu_rate_hz;
  c.start_time_s = d.truth.front().t_s;
  c.end_time_s = d.truth.back().t_s;

  io::InitialState init;
  init.position_source = io::PositionSource::kGiven;
  init.llh = d.initial_estimate.llh;
  init.v_n = d.initial_estimate.v_n;
  init.rpy_rad = math::EulerFromQuat(d.initial_estimate.q_nb);
  c.initial_state = init;

  c.noise = imu::NoiseFromModel(sc.imu_model);
  c.initial_std.position_ned_m = sc.initial_errors.position_std_ned_m;
  c.initial_std.velocity_ned_mps = sc.initial_errors.velocity_std_ned_mps;
  c.initial_std.attitude_ned_rad = sc.initial_errors.attitude_std_ned_rad;
  // The sensor errors are unknown at the start: the std covers the grade's turn-on bias
  // magnitude (the largest axis) and its in-run instability.
  auto bias_std = [](const imu::TriadErrorModel& t) {
    const double turn_on = t.bias.cwiseAbs().maxCoeff();
    return Vec3(t.bias_instability.unaryExpr(
        [&](double s) { return std::sqrt(s * s + turn_on * turn_on); }));
  };
  c.initial_std.gyro_bias_rad_per_s = bias_std(sc.imu_model.gyro);
  c.initial_std.accel_bias_mps2 = bias_std(sc.imu_model.accel);
  c.initial_std.gyro_scale = c.noise.gyro_scale_std;
  c.initial_std.accel_scale = c.noise.accel_scale_std;

  if (sc.calibration != Scenario::Calibration::kNone) {
    c.calibration = sc.imu_model;
    if (sc.calibration == Scenario::Calibration::kLab) {
      c.calibration->gyro.bias.setZero();
      c.calibration->accel.bias.setZero();
      c.calibration->name = "laboratory calibration (" + sc.imu_model.name +
                            "): true scale factors, misalignment, nonlinearity";
      // The scale factors are known: nothing left for a scale-factor state to estimate
      // beyond the in-run part.
    } else {
      c.calibration->name = "true deterministic errors (" + sc.imu_model.name + ")";
    }
  }
  c.lever_arm_b_m = sc.gnss.lever_arm_b_m;
  if (sc.odometer.enabled) {
    c.vehicle.odometer.use = true;
    c.vehicle.odometer.std_mps = sc.odometer.std_mps;
    c.vehicle.odometer.scale_std = sc.odometer.scale_std;
    c.vehicle.constraint_point_b_m = sc.odometer.constraint_point_b_m;
  }
  for (const TimeSpan& w : d.outages) {
    c.outages.windows.push_back(io::OutageWindow{sc.start_sow + w.start_s, sc.start_sow + w.end_s});
  }
  return c;
}

SimulationSummary SimulateToFolder(const Scenario& sc, const std::string& out_dir,
                                   std::optional<std::uint64_t> seed) {
  if (out_dir.empty()) throw Error("simulate: the output folder is empty");
  const SimulationData d = Simulate(sc, seed);
  const fs::path dir(out_dir);
  SimulationSummary s;
  s.name = sc.name;
  s.out_dir = out_dir;
  s.seed = d.seed;
  s.imu_model = sc.imu_model.name;
  s.start_sow = d.truth.front().t_s;
  s.end_sow = d.truth.back().t_s;
  s.duration_s = s.end_sow - s.start_sow;
  s.imu_records = d.raw_imu.size();
  s.gnss_fixes = d.gnss.fixes.size();
  s.gnss_dropped_in_outages = d.gnss.dropped_in_outages;
  s.gnss_outliers =
      static_cast<size_t>(std::count(d.gnss.is_outlier.begin(), d.gnss.is_outlier.end(), true));
  s.outages = d.outages;
  for (size_t k = 1; k < d.truth.size(); ++k) {
    const double dt = d.truth[k].t_s - d.truth[k - 1].t_s;
    s.distance_m +=
        0.5 * dt * (d.truth[k].v_n.head<2>().norm() + d.truth[k - 1].v_n.head<2>().norm());
    s.max_speed_mps = std::max(s.max_speed_mps, d.truth[k].v_n.norm());
  }
  s.start_llh = d.truth.front().llh;
  s.end_llh = d.truth.back().llh;

  const io::ProcessingConfig config = MakeProcessingConfig(sc, d, out_dir);
  auto file = [&](const char* name) {
    s.files.push_back((dir / name).string());
    return s.files.back();
  };
  io::WriteImuFile(file("imu.txt"), d.raw_imu, sc.odometer.enabled);
  io::WriteImuFile(file("imu_ideal.txt"), d.ideal_imu, sc.odometer.enabled);
  if (sc.gnss_enabled) io::WriteGnssFile(file("gnss.txt"), d.gnss.fixes);
  io::WriteNavFile(file("truth.nav"), d.truth);
  io::WriteImuErrorFile(file("truth_imu_errors.txt"), d.true_errors);
  io::SaveConfig(config, file("config.yaml"));
  return s;
}

SimulationSummary SimulateToFolder(const std::string& scenario_yaml_path,
                                   const std::string& out_dir, std::optional<std::uint64_t> seed) {
  return SimulateToFolder(LoadScenario(scenario_yaml_path), out_dir, seed);
}

}  // namespace memsgins::sim

#include "memsgins/pipeline/tune.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "memsgins/error.h"
#include "memsgins/imu/units.h"
#include "memsgins/pipeline/commands.h"
#include "memsgins/pipeline/log.h"

namespace memsgins::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr int kMaxRecordings = 4;         // KF runs: the first, re-linearisations, the check
constexpr double kConvergedLogStep = 0.05;  // a multiplier moved by < 5 %: linearisation done
constexpr double kMinTraceStepS = 0.1;     // covariance step of the recordings, at least
constexpr double kUninformed = 0.5;         // 1-sigma of a std factor above 50 %: not informed

// One forward KF run with the trace on (no RTS, output at the covariance steps only).
filter::InnovationTrace Record(const JobData& data, const imu::ImuNoise& noise,
                               const ins::GnssSeries& gnss) {
  filter::KfOptions opt = KfOptionsFor(data);
  opt.store_for_rts = false;
  opt.every_imu_epoch = false;
  opt.vehicle = filter::VehicleOptions{};
  // No NIS gate: a gate truncates the innovations' distribution, and the likelihood of the
  // remaining ones would pull the std down (and gate more at the next recording).
  opt.gnss.gating_probability = 0.0;
  // The likelihood is that of the position innovations (docs/TUNING.md); the GNSS velocity
  // is left out of the recording.
  opt.gnss.use_velocity = false;
  // The trace propagates each noise source's covariance at every step: at least 0.1 s apart
  // (a KF-GINS configuration steps at every IMU sample, 20 times the cost at 200 Hz, for a
  // likelihood that differs in the fourth digit).
  opt.covariance_interval_s = std::max(opt.covariance_interval_s, kMinTraceStepS);
  filter::InnovationTrace trace;
  opt.trace = &trace;
  const std::unique_ptr<imu::ImuSource> imu = OpenImu(data);
  filter::RunForwardKf(*imu, gnss, KfInitFor(data), noise, opt);
  return trace;
}

// The noise with each source's density multiplied (its std by the square root).
imu::ImuNoise Apply(imu::ImuNoise n, const tune::NoiseMultipliers& m) {
  const auto s = [&](int g) { return std::sqrt(m.imu[static_cast<size_t>(g)]); };
  n.arw *= s(filter::kSourceGyroWhite);
  n.vrw *= s(filter::kSourceAccelWhite);
  n.gyro_bias_std *= s(filter::kSourceGyroBias);
  n.gyro_bias_rw *= s(filter::kSourceGyroBias);
  n.accel_bias_std *= s(filter::kSourceAccelBias);
  n.accel_bias_rw *= s(filter::kSourceAccelBias);
  n.gyro_scale_std *= s(filter::kSourceGyroScale);
  n.accel_scale_std *= s(filter::kSourceAccelScale);
  return n;
}

const char* kAxisName[3] = {"north", "east", "down"};

// The tuned values in the configuration's units, for the table and tune.json.
std::vector<TunedValue> Values(const imu::ImuNoise& before, const imu::ImuNoise& after,
                               const io::GnssInputSettings& gnss_before,
                               const io::GnssInputSettings& gnss_after,
                               const std::array<bool, tune::kNumQualityClasses>& classes,
                               const tune::EstimationResult& last,
                               const std::vector<tune::FreeParameter>& kept,
                               const std::vector<tune::FreeParameter>& excluded) {
  auto is_excluded = [&](const tune::FreeParameter& p) {
    return std::find(excluded.begin(), excluded.end(), p) != excluded.end();
  };
  std::vector<TunedValue> out;
  // The 1-sigma of the std factor (half that of the density multiplier); -1: not estimated.
  auto rel = [&](const tune::FreeParameter& p) {
    for (const tune::ParameterEstimate& e : last.estimates) {
      if (e.parameter == p) return 0.5 * e.log_std;
    }
    return -1.0;
  };
  auto add = [&](int source, const char* unit, double b, double a) {
    tune::FreeParameter p;
    p.source = source;
    const bool is_kept = std::find(kept.begin(), kept.end(), p) != kept.end();
    if (!(b > 0.0) || (rel(p) < 0.0 && !is_kept) || is_excluded(p)) return;
    out.push_back(TunedValue{filter::NoiseSourceName(source), unit, b, a, a / b,
                             std::max(rel(p), 0.0), is_kept});
  };
  add(filter::kSourceGyroWhite, "deg/sqrt(h)",
      imu::RadPerSqrtSToDegPerSqrtHour(before.arw.maxCoeff()),
      imu::RadPerSqrtSToDegPerSqrtHour(after.arw.maxCoeff()));
  add(filter::kSourceAccelWhite, "m/s/sqrt(h)",
      imu::MpsPerSqrtSToMpsPerSqrtHour(before.vrw.maxCoeff()),
      imu::MpsPerSqrtSToMpsPerSqrtHour(after.vrw.maxCoeff()));
  const double deg_h = imu::DegPerHourToRadPerS(1.0);
  if (before.gyro_bias_std.maxCoeff() > 0.0) {
    add(filter::kSourceGyroBias, "deg/h (in-run std)", before.gyro_bias_std.maxCoeff() / deg_h,
        after.gyro_bias_std.maxCoeff() / deg_h);
  } else {
    add(filter::kSourceGyroBias, "deg/h/sqrt(h) (random walk)",
        imu::RadPerSPerSqrtSToDegPerHourPerSqrtHour(before.gyro_bias_rw.maxCoeff()),
        imu::RadPerSPerSqrtSToDegPerHourPerSqrtHour(after.gyro_bias_rw.maxCoeff()));
  }
  const double mgal = imu::MGalToMps2(1.0);
  if (before.accel_bias_std.maxCoeff() > 0.0) {
    add(filter::kSourceAccelBias, "mGal (in-run std)", before.accel_bias_std.maxCoeff() / mgal,
        after.accel_bias_std.maxCoeff() / mgal);
  } else {
    add(filter::kSourceAccelBias, "ug/sqrt(h) (random walk)",
        imu::Mps2PerSqrtSToUgPerSqrtHour(before.accel_bias_rw.maxCoeff()),
        imu::Mps2PerSqrtSToUgPerSqrtHour(after.accel_bias_rw.maxCoeff()));
  }
  add(filter::kSourceGyroScale, "ppm", before.gyro_scale_std.maxCoeff() * 1e6,
      after.gyro_scale_std.maxCoeff() * 1e6);
  add(filter::kSourceAccelScale, "ppm", before.accel_scale_std.maxCoeff() * 1e6,
      after.accel_scale_std.maxCoeff() * 1e6);
  for (int q = 0; q < tune::kNumQualityClasses; ++q) {
    if (!classes[static_cast<size_t>(q)]) continue;
    for (int a = 0; a < 3; ++a) {
      const double b = gnss_before.StdScale(q)(a), f = gnss_after.StdScale(q)(a);
      tune::FreeParameter p;
      p.gnss = true;
      p.quality = q;
      p.axis = a;
      const bool is_kept = std::find(kept.begin(), kept.end(), p) != kept.end();
      if (is_excluded(p)) continue;
      out.push_back(TunedValue{fmt::format("GNSS std factor{}{} {}", q ? ", " : "",
                                           q ? io::QualityClassName(q) : "", kAxisName[a]),
                               "x", b, f, f / b, std::max(rel(p), 0.0), is_kept});
    }
  }
  return out;
}

}  // namespace

std::vector<WhitenessReport> TestWhitenessPerAxis(const std::vector<Eigen::Vector3d>& normalized) {
  std::vector<WhitenessReport> out;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> z;
    z.reserve(normalized.size());
    for (const Eigen::Vector3d& v : normalized) z.push_back(v(a));
    WhitenessReport w;
    w.axis = kAxisName[a];
    w.test = tune::TestWhiteness(z);
    w.coloured = w.test.p_value < 1e-3 && w.test.lag1_autocorrelation > 0.2;
    out.push_back(w);
  }
  return out;
}

nlohmann::json WhitenessJson(const std::vector<WhitenessReport>& reports) {
  nlohmann::json w = nlohmann::json::array();
  for (const WhitenessReport& x : reports) {
    w.push_back({{"axis", x.axis},
                 {"samples", x.test.samples},
                 {"mean_square", x.test.mean_square},
                 {"lag1_autocorrelation", x.test.lag1_autocorrelation},
                 {"ljung_box", x.test.ljung_box},
                 {"lags", x.test.lags},
                 {"p_value", x.test.p_value},
                 {"coloured", x.coloured}});
  }
  return w;
}

NoiseTuningResult TuneNoise(const JobData& data, const TuneScope& scope) {
  const auto t0 = std::chrono::steady_clock::now();
  Log& log = Log::Get();
  const io::ProcessingConfig& c = data.config;
  if (c.filter.mode == io::FilterMode::kInsOnly || data.gnss.empty()) {
    throw Error(c.source_path + ": tune learns the noise from the GNSS updates, and this job has "
                "none (filter.mode ins_only, or no GNSS fix inside the IMU span)");
  }
  if (c.vehicle.Any()) {
    log.Warn("tune: the land-vehicle updates are left out of the likelihood (GNSS innovations "
             "only); the tuned configuration keeps them as configured");
  }
  NoiseTuningResult r;
  r.noise = c.noise;
  r.gnss_input = c.gnss_input;
  ins::GnssSeries gnss = data.gnss;
  std::array<bool, tune::kNumQualityClasses> classes{};
  tune::EstimationResult last;
  std::vector<tune::FreeParameter> kept, excluded;
  filter::InnovationTrace trace;
  for (int rec = 0; rec < kMaxRecordings; ++rec) {
    log.Progress("tune: recording", static_cast<double>(rec) / kMaxRecordings);
    trace = Record(data, r.noise, gnss);
    ++r.outer_iterations;
    if (rec == 0) {
      r.log_likelihood_config = trace.log_likelihood;
      for (const filter::TraceEpoch& e : trace.epochs) {
        if (e.used) classes[static_cast<size_t>(tune::QualityClass(e.quality))] = true;
      }
    }
    const double previous = r.log_likelihood_tuned;
    r.log_likelihood_tuned = trace.log_likelihood;
    // The KF's own likelihood no longer rises: the re-linearisations are done.
    if (rec > 0 && trace.log_likelihood - previous < 0.5) break;
    if (rec + 1 == kMaxRecordings) break;
    if (rec == 0) {
      // What the scope leaves out is held (and not reported).
      for (const tune::FreeParameter& p : tune::FreeParameters(trace)) {
        if ((p.gnss && !scope.gnss) || (!p.gnss && !scope.imu)) excluded.push_back(p);
      }
    }
    tune::EstimationOptions eo;
    eo.fixed = kept;
    eo.fixed.insert(eo.fixed.end(), excluded.begin(), excluded.end());
    tune::EstimationResult est = tune::MaximizeLikelihood(trace, eo);
    r.evaluations += est.evaluations;
    if (rec == 0) {
      // Parameters the data do not inform (the std factor's 1-sigma above kUninformed) keep
      // their configured values; the others are estimated again without them.
      for (const tune::ParameterEstimate& e : est.estimates) {
        if (0.5 * e.log_std > kUninformed) kept.push_back(e.parameter);  // (excluded ones are
                                                                          // not estimated)
      }
      if (!kept.empty()) {
        eo.fixed = kept;
        eo.fixed.insert(eo.fixed.end(), excluded.begin(), excluded.end());
        est = tune::MaximizeLikelihood(trace, eo);
        r.evaluations += est.evaluations;
      }
    }
    if (rec == 0) last = est;
    double largest_step = 0.0;
    for (const tune::ParameterEstimate& e : est.estimates) {
      largest_step = std::max(largest_step, std::abs(std::log(e.multiplier)));
    }
    if (rec > 0) {
      // The uncertainty of the last linearisation, the multipliers compounded.
      for (tune::ParameterEstimate& e : last.estimates) {
        for (const tune::ParameterEstimate& f : est.estimates) {
          if (f.parameter == e.parameter) e.log_std = f.log_std;
        }
      }
    }
    log.Detail("tune: recording {}: log likelihood {:.2f}, linear model {:.2f} -> {:.2f} ({} "
               "evaluations, {})",
               rec + 1, trace.log_likelihood, est.log_likelihood_start, est.log_likelihood,
               est.evaluations, est.report);
    r.noise = Apply(r.noise, est.multipliers);
    for (int q = 0; q < tune::kNumQualityClasses; ++q) {
      const Eigen::Vector3d f = est.multipliers.gnss_variance[static_cast<size_t>(q)].cwiseSqrt();
      r.gnss_input.std_scale_by_quality[static_cast<size_t>(q)] =
          r.gnss_input.std_scale_by_quality[static_cast<size_t>(q)].cwiseProduct(f);
    }
    for (ins::GnssSample& g : gnss) {
      g.std_ned_m = g.std_ned_m.cwiseProduct(
          est.multipliers.gnss_variance[static_cast<size_t>(tune::QualityClass(g.quality))].cwiseSqrt());
    }
    if (largest_step < kConvergedLogStep) {
      // Converged: one more recording gives the KF's likelihood at the estimate.
      trace = Record(data, r.noise, gnss);
      ++r.outer_iterations;
      r.log_likelihood_tuned = trace.log_likelihood;
      break;
    }
  }
  log.EndProgress();
  // Without quality classes (i2Nav GNSS) the factor is the plain per-axis one.
  if (!classes[1] && !classes[2] && !classes[3] && !classes[4] && !classes[5] && !classes[6]) {
    r.gnss_input.std_scale_ned =
        r.gnss_input.std_scale_ned.cwiseProduct(r.gnss_input.std_scale_by_quality[0]);
    r.gnss_input.std_scale_by_quality[0] = c.gnss_input.std_scale_by_quality[0];
  }
  r.values = Values(c.noise, r.noise, c.gnss_input, r.gnss_input, classes, last, kept, excluded);

  // Whiteness and scale of the tuned KF's normalised innovations, per axis.
  const tune::LikelihoodEvaluation ev = tune::EvaluateLikelihood(trace, tune::NoiseMultipliers(), true);
  r.used_epochs = ev.epochs;
  r.whiteness = TestWhitenessPerAxis(ev.normalized);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

io::ProcessingConfig WithTunedNoise(io::ProcessingConfig config, const NoiseTuningResult& r) {
  config.noise = r.noise;
  config.noise_auto = false;
  config.gnss_std_auto = false;
  config.gnss_input.std_scale_ned = r.gnss_input.std_scale_ned;
  config.gnss_input.std_scale_by_quality = r.gnss_input.std_scale_by_quality;
  return config;
}

nlohmann::json NoiseTuningResult::ToJson() const {
  nlohmann::json j;
  j["method"] = "maximum likelihood of the forward KF's GNSS innovations (docs/TUNING.md)";
  j["log_likelihood_config"] = log_likelihood_config;
  j["log_likelihood_tuned"] = log_likelihood_tuned;
  j["used_epochs"] = used_epochs;
  j["kf_runs"] = outer_iterations;
  j["likelihood_evaluations"] = evaluations;
  j["seconds"] = seconds;
  nlohmann::json v = nlohmann::json::array();
  for (const TunedValue& t : values) {
    v.push_back({{"name", t.name},
                 {"unit", t.unit},
                 {"config", t.config},
                 {"tuned", t.tuned},
                 {"factor", t.factor},
                 {"factor_relative_std", t.relative_std},
                 {"kept_not_informed", t.kept}});
  }
  j["values"] = v;
  j["whiteness"] = WhitenessJson(whiteness);
  return j;
}

std::string FormatTuning(const NoiseTuningResult& r) {
  std::string table = fmt::format("{:<44} {:>11} {:>11}  {:<28} {:>7} {:>8}\n", "", "config",
                                  "tuned", "unit", "factor", "1-sigma");
  for (const TunedValue& v : r.values) {
    if (v.kept) {
      table += fmt::format("{:<44} {:>11.4g} {:>11}  {:<28} kept: the data do not inform it\n",
                           v.name, v.config, "-", v.unit);
      continue;
    }
    table += fmt::format("{:<44} {:>11.4g} {:>11.4g}  {:<28} {:>7.3f} {:>7.0f}%\n", v.name, v.config,
                         v.tuned, v.unit, v.factor, 100.0 * v.relative_std);
  }
  table += fmt::format(
      "log likelihood of the KF's {} GNSS innovations: {:.1f} with the configured noise, {:.1f} "
      "tuned (gain {:.1f}; {} KF runs, {} likelihood evaluations, {:.2f} s)\n",
      r.used_epochs, r.log_likelihood_config, r.log_likelihood_tuned,
      r.log_likelihood_tuned - r.log_likelihood_config, r.outer_iterations, r.evaluations,
      r.seconds);
  for (const WhitenessReport& w : r.whiteness) {
    table += fmt::format(
        "innovations {}: mean square {:.2f} (1 = std fit), lag-1 autocorrelation {:.2f}, "
        "Ljung-Box p = {:.2g}{}\n",
        w.axis, w.test.mean_square, w.test.lag1_autocorrelation, w.test.p_value,
        w.coloured ? "  COLOURED" : "");
  }
  if (!table.empty() && table.back() == '\n') table.pop_back();
  return table;
}

void WarnAboutTuning(const NoiseTuningResult& r) {
  Log& log = Log::Get();
  if (std::any_of(r.whiteness.begin(), r.whiteness.end(),
                  [](const WhitenessReport& w) { return w.coloured; })) {
    log.Warn("the GNSS innovations are correlated in time (multipath, float solutions, an "
             "unmodelled lever arm or time offset): white-noise std, even tuned, are then "
             "optimistic between fixes; check the result with --holdout windows");
  }
  if (r.log_likelihood_tuned < r.log_likelihood_config) {
    log.Warn("the tuned noise did not raise the KF's likelihood ({:.1f} -> {:.1f}): keep the "
             "configured values", r.log_likelihood_config, r.log_likelihood_tuned);
  }

}

int RunTuneCommand(const TuneArgs& args) {
  Log& log = Log::Get();
  io::ProcessingConfig cfg = LoadConfigFor(args.config_path, args.out_dir);
  const std::string dir = cfg.paths.output_dir;
  io::ProcessingConfig job_cfg = cfg;
  job_cfg.vehicle = io::VehicleSettings{};
  job_cfg.vehicle.still_detector = cfg.vehicle.still_detector;
  const HoldoutRequest holdout =
      args.holdout.empty() ? HoldoutRequest{} : ParseHoldout(args.holdout);
  const JobData data = LoadJob(job_cfg, /*stream_imu=*/true, holdout);
  if (!data.holdout.empty()) {
    log.Info("tune: {} GNSS fixes in {} window{} withheld from the estimation", data.withheld.size(),
             data.holdout.size(), data.holdout.size() == 1 ? "" : "s");
  }
  log.Info("memsgins tune: {} ({}), {} IMU records, {} GNSS fixes used", args.config_path,
           io::ToString(cfg.kind), ImuSpanOf(data).count, data.gnss.size());
  const NoiseTuningResult r = TuneNoise(data);

  log.Info("{}", FormatTuning(r));
  WarnAboutTuning(r);

  io::ProcessingConfig tuned = WithTunedNoise(cfg, r);
  tuned.paths.output_dir = fs::absolute(dir).lexically_normal().string();
  const std::string cfg_out = (fs::path(dir) / "config_tuned.yaml").string();
  fs::create_directories(dir);
  io::SaveConfig(tuned, cfg_out);
  nlohmann::json doc = r.ToJson();
  doc["config"] = args.config_path;
  doc["config_kind"] = io::ToString(cfg.kind);
  doc["tuned_config"] = "config_tuned.yaml";
  WriteJson((fs::path(dir) / "tune.json").string(), doc);
  log.Info("wrote {} (run `memsgins compare {}`) and {}", cfg_out, cfg_out,
           (fs::path(dir) / "tune.json").string());
  return 0;
}

}  // namespace memsgins::pipeline

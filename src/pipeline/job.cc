#include "memsgins/pipeline/job.h"

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/filter/kf.h"
#include "memsgins/filter/rts.h"
#include "memsgins/imu/error_model.h"
#include "memsgins/ins/alignment.h"
#include "memsgins/io/atomic_file.h"
#include "memsgins/io/gnss_file.h"
#include "memsgins/io/imu_reader.h"
#include "memsgins/io/inputs.h"
#include "memsgins/io/nav_file.h"
#include "memsgins/io/trajectory_export.h"
#include "memsgins/pipeline/log.h"
#include "memsgins/pipeline/tune.h"

namespace memsgins::pipeline {

using math::Vec3;
namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool InsideAny(double t, const std::vector<eval::TimeWindow>& windows) {
  for (const auto& w : windows) {
    if (w.Contains(t)) return true;  // open window: the fixes at its ends are kept
  }
  return false;
}

}  // namespace

std::vector<eval::TimeWindow> ExpandOutages(const io::OutageSettings& o, double t0, double t1) {
  std::vector<eval::TimeWindow> out;
  for (const auto& w : o.windows) {
    if (w.end_s >= t0 && w.start_s <= t1) out.push_back(eval::TimeWindow{w.start_s, w.end_s});
  }
  if (o.period_s > 0.0 && o.periodic_duration_s > 0.0) {
    for (double s = o.periodic_start_s; s <= t1; s += o.period_s) {
      if (s + o.periodic_duration_s >= t0) {
        out.push_back(eval::TimeWindow{s, s + o.periodic_duration_s});
      }
    }
  }
  std::sort(out.begin(), out.end(),
            [](const eval::TimeWindow& a, const eval::TimeWindow& b) { return a.start_s < b.start_s; });
  return out;
}

HoldoutRequest ParseHoldout(const std::string& text) {
  HoldoutRequest r;
  const std::string expected =
      "expected 'auto' or windows t0:len,t0:len,... (t0 in GPS seconds of week as the GNSS "
      "fixes carry them, len in seconds), e.g. 408700:15,408800:30";
  if (text == "auto") {
    r.automatic = true;
    return r;
  }
  if (text.empty()) throw Error("--holdout: empty: " + expected);
  size_t begin = 0;
  while (begin <= text.size()) {
    size_t end = text.find(',', begin);
    if (end == std::string::npos) end = text.size();
    std::string item = text.substr(begin, end - begin);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.front()))) item.erase(0, 1);
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.back()))) item.pop_back();
    const size_t colon = item.find(':');
    auto number = [&](const std::string& s, double* v) {
      if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) return false;
      char* stop = nullptr;
      *v = std::strtod(s.c_str(), &stop);
      return stop == s.c_str() + s.size() && std::isfinite(*v);
    };
    double t0 = 0.0, len = 0.0;
    if (colon == std::string::npos || !number(item.substr(0, colon), &t0) ||
        !number(item.substr(colon + 1), &len)) {
      throw Error(fmt::format("--holdout: cannot read '{}' in '{}': {}", item, text, expected));
    }
    if (!(len > 0.0)) {
      throw Error(fmt::format("--holdout: the length of '{}' is {} s: expected len > 0", item,
                              len));
    }
    r.windows.push_back(eval::TimeWindow{t0, t0 + len});
    begin = end + 1;
  }
  return r;
}

namespace {

// An IMU file read as a stream with the calibration compensation of PrepareInputs, from the
// first record the held series keeps (the span's first time: records before the alignment's
// start are compensated, as the held prefix was, and skipped).
class CompensatedFileSource final : public imu::ImuSource {
 public:
  explicit CompensatedFileSource(const ImuStream& s) : stream_(s), file_(s.open, s.span) {}
  void Rewind() override {
    file_.Rewind();
    if (stream_.calibration) compensator_.emplace(*stream_.calibration, stream_.nominal_dt_s);
  }
  bool Next(imu::ImuSample* sample) override {
    while (file_.Next(sample)) {
      if (compensator_) *sample = compensator_->Compensate(*sample);
      if (sample->t_s >= stream_.span.first_t_s) return true;
    }
    return false;
  }
  imu::ImuSpan Span() const override { return stream_.span; }

 private:
  const ImuStream& stream_;
  io::ImuReaderSource file_;
  std::optional<imu::ImuCompensator> compensator_;
};

JobData PrepareWith(const io::ProcessingConfig& config, imu::ImuSeries imu, ins::GnssSeries gnss,
                    ins::Trajectory truth, std::optional<ImuStream> stream,
                    const HoldoutRequest& holdout);

}  // namespace

JobData LoadJob(const io::ProcessingConfig& config, bool stream_imu,
                const HoldoutRequest& holdout) {
  // The readers the configuration's input formats select, and the checks across files
  // (io/inputs.h); their warnings (IMU gaps bridged, GNSS outside the IMU span) go to the user.
  Log& log = Log::Get();
  log.Progress("reading inputs", 0.0);
  io::InputOptions io_options;
  io_options.stream_imu = stream_imu && !config.vehicle.Any() && io::CanStreamImu(config);
  io::InputData in = io::ReadInputs(config, io_options);
  log.EndProgress();
  for (const std::string& w : in.warnings) log.Warn("{}", w);
  for (const std::string& n : in.notes) log.Detail("{}", n);
  log.Detail("read {} IMU records from {}{}, {} GNSS fixes, {} truth epochs", in.imu_span.count,
             config.paths.imu.empty() ? config.paths.gnss_ins_sim_dir : config.paths.imu,
             in.imu_streamed ? " (to be streamed)" : "", in.gnss.size(), in.truth.size());
  std::optional<ImuStream> stream;
  if (in.imu_streamed) {
    stream.emplace();
    stream->open = io::ImuReaderOf(config);
    stream->span = in.imu_span;
  }
  return PrepareWith(config, std::move(in.imu), std::move(in.gnss), std::move(in.truth),
                     std::move(stream), holdout);
}

std::unique_ptr<imu::ImuSource> OpenImu(const JobData& data) {
  if (data.imu_stream) {
    // Parsed and compensated ahead on the second core.
    return std::make_unique<imu::PrefetchingSource>(
        std::make_unique<CompensatedFileSource>(*data.imu_stream));
  }
  return std::make_unique<imu::ImuSeriesSource>(data.imu);
}

imu::ImuSpan ImuSpanOf(const JobData& data) {
  if (data.imu_stream) return data.imu_stream->span;
  return imu::ImuSeriesSource(data.imu).Span();
}

namespace {

std::string WindowText(const eval::TimeWindow& w) {
  return fmt::format("[{:.3f}, {:.3f}]", w.start_s, w.end_s);
}

// The holdout windows of d (d.holdout, d.holdout_source) from the request and the imposed
// outages, checked against the fixes of d.gnss_all inside the IMU span [t0, t1].
void ResolveHoldout(const HoldoutRequest& request, double t0, double t1, JobData* d) {
  std::vector<std::pair<eval::TimeWindow, std::string>> all;
  for (const eval::TimeWindow& w : d->imposed_outages) all.emplace_back(w, "gnss.outages");
  if (request.Any()) {
    ins::GnssSeries usable;
    for (const ins::GnssSample& g : d->gnss_all) {
      if (g.t_s >= t0 && g.t_s <= t1 && g.std_ned_m.maxCoeff() <= d->config.gnss_threshold_m) {
        usable.push_back(g);
      }
    }
    if (usable.empty()) {
      throw Error(fmt::format("--holdout: no GNSS fix inside the IMU time span [{:.3f}, {:.3f}]: "
                              "expected fixes to withhold",
                              t0, t1));
    }
    const double a = std::max(t0, usable.front().t_s);
    const double b = std::min(t1, usable.back().t_s);
    std::vector<eval::TimeWindow> windows = request.windows;
    if (request.automatic) {
      const eval::AutoHoldoutOptions o;
      windows = eval::PlaceAutoHoldout(usable, a, b, d->imposed_outages, o);
      if (windows.empty()) {
        const double margin = std::min(o.edge_margin_s, o.short_mission_share * (b - a));
        throw Error(fmt::format(
            "--holdout auto: no {:.0f} s window fits: expected one inside [{:.3f}, {:.3f}] (the "
            "data's span less {:.0f} s at each end) where at least {:.0f} % of the GNSS fixes "
            "move faster than {} m/s, {:.0f} s away from the imposed outages; give the windows "
            "as t0:len instead",
            o.window_s, a + margin, b - margin, margin, 100.0 * o.moving_share, o.min_speed_mps,
            o.min_gap_s));
      }
      std::string text;
      for (const eval::TimeWindow& w : windows) {
        text += fmt::format("{}{:.1f}:{:.0f}", text.empty() ? "" : ",", w.start_s,
                            w.end_s - w.start_s);
      }
      Log::Get().Info("--holdout auto: {} window{} ({}): --holdout {}", windows.size(),
                      windows.size() == 1 ? "" : "s",
                      fmt::format("{:.0f} s where the vehicle moves", o.window_s), text);
    }
    std::sort(windows.begin(), windows.end(), [](const eval::TimeWindow& x,
                                                 const eval::TimeWindow& y) {
      return x.start_s < y.start_s;
    });
    for (size_t i = 0; i < windows.size(); ++i) {
      const eval::TimeWindow& w = windows[i];
      if (w.start_s < a || w.end_s > b) {
        throw Error(fmt::format("--holdout: window {} lies outside the data's time span "
                                "[{:.3f}, {:.3f}] (GPS seconds of week where the IMU and the GNSS "
                                "both are): expected t0:len inside it",
                                WindowText(w), a, b));
      }
      if (i > 0 && w.start_s < windows[i - 1].end_s) {
        throw Error(fmt::format("--holdout: windows {} and {} overlap: expected separate windows",
                                WindowText(windows[i - 1]), WindowText(w)));
      }
      for (const eval::TimeWindow& o : d->imposed_outages) {
        if (w.start_s < o.end_s && o.start_s < w.end_s) {
          throw Error(fmt::format("--holdout: window {} overlaps the imposed outage {} "
                                  "(gnss.outages, scored as a holdout window already): expected "
                                  "windows apart from it",
                                  WindowText(w), WindowText(o)));
        }
      }
      all.emplace_back(w, "holdout");
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const auto& x, const auto& y) {
    return x.first.start_s < y.first.start_s;
  });
  for (const auto& [w, source] : all) {
    d->holdout.push_back(w);
    d->holdout_source.push_back(source);
  }
}

// The estimators must have used a fix before the first --holdout window: a window before any
// fix measures the initial state's error, not a bridged outage.
void CheckHoldoutStart(const HoldoutRequest& request, const JobData& d) {
  if (!request.Any()) return;
  const double start = d.initial.t_s;
  for (size_t i = 0; i < d.holdout.size(); ++i) {
    if (d.holdout_source[i] != "holdout") continue;
    const eval::TimeWindow& w = d.holdout[i];
    const bool fix_before = std::any_of(d.gnss.begin(), d.gnss.end(), [&](const ins::GnssSample& g) {
      return g.t_s >= start - 1e-9 && g.t_s <= w.start_s;
    });
    if (!fix_before) {
      throw Error(fmt::format(
          "--holdout: window {} leaves no GNSS fix before it once the estimators start (at "
          "{:.3f}{}): expected the first window after at least one fix they use",
          WindowText(w), start, d.alignment.empty() ? "" : ", after the alignment"));
    }
    break;  // the first --holdout window decides
  }
}

// Reads nothing: the compensation, outages, GNSS selection and initial state of PrepareJob.
// With stream, imu holds only the first records (for the alignment): the span is the
// stream's, and the compensation is recorded in it for the later reads.
JobData PrepareInputs(const io::ProcessingConfig& config, imu::ImuSeries imu,
                      ins::GnssSeries gnss, ins::Trajectory truth, ImuStream* stream,
                      const HoldoutRequest& holdout) {
  JobData d;
  d.config = config;
  Log& log = Log::Get();
  d.imu = std::move(imu);
  d.gnss_all = std::move(gnss);
  // The configured std factors (gnss.std_scale_ned, gnss.std_scale_by_quality), after the
  // readers' floors: every estimator and the holdout scoring see the scaled std.
  for (ins::GnssSample& g : d.gnss_all) {
    g.std_ned_m = g.std_ned_m.cwiseProduct(config.gnss_input.StdScale(g.quality));
  }
  d.truth = std::move(truth);
  if (d.imu.size() < 2) {
    throw InputError(config.paths.imu, 0, "expected at least two IMU records in the time window");
  }
  const double t0 = stream ? stream->span.first_t_s : d.imu.front().t_s;
  const double t1 = stream ? stream->span.last_t_s : d.imu.back().t_s;

  // Remove the deterministic sensor errors with the calibration values, except in the
  // experiment that deliberately leaves them in.
  if (config.calibration && config.filter.mode != io::FilterMode::kGnssUncompensated) {
    const double nominal_dt = config.imu_rate_hz > 0 ? 1.0 / config.imu_rate_hz
                                                      : d.imu[1].t_s - d.imu[0].t_s;
    d.imu = imu::ImuCompensator(*config.calibration, nominal_dt).Compensate(d.imu);
    d.compensated = true;
    if (stream) {
      stream->calibration = *config.calibration;
      stream->nominal_dt_s = nominal_dt;
    }
  }

  d.imposed_outages = ExpandOutages(config.outages, t0, t1);
  ResolveHoldout(holdout, t0, t1, &d);
  int skipped_threshold = 0;
  for (const ins::GnssSample& g : d.gnss_all) {
    if (g.t_s < t0 || g.t_s > t1) continue;
    const bool withheld = InsideAny(g.t_s, d.holdout);
    if (g.std_ned_m.maxCoeff() > config.gnss_threshold_m) {
      if (!withheld) ++skipped_threshold;
      continue;
    }
    if (withheld) {
      d.withheld.push_back(g);
      continue;
    }
    d.gnss.push_back(g);
  }
  if (skipped_threshold > 0) {
    log.Info("{} GNSS fixes skipped: std above the threshold of {} m", skipped_threshold,
             config.gnss_threshold_m);
  }
  if (holdout.Any() && d.gnss.empty()) {
    throw Error(fmt::format("--holdout: the windows withhold every GNSS fix the estimators could "
                            "use ({} withheld): expected windows that leave fixes outside them",
                            d.withheld.size()));
  }
  if (!d.holdout.empty() && !d.withheld.empty()) {
    double withheld_s = 0.0;
    for (const eval::TimeWindow& w : d.holdout) withheld_s += w.end_s - w.start_s;
    log.Info("holdout: {} window{}, {:.1f} s in all, {} GNSS fixes withheld as the reference",
             d.holdout.size(), d.holdout.size() == 1 ? "" : "s", withheld_s, d.withheld.size());
  }
  d.outages = eval::DetectOutages(d.gnss);

  // Initial state at the first IMU epoch: given, or found by the alignment.
  const bool attitude_given = config.initial_state && config.initial_state->rpy_rad;
  if (!attitude_given) {
    ins::AlignmentOptions opt;
    opt.min_speed_mps = config.alignment.min_gnss_speed_mps;
    opt.min_still_s = config.alignment.min_still_s;
    opt.course_model_std_rad = config.alignment.course_model_std_rad;
    // Uncompensated turn-on biases are larger than the in-run std of the noise block: let the
    // gyrocompass decision see the configured initial bias std when it is larger.
    opt.gyro_bias_std_rad_per_s =
        config.initial_std.gyro_bias_rad_per_s.cwiseMax(config.noise.gyro_bias_std);
    opt.accel_bias_std_mps2 =
        config.initial_std.accel_bias_mps2.cwiseMax(config.noise.accel_bias_std);
    if (config.initial_state && config.initial_state->position_source == io::PositionSource::kGiven) {
      opt.llh = config.initial_state->llh;
    }
    const ins::AlignmentResult a =
        ins::Align(d.imu, d.gnss, config.noise, config.lever_arm_b_m, opt);
    for (const std::string& n : a.notes) log.Detail("alignment: {}", n);
    log.Info("alignment ({}): roll {:.2f} pitch {:.2f} yaw {:.2f} deg (std {:.2f} {:.2f} {:.2f}) "
             "at t = {:.3f}",
             ins::ToString(a.method), a.rpy_rad.x() * math::kRadToDeg,
             a.rpy_rad.y() * math::kRadToDeg, math::Wrap2Pi(a.rpy_rad.z()) * math::kRadToDeg,
             a.rpy_std_rad.x() * math::kRadToDeg, a.rpy_std_rad.y() * math::kRadToDeg,
             a.rpy_std_rad.z() * math::kRadToDeg, a.nav.t_s);
    d.alignment = ins::ToString(a.method);
    if (stream != nullptr && a.first_imu_index > 0) {
      // The streamed passes start where the held series does (CompensatedFileSource).
      stream->span.first_t_s = d.imu[a.first_imu_index].t_s;
      stream->span.count -= a.first_imu_index;
    }
    d.imu.erase(d.imu.begin(), d.imu.begin() + static_cast<long>(a.first_imu_index));
    d.initial = a.nav;
    // The estimators start from the alignment's uncertainty, never below the configured one
    // for position and velocity (a user's explicit std is kept when larger).
    d.config.initial_std.attitude_ned_rad = a.att_std_rad;
    d.config.initial_std.position_ned_m = a.pos_std_ned_m.cwiseMax(
        config.initial_state ? config.initial_std.position_ned_m : Vec3::Zero());
    d.config.initial_std.velocity_ned_mps = a.vel_std_ned_mps;
    if (!config.initial_state) {
      io::InitialState is;
      is.llh = a.nav.llh;
      is.v_n = a.nav.v_n;
      d.config.initial_state = is;
    }
    d.config.initial_state->rpy_rad = a.rpy_rad;
    return d;
  }
  const io::InitialState& is = *config.initial_state;
  d.initial.t_s = t0;
  d.initial.q_nb = math::QuatFromEuler(*is.rpy_rad);
  d.initial.v_n = is.v_n;
  if (is.position_source == io::PositionSource::kFirstGnss) {
    auto it = std::find_if(d.gnss.begin(), d.gnss.end(),
                           [&](const ins::GnssSample& g) { return g.t_s >= t0 - 1e-6; });
    if (it == d.gnss.end()) {
      throw Error(config.source_path + ": the initial position comes from the first GNSS fix, "
                  "but " + config.paths.gnss + " has none inside the IMU time span");
    }
    // Antenna -> IMU centre: r_imu = r_ant - R_nb lever.
    d.initial.llh =
        earth::GeodeticAddNed(it->llh, -(d.initial.q_nb * config.lever_arm_b_m));
  } else {
    d.initial.llh = is.llh;
  }
  return d;
}

}  // namespace

namespace {

// `imu_noise: auto` / `gnss.std_scale_ned: auto`: the noise estimated from the job's own data
// (pipeline/tune.h) before any estimator runs, applied to the configuration and to the std of
// every fix (the factor of the estimate over the configured one).
void EstimateNoise(JobData* d) {
  Log& log = Log::Get();
  TuneScope scope;
  scope.imu = d->config.noise_auto;
  scope.gnss = d->config.gnss_std_auto;
  const NoiseTuningResult r = TuneNoise(*d, scope);
  log.Info("noise estimated from the mission ({}{}{}):\n{}",
           scope.imu ? "imu_noise: auto" : "", scope.imu && scope.gnss ? ", " : "",
           scope.gnss ? "gnss.std_scale_ned: auto" : "", FormatTuning(r));
  WarnAboutTuning(r);
  const io::GnssInputSettings before = d->config.gnss_input;
  d->config = WithTunedNoise(d->config, r);
  for (ins::GnssSeries* series : {&d->gnss, &d->gnss_all, &d->withheld}) {
    for (ins::GnssSample& g : *series) {
      g.std_ned_m = g.std_ned_m.cwiseProduct(
          d->config.gnss_input.StdScale(g.quality).cwiseQuotient(before.StdScale(g.quality)));
    }
  }
  d->noise_tuning = r.ToJson();
}

JobData PrepareWith(const io::ProcessingConfig& config, imu::ImuSeries imu, ins::GnssSeries gnss,
                    ins::Trajectory truth, std::optional<ImuStream> stream,
                    const HoldoutRequest& holdout) {
  JobData d = PrepareInputs(config, std::move(imu), std::move(gnss), std::move(truth),
                            stream ? &*stream : nullptr, holdout);
  CheckHoldoutStart(holdout, d);
  if (stream) {
    // The first records served the alignment; the estimators read the file.
    d.imu.clear();
    d.imu.shrink_to_fit();
    d.imu_stream = std::move(stream);
  }
  if (d.config.noise_auto || d.config.gnss_std_auto) EstimateNoise(&d);
  if (d.config.vehicle.Still()) {
    const auto t0 = Clock::now();
    d.still_intervals = DetectStillIntervals(d);
    d.still_detection_s = SecondsSince(t0);
    Log::Get().Detail("still detection: {} intervals, {:.1f} s in all ({:.2f} s)",
                    d.still_intervals.size(), ins::TotalStillDuration(d.still_intervals),
                    d.still_detection_s);
  }
  return d;
}

}  // namespace

JobData PrepareJob(const io::ProcessingConfig& config, imu::ImuSeries imu, ins::GnssSeries gnss,
                   ins::Trajectory truth, const HoldoutRequest& holdout) {
  return PrepareWith(config, std::move(imu), std::move(gnss), std::move(truth), std::nullopt,
                     holdout);
}

void WriteSolution(const Solution& s, const std::string& dir) {
  const std::string base = (std::filesystem::path(dir) / s.name).string();
  io::WriteNavFile(base + ".nav", s.trajectory);
  io::WriteStdFile(base + "_std.txt", s.std_records);
  io::WriteImuErrorFile(base + "_imu_errors.txt", s.sensor_records);
}

void WriteSolution(const Solution& s, const std::string& dir, const JobData& data,
                   bool nav_written) {
  const std::string base = (std::filesystem::path(dir) / s.name).string();
  const io::OutputSettings& out = data.config.output;
  for (const io::OutputFormat f : out.formats) {
    switch (f) {
      case io::OutputFormat::kNav:
        if (!nav_written) io::WriteNavFile(base + ".nav", s.trajectory);
        break;
      case io::OutputFormat::kCsv:
        io::WriteTrajectoryCsv(base + ".csv", s.trajectory, s.std_records);
        break;
      case io::OutputFormat::kKml: {
        io::KmlOptions k;
        k.name = s.name;
        k.max_points = static_cast<size_t>(out.kml_max_points);
        if (out.kml_outages && !data.outages.empty()) {
          io::KmlHighlight h;
          h.name = "GNSS outages";
          for (const eval::TimeWindow& w : data.outages) h.windows.emplace_back(w.start_s, w.end_s);
          k.highlights.push_back(h);
        }
        io::WriteKml(base + ".kml", s.trajectory, k);
        break;
      }
      case io::OutputFormat::kSbet:
        io::WriteSbetFile(base + ".sbet", s.trajectory);
        break;
    }
  }
  io::WriteStdFile(base + "_std.txt", s.std_records);
  io::WriteImuErrorFile(base + "_imu_errors.txt", s.sensor_records);
}

std::optional<Score> ScoreSolution(const Solution& s, const JobData& data) {
  if (data.truth.empty()) return std::nullopt;
  Score sc;
  sc.errors = eval::ComputeErrors(s.trajectory, data.truth);
  sc.stats = eval::Summarize(sc.errors);
  sc.drifts = eval::OutageDrifts(sc.errors, data.outages);
  sc.outage_rms_of_max_horizontal_m = eval::RmsOfMaxHorizontal(sc.drifts);
  sc.nees = eval::ComputeNees(sc.errors, s.std);
  return sc;
}

namespace {

nlohmann::json Vec(const Vec3& v, double scale = 1.0) {
  return nlohmann::json::array({v.x() * scale, v.y() * scale, v.z() * scale});
}

nlohmann::json Axis(const eval::AxisStats& a, double scale, bool horizontal) {
  nlohmann::json j = {{"rms", Vec(a.rms, scale)}, {"max", Vec(a.max_abs, scale)}};
  if (horizontal) {
    j["horizontal_rms"] = a.horizontal_rms * scale;
    j["horizontal_max"] = a.horizontal_max * scale;
  }
  return j;
}

}  // namespace

nlohmann::json ScoreToJson(const Score& sc) {
  nlohmann::json j;
  j["epochs"] = sc.stats.epochs;
  j["position_m"] = Axis(sc.stats.pos_m, 1.0, true);
  j["velocity_mps"] = Axis(sc.stats.vel_mps, 1.0, true);
  j["attitude_deg"] = Axis(sc.stats.att_rad, math::kRadToDeg, false);
  j["attitude_deg"]["axes"] = "roll pitch yaw";
  nlohmann::json outages = nlohmann::json::array();
  for (const auto& d : sc.drifts) {
    outages.push_back({{"start_s", d.window.start_s},
                       {"end_s", d.window.end_s},
                       {"max_horizontal_m", d.max_horizontal_m},
                       {"max_vertical_m", d.max_vertical_m}});
  }
  j["outages"] = outages;
  j["outage_rms_of_max_horizontal_m"] = sc.outage_rms_of_max_horizontal_m;
  j["nees"] = {{"position_mean", sc.nees.mean_pos},
               {"attitude_mean", sc.nees.mean_att},
               {"epochs", sc.nees.epochs},
               {"dof", 3}};
  return j;
}

std::optional<eval::HoldoutScore> ScoreHoldoutOf(const Solution& s, const JobData& data) {
  if (data.holdout.empty()) return std::nullopt;
  return eval::ScoreHoldout(s.trajectory, s.std, data.withheld, data.holdout,
                            data.config.lever_arm_b_m);
}

namespace {
nlohmann::json FiniteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }
}  // namespace

nlohmann::json HoldoutToJson(const eval::HoldoutScore& h) {
  nlohmann::json windows = nlohmann::json::array();
  for (const eval::HoldoutWindowScore& w : h.windows) {
    windows.push_back({{"start_s", w.window.start_s},
                       {"end_s", w.window.end_s},
                       {"fixes", w.fixes},
                       {"max_horizontal_m", w.max_horizontal_m}});
  }
  nlohmann::json j;
  j["windows"] = windows;
  j["rms_of_max_horizontal_m"] = h.rms_of_max_horizontal_m;
  j["ratio_ned"] = h.has_std && h.epochs > 0
                       ? nlohmann::json::array({h.ratio_ned.x(), h.ratio_ned.y(), h.ratio_ned.z()})
                       : nlohmann::json(nullptr);
  j["inside_95_share"] = FiniteOrNull(h.inside_95_share);
  j["epochs"] = h.epochs;
  return j;
}

nlohmann::json HoldoutWindowsJson(const JobData& data) {
  nlohmann::json a = nlohmann::json::array();
  for (size_t i = 0; i < data.holdout.size(); ++i) {
    const eval::TimeWindow& w = data.holdout[i];
    const auto n = std::count_if(data.withheld.begin(), data.withheld.end(),
                                 [&](const ins::GnssSample& g) { return w.Contains(g.t_s); });
    a.push_back({{"start_s", w.start_s},
                 {"end_s", w.end_s},
                 {"source", data.holdout_source[i]},
                 {"fixes_withheld", n}});
  }
  return a;
}

bool NearHoldout(const JobData& data, double t) {
  // data.holdout is sorted by start: the windows starting (less 1 s) at or before t, latest
  // first (imposed windows may overlap one another).
  const auto& h = data.holdout;
  auto it = std::upper_bound(h.begin(), h.end(), t, [](double x, const eval::TimeWindow& w) {
    return x < w.start_s - 1.0;
  });
  for (int k = 0; k < 4 && it != h.begin(); ++k) {
    --it;
    if (t <= it->end_s + 1.0) return true;
  }
  return false;
}

nlohmann::json EstimatorJson(const Solution& s, const std::optional<Score>& score,
                             const std::optional<eval::HoldoutScore>& holdout) {
  nlohmann::json e = DiagnosticsJson(s.diagnostics);
  e["seconds"] = s.seconds;
  if (score) e["errors"] = ScoreToJson(*score);
  if (holdout) e["holdout"] = HoldoutToJson(*holdout);
  return e;
}

void WriteJson(const std::string& path, const nlohmann::json& doc) {
  io::WriteFileAtomically(path, doc.dump(2) + "\n");
}

namespace {
filter::KfOptions MakeKfOptions(const io::ProcessingConfig& c);
filter::KfInit MakeKfInit(const JobData& d);
}  // namespace

filter::KfOptions KfOptionsFor(const JobData& data) { return MakeKfOptions(data.config); }
filter::KfInit KfInitFor(const JobData& data) { return MakeKfInit(data); }

namespace {

filter::KfOptions MakeKfOptions(const io::ProcessingConfig& c) {
  filter::KfOptions o;
  o.mode = c.filter.mode;
  o.discretization = c.filter.discretization;
  o.estimate_scale_factors = c.filter.estimate_scale_factors;
  o.estimate_lever_arm = c.filter.estimate_lever_arm;
  o.covariance_interval_s = c.filter.covariance_interval_s;
  o.gnss = c.gnss_model;
  o.store_for_rts = true;
  return o;
}

// The KF's land-vehicle options (filter/vehicle.h) from the configuration; ZUPT and ZARU
// only with still intervals.
filter::VehicleOptions MakeVehicleOptions(const io::VehicleSettings& v,
                                          const std::vector<ins::StillInterval>& still,
                                          bool with_still) {
  filter::VehicleOptions o;
  static_cast<ins::VehicleModel&>(o) = v;
  if (with_still) {
    o.still_intervals = still;
  } else {
    o.zero_velocity = false;
    o.zero_angular_rate = false;
  }
  return o;
}

UpdateCounts Counts(const filter::ConstraintStats& c) { return {c.used, c.rejected, c.mean_nis}; }

// The vehicle diagnostics of a KF or RTS solution: the estimates of the last sensor record
// (the mounting and the odometer scale are constants: the forward pass's last estimate and
// the smoothed one agree), and the KF's update counts.
VehicleDiagnostics FilterVehicle(const io::VehicleSettings& v, const filter::KfOptions& o,
                                 const filter::FilterSolution& f,
                                 const filter::VehicleStats* stats) {
  VehicleDiagnostics d;
  if (stats != nullptr) {
    d.zupt = Counts(stats->zero_velocity);
    d.zero_rate = Counts(stats->zero_angular_rate);
    d.nhc = Counts(stats->non_holonomic);
    d.odometer = Counts(stats->odometer);
  }
  const filter::SensorRecord& r = f.sensors.back();
  d.mounting_rpy_rad = r.value.mounting_rpy_rad;
  d.mounting_estimated = o.vehicle.MountingObserved();
  if (o.vehicle.MountingObserved()) {
    // Roll is not a state: its std is the configured prior's.
    Vec3 sd = r.std.mounting_rpy_rad;
    sd.x() = v.mounting_std_rad.x();
    d.mounting_std_rad = sd;
  }
  if (o.vehicle.odometer.use) {
    d.odometer_scale = r.value.odometer_scale;
    if (o.vehicle.odometer.EstimateScale()) d.odometer_scale_std = r.std.odometer_scale;
  }
  return d;
}

filter::KfInit MakeKfInit(const JobData& d) {
  const io::ProcessingConfig& c = d.config;
  filter::KfInit init;
  init.nav = d.initial;
  init.pos_std_ned_m = c.initial_std.position_ned_m;
  init.vel_std_ned_mps = c.initial_std.velocity_ned_mps;
  init.att_std_rad = c.initial_std.attitude_ned_rad;
  init.sensors.gyro_bias = c.initial_sensor_errors.gyro_bias_rad_per_s;
  init.sensors.accel_bias = c.initial_sensor_errors.accel_bias_mps2;
  init.sensors.gyro_scale = c.initial_sensor_errors.gyro_scale;
  init.sensors.accel_scale = c.initial_sensor_errors.accel_scale;
  init.sensors.lever_arm_b = c.lever_arm_b_m;
  init.sensors_std.gyro_bias = c.initial_std.gyro_bias_rad_per_s;
  init.sensors_std.accel_bias = c.initial_std.accel_bias_mps2;
  init.sensors_std.gyro_scale = c.initial_std.gyro_scale;
  init.sensors_std.accel_scale = c.initial_std.accel_scale;
  init.sensors_std.lever_arm_b = c.filter.estimate_lever_arm ? Vec3::Constant(0.1) : Vec3::Zero();
  return init;
}

// The KF's per-epoch outputs in the writers' and scorers' form. Std records are written at
// the covariance steps (the sensor records' times), where the filter's std is fresh.
Solution ToSolution(const std::string& name, const filter::FilterSolution& f) {
  Solution s;
  s.name = name;
  s.trajectory = f.trajectory;
  s.sensor_records.reserve(f.sensors.size());
  s.std_records.reserve(f.sensors.size());
  s.std.reserve(f.sensors.size());
  size_t e = 0;
  for (const filter::SensorRecord& r : f.sensors) {
    io::ImuErrorRecord ier;
    ier.t_s = r.t_s;
    ier.gyro_bias_rad_per_s = r.value.gyro_bias;
    ier.accel_bias_mps2 = r.value.accel_bias;
    ier.gyro_scale = r.value.gyro_scale;
    ier.accel_scale = r.value.accel_scale;
    s.sensor_records.push_back(ier);
    while (e + 1 < f.trajectory.size() && f.trajectory[e].t_s < r.t_s - 1e-9) ++e;
    if (e >= f.nav_std.size()) continue;
    const filter::NavStd& ns = f.nav_std[e];
    io::StateStdRecord sr;
    sr.t_s = f.trajectory[e].t_s;
    sr.position_ned_m = ns.pos_ned_m.cast<double>();
    sr.velocity_ned_mps = ns.vel_ned_mps.cast<double>();
    sr.attitude_ned_rad = ns.att_rad.cast<double>();
    sr.gyro_bias_rad_per_s = r.std.gyro_bias;
    sr.accel_bias_mps2 = r.std.accel_bias;
    sr.gyro_scale = r.std.gyro_scale;
    sr.accel_scale = r.std.accel_scale;
    if (!s.std_records.empty() && s.std_records.back().t_s == sr.t_s) {
      s.std_records.back() = sr;
      s.std.back() = eval::EpochStd{sr.t_s, sr.position_ned_m, sr.velocity_ned_mps,
                                    sr.attitude_ned_rad};
      continue;
    }
    s.std_records.push_back(sr);
    s.std.push_back(eval::EpochStd{sr.t_s, sr.position_ned_m, sr.velocity_ned_mps,
                                   sr.attitude_ned_rad});
  }
  return s;
}

}  // namespace

FilterOutputs RunFilter(const JobData& data, bool rts) {
  Log& log = Log::Get();
  FilterOutputs out;
  filter::KfOptions opt = MakeKfOptions(data.config);
  opt.store_for_rts = rts;
  if (log.ProgressEnabled()) {
    opt.progress = [&log](double f) { log.Progress("forward KF", f); };
  }
  const io::VehicleSettings& veh = data.config.vehicle;
  opt.vehicle = MakeVehicleOptions(veh, data.still_intervals, true);
  // A streamed IMU: output at the covariance steps only (all the smoother's guess needs).
  opt.every_imu_epoch = !data.imu_stream;
  const auto t0 = Clock::now();
  const std::unique_ptr<imu::ImuSource> imu = OpenImu(data);
  const filter::KfResult kf =
      filter::RunForwardKf(*imu, data.gnss, MakeKfInit(data), data.config.noise, opt);
  out.kf = ToSolution("kf", kf);
  out.kf.seconds = SecondsSince(t0);
  KfGnssDiagnostics g;
  g.positions = {kf.gnss.used, kf.gnss.rejected, kf.gnss.mean_nis};
  g.in_outage = kf.gnss.in_outage;
  g.outside_span = kf.gnss.outside_span;
  g.gate_nis = kf.gnss.gate_nis;
  for (const auto& r : kf.gnss.rejected_epochs) g.rejected.emplace_back(r.t_s, r.nis);
  if (kf.gnss.velocity_used + kf.gnss.velocity_rejected > 0) {
    g.velocity = UpdateCounts{kf.gnss.velocity_used, kf.gnss.velocity_rejected,
                              kf.gnss.velocity_mean_nis};
  }
  {
    // Whiteness and scale of the KF's normalised GNSS innovations (docs/TUNING.md "Whiteness").
    std::vector<Eigen::Vector3d> z;
    for (const filter::GnssEpochStat& e : kf.gnss.epochs) {
      if (e.status == filter::GnssStatus::kUsed || e.status == filter::GnssStatus::kForced) {
        z.push_back(e.normalized.cast<double>());
      }
    }
    g.whiteness = TestWhitenessPerAxis(z);
    const std::vector<WhitenessReport>& w = g.whiteness;
    std::string coloured, scale;
    for (const WhitenessReport& x : w) {
      // Correlated innovations well inside their std (mean square < 0.5: the GNSS std
      // generous) leave the estimator conservative; warn only where they make it optimistic.
      if (x.coloured && x.test.mean_square >= 0.5) {
        coloured += fmt::format("{}{} (lag-1 autocorrelation {:.2f})", coloured.empty() ? "" : ", ",
                                x.axis, x.test.lag1_autocorrelation);
      }
      scale += fmt::format("{}{:.2f}", scale.empty() ? "" : "/", x.test.mean_square);
    }
    log.Detail("kf: normalised GNSS innovations, mean square N/E/D {} (1 = std fit)", scale);
    if (!coloured.empty() && !data.config.noise_auto) {
      log.Warn("the KF's GNSS innovations are correlated in time on {} (multipath, float "
               "solutions, an unmodelled lever arm or time offset): the std are then optimistic; "
               "`memsgins tune` estimates the noise, `--holdout` checks the result",
               coloured);
    }
  }
  out.kf.diagnostics.gnss = std::move(g);
  out.kf.diagnostics.state_size = kf.state_size;
  if (veh.Any()) out.kf.diagnostics.vehicle = FilterVehicle(veh, opt, kf, &kf.vehicle);
  log.Detail("kf: {} states, {} GNSS used, {} rejected, {:.2f} s", kf.state_size, kf.gnss.used,
             kf.gnss.rejected, out.kf.seconds);
  if (rts) {
    const auto t1 = Clock::now();
    const filter::RtsResult r = filter::RunRts(kf);
    out.rts = ToSolution("rts", r);
    out.rts->seconds = SecondsSince(t1);
    out.rts->diagnostics.rts_storage_mib = static_cast<double>(kf.rts.Bytes()) / (1 << 20);
    if (veh.Any()) out.rts->diagnostics.vehicle = FilterVehicle(veh, opt, r, nullptr);
  }
  return out;
}

std::vector<ins::StillInterval> DetectStillIntervals(const JobData& data) {
  const io::ProcessingConfig& c = data.config;
  ins::StillDetectorOptions o = c.vehicle.still_detector;
  o.llh = data.initial.llh;
  o.use_odometer = c.vehicle.odometer.use;
  imu::ImuNoise noise = c.noise;
  imu::ImuSeries imu = data.imu;
  const bool first_pass = c.filter.mode != io::FilterMode::kInsOnly && !data.gnss.empty();
  if (!first_pass) {
    // Only the configured biases are known: their initial std is the prior.
    o.gyro_bias_rad_per_s = c.initial_sensor_errors.gyro_bias_rad_per_s;
    o.accel_bias_mps2 = c.initial_sensor_errors.accel_bias_mps2;
    noise.gyro_bias_std = noise.gyro_bias_std.cwiseMax(c.initial_std.gyro_bias_rad_per_s);
    noise.accel_bias_std = noise.accel_bias_std.cwiseMax(c.initial_std.accel_bias_mps2);
    return ins::DetectStill(imu, noise, o).intervals;
  }
  // First pass: KF and RTS with the other vehicle constraints.
  filter::KfOptions opt = MakeKfOptions(c);
  opt.store_for_rts = true;
  opt.vehicle = MakeVehicleOptions(c.vehicle, {}, false);
  const filter::KfResult kf = filter::RunForwardKf(data.imu, data.gnss, MakeKfInit(data), c.noise, opt);
  const filter::RtsResult rts = filter::RunRts(kf);
  const filter::FilterSolution& ref = rts;
  // The IMU less the smoothed biases (scale factors as estimated), records before the
  // solution's first epoch with its first biases.
  std::vector<Vec3> bg_std, ba_std;
  for (size_t k = 0; k < imu.size(); ++k) {
    const filter::SensorRecord& r = filter::SensorAt(ref.sensors, imu[k].t_s);
    const double dt = k > 0 ? imu[k].t_s - imu[k - 1].t_s : imu[1].t_s - imu[0].t_s;
    imu[k] = imu::CorrectImu(imu[k], dt,
                             imu::MakeImuCorrection(r.value.gyro_bias, r.value.accel_bias,
                                                    r.value.gyro_scale, r.value.accel_scale));
  }
  for (const filter::SensorRecord& r : ref.sensors) {
    bg_std.push_back(r.std.gyro_bias);
    ba_std.push_back(r.std.accel_bias);
  }
  // The bias prior: the noise's in-run std and the median std the smoother left.
  auto median = [](std::vector<Vec3> v) {
    Vec3 m;
    for (int i = 0; i < 3; ++i) {
      std::vector<double> a;
      for (const Vec3& x : v) a.push_back(x[i]);
      std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
      m[i] = a[a.size() / 2];
    }
    return m;
  };
  const Vec3 bg_m = median(bg_std), ba_m = median(ba_std);
  noise.gyro_bias_std = (noise.gyro_bias_std.cwiseAbs2() + bg_m.cwiseAbs2()).cwiseSqrt();
  noise.accel_bias_std = (noise.accel_bias_std.cwiseAbs2() + ba_m.cwiseAbs2()).cwiseSqrt();
  // The reference speed over the ground and its std (the norm of the velocity std).
  o.reference_speed.reserve(ref.trajectory.size());
  for (size_t k = 0; k < ref.trajectory.size(); ++k) {
    ins::ReferenceSpeed s;
    s.t_s = ref.trajectory[k].t_s;
    s.speed_mps = ref.trajectory[k].v_n.norm();
    s.std_mps = k < ref.nav_std.size() ? ref.nav_std[k].vel_ned_mps.cast<double>().norm() : 0.0;
    o.reference_speed.push_back(s);
  }
  Log::Get().Detail("still detection: first pass (KF, RTS) for the biases and the speed veto; "
                    "bias prior gyro {:.2f} deg/h, accel {:.1f} mGal",
                    noise.gyro_bias_std.maxCoeff() * math::kRadToDeg * 3600.0,
                    noise.accel_bias_std.maxCoeff() * 1e5);
  return ins::DetectStill(imu, noise, o).intervals;
}

void WriteStillIntervals(const std::string& path, const std::vector<ins::StillInterval>& iv) {
  std::string text =
      "# still intervals found by the detector (ins/still_detector.h), before the estimators' "
      "margins\n# t_start_s t_end_s duration_s   (GPS seconds of week, s)\n";
  for (const ins::StillInterval& w : iv) {
    text += fmt::format("{:.4f} {:.4f} {:.4f}\n", w.t_start_s, w.t_end_s, w.t_end_s - w.t_start_s);
  }
  io::WriteFileAtomically(path, text);
}

nlohmann::json VehicleJson(const JobData& data) {
  const io::VehicleSettings& v = data.config.vehicle;
  if (!v.Any()) return nullptr;
  nlohmann::json j = {{"zupt", v.zero_velocity},
                      {"zero_rate", v.zero_angular_rate},
                      {"nhc", v.non_holonomic},
                      {"odometer", v.odometer.use},
                      {"estimate_mounting", v.estimate_mounting},
                      {"mounting_rpy_deg", DegreesJson(v.mounting_rpy_rad)},
                      {"lever_arm_frd_m", nlohmann::json::array({v.constraint_point_b_m.x(),
                                                                 v.constraint_point_b_m.y(),
                                                                 v.constraint_point_b_m.z()})}};
  if (v.Still()) {
    j["still_intervals"] = {{"count", data.still_intervals.size()},
                            {"total_s", ins::TotalStillDuration(data.still_intervals)},
                            {"file", "still_intervals.txt"},
                            {"detection_s", data.still_detection_s}};
  }
  return j;
}

}  // namespace memsgins::pipeline

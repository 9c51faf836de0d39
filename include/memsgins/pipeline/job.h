// One configured job end to end: read the inputs a configuration names, compensate the
// deterministic sensor errors, run the estimators, write their files and score them. The CLI,
// the benchmarks and the Monte Carlo driver all go through here.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "memsgins/eval/holdout.h"
#include "memsgins/eval/metrics.h"
#include "memsgins/filter/kf.h"
#include "memsgins/imu/error_model.h"
#include "memsgins/imu/imu_sample.h"
#include "memsgins/imu/imu_source.h"
#include "memsgins/io/imu_reader.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/nav_state.h"
#include "memsgins/ins/still_detector.h"
#include "memsgins/io/config.h"
#include "memsgins/io/solution_files.h"
#include "memsgins/pipeline/diagnostics.h"

namespace memsgins::pipeline {

// The inputs of a job, read and prepared.
// An IMU file the estimators read again at each pass instead of holding it (LoadJob with
// stream_imu): the readers of the configuration's IMU format with its options, and the
// calibration compensation (imu::ImuCompensator) applied to each record as it is read.
struct ImuStream {
  io::ImuReaderFactory open;
  std::optional<imu::ImuErrorModel> calibration;
  double nominal_dt_s = 0.0;
  imu::ImuSpan span;  // the file's window, as the first reading found it
};

struct JobData {
  io::ProcessingConfig config;
  imu::ImuSeries imu;             // inside the time window, calibration compensated when asked
                                  // (empty when imu_stream is set)
  std::optional<ImuStream> imu_stream;
  ins::GnssSeries gnss_all;       // every fix read inside the IMU span
  ins::GnssSeries gnss;           // the fixes the estimators may use (imposed outages and the
                                  // std threshold removed)
  std::vector<eval::TimeWindow> imposed_outages;  // from the configuration
  // Withheld-GNSS validation: every window whose fixes the estimators never see and which are
  // scored as the reference (pipeline ScoreHoldoutOf): the --holdout windows and the imposed
  // outages, sorted by time; holdout_source[i] is "holdout" or "gnss.outages".
  std::vector<eval::TimeWindow> holdout;
  std::vector<std::string> holdout_source;
  ins::GnssSeries withheld;       // the fixes inside `holdout` (inside the IMU span, std
                                  // threshold applied): the reference of the scoring
  std::vector<eval::TimeWindow> outages;          // every gap of `gnss` (scored as outages)
  ins::Trajectory truth;          // empty without a truth file
  ins::NavState initial;          // the IMU centre at imu.front().t_s
  bool compensated = false;       // calibration values removed from the increments
  std::string alignment;          // the alignment method, empty when the attitude was given
  // Land vehicles with ZUPT or ZARU (config.vehicle.Still()): the still intervals both
  // estimators use (DetectStillIntervals), and the time their detection took.
  std::vector<ins::StillInterval> still_intervals;
  double still_detection_s = 0.0;
  // `imu_noise: auto` / `gnss.std_scale_ned: auto`: the estimation's result (pipeline/tune.h
  // NoiseTuningResult::ToJson), already applied to config and to the fixes' std; null otherwise.
  nlohmann::json noise_tuning;
};

// What --holdout asks for: windows given as text, or placed automatically.
struct HoldoutRequest {
  bool automatic = false;                  // --holdout auto (eval::PlaceAutoHoldout)
  std::vector<eval::TimeWindow> windows;   // --holdout t0:len,... (GPS seconds of week, s)
  bool Any() const { return automatic || !windows.empty(); }
};
// Parses --holdout's text: "auto", or "t0:len,t0:len,..." with t0 in the GNSS file's time
// scale (GPS seconds of week) and len > 0 [s]. Throws memsgins::Error naming --holdout.
HoldoutRequest ParseHoldout(const std::string& text);

// Reads and checks every input of the configuration. Throws memsgins::Error. With
// stream_imu, an IMU file of a streamed format (io::CanStreamImu: i2Nav files) is read once to
// be checked (its first records kept for the alignment, then dropped) and left on disk for the
// estimators to stream (JobData::imu_stream) when no land-vehicle constraint is on (the still
// detection holds the records); otherwise, and for the other formats, it is read whole.
// With a holdout request, the windows are checked against the data (inside the span where the
// IMU and the GNSS both are, not overlapping each other or an imposed outage, at least one
// fix left before the first window once the estimators start and one after) or placed
// (automatic); their fixes leave data.gnss and go to data.withheld. Bad windows throw an
// Error naming --holdout.
JobData LoadJob(const io::ProcessingConfig& config, bool stream_imu = false,
                const HoldoutRequest& holdout = {});
// The IMU records as the estimators read them: over data.imu, or from data.imu_stream's file
// (the source must not outlive data).
std::unique_ptr<imu::ImuSource> OpenImu(const JobData& data);
// First and last record times and count of the records the estimators read.
imu::ImuSpan ImuSpanOf(const JobData& data);
// The same from data already in memory (the Monte Carlo driver's simulated sets).
JobData PrepareJob(const io::ProcessingConfig& config, imu::ImuSeries imu, ins::GnssSeries gnss,
                   ins::Trajectory truth, const HoldoutRequest& holdout = {});

// The still intervals of a job for ZUPT / ZARU. No IMU test can tell standing still from
// driving at constant speed on a smooth road (ins/still_detector.h), so the detection has two
// passes: the KF and its RTS pass with every configured vehicle constraint except ZUPT and
// ZARU give the sensor biases and the speed with its std; then ins::DetectStill runs on the
// IMU less those biases (their remaining std as the detector's bias prior), with that speed
// as the reference-speed veto and config.vehicle.still_detector's settings. Without GNSS the
// first pass is skipped (no veto, biases as configured). PrepareJob calls this when ZUPT or
// ZARU is on.
std::vector<ins::StillInterval> DetectStillIntervals(const JobData& data);

// DIR/still_intervals.txt: a header naming the columns, then one interval a line,
// `t_start_s t_end_s duration_s` (GPS seconds of week; the KF and the smoother shrink each
// by vehicle.still_margin_s at both ends before use).
void WriteStillIntervals(const std::string& path, const std::vector<ins::StillInterval>& intervals);

// The vehicle block of summary.json / comparison.json: the constraints switched on, the still
// intervals (count, total duration, file) and the detection time; null when no vehicle
// constraint is on.
nlohmann::json VehicleJson(const JobData& data);

// Imposed outage windows inside [t0, t1]: the explicit ones, then the periodic ones.
std::vector<eval::TimeWindow> ExpandOutages(const io::OutageSettings& outages, double t0_s,
                                            double t1_s);

// One estimator's solution in the form the writers and the scoring take.
struct Solution {
  std::string name;                          // "kf", "rts", "fg": the output file prefix
  ins::Trajectory trajectory;                // IMU rate
  std::vector<eval::EpochStd> std;           // at the std epochs (a subset of the trajectory's)
  std::vector<io::StateStdRecord> std_records;
  std::vector<io::ImuErrorRecord> sensor_records;
  double seconds = 0.0;                      // wall time of this estimator
  // Non-empty when the estimator failed numerically (the smoother's SolverStatus::kFailed):
  // why. The solution is then empty and must not be written or scored.
  std::string failure;
  bool Failed() const { return !failure.empty(); }
  // Estimator-specific statistics (pipeline/diagnostics.h); with land-vehicle constraints
  // diagnostics.vehicle holds the update / factor counts, the mounting and odometer scale.
  Diagnostics diagnostics;
};

// Writes DIR/<name>.nav, DIR/<name>_std.txt, DIR/<name>_imu_errors.txt.
void WriteSolution(const Solution& solution, const std::string& dir);
// The same with the trajectory in every format of data.config.output.formats (.nav, .csv,
// .kml with data.outages highlighted, .sbet; io/trajectory_export.h); nav_written: the .nav
// file was streamed already (the trajectory may then be empty when no other format wants it).
void WriteSolution(const Solution& solution, const std::string& dir, const JobData& data,
                   bool nav_written = false);

// Errors against the truth, per-outage drift and NEES (null JSON without a truth).
struct Score {
  eval::ErrorStats stats;
  std::vector<eval::OutageDrift> drifts;
  double outage_rms_of_max_horizontal_m = 0.0;
  eval::NeesStats nees;
  std::vector<eval::EpochError> errors;
};
std::optional<Score> ScoreSolution(const Solution& solution, const JobData& data);
nlohmann::json ScoreToJson(const Score& score);

// The forward KF's options and initial state for a job, as RunFilter uses them (the
// land-vehicle options apart: RunFilter adds them with the job's still intervals).
filter::KfOptions KfOptionsFor(const JobData& data);
filter::KfInit KfInitFor(const JobData& data);

// The solution against the withheld fixes of data.holdout (eval::ScoreHoldout with the
// configuration's lever arm); nullopt when there are no holdout windows.
std::optional<eval::HoldoutScore> ScoreHoldoutOf(const Solution& solution, const JobData& data);
// The `holdout` block of an estimator in summary.json / comparison.json.
nlohmann::json HoldoutToJson(const eval::HoldoutScore& score);
// An estimator's block of summary.json / comparison.json: its diagnostics (DiagnosticsJson),
// its wall time, its errors against the truth and its holdout scores when there are any.
nlohmann::json EstimatorJson(const Solution& solution, const std::optional<Score>& score,
                             const std::optional<eval::HoldoutScore>& holdout);
// The top-level list of the holdout windows: start_s, end_s, source, fixes_withheld.
nlohmann::json HoldoutWindowsJson(const JobData& data);
// The solution's trajectory is needed at these times only for the holdout scoring (a streamed
// smoother output keeps just these epochs): inside a holdout window or within 1 s of one.
bool NearHoldout(const JobData& data, double t_s);

// The forward KF (and its RTS pass when rts is set) on a job.
struct FilterOutputs {
  Solution kf;
  std::optional<Solution> rts;
};
FilterOutputs RunFilter(const JobData& data, bool rts);

// The factor-graph smoother on a job, initialised from a KF or RTS solution. With on_epoch
// the dense output goes there epoch by epoch, in time order, and the returned trajectory is
// empty (a writer streaming it to disk); std and sensor records are at the nodes either way.
Solution RunSmoother(const JobData& data, const Solution& initial_guess,
                     const std::function<void(const ins::NavState&)>& on_epoch = {});

// Exit codes of the commands (README "Using memsgins"): 0 done; 1 a command-line usage
// error (CLI11); 2 bad input or misuse (memsgins::Error); 3 an internal error; 4 the
// smoother failed numerically and the KF (and RTS) results were written in its place.
constexpr int kExitSmootherFailed = 4;

// Writes a JSON document atomically.
void WriteJson(const std::string& path, const nlohmann::json& doc);

}  // namespace memsgins::pipeline

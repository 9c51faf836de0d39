// `memsgins tune`: the noise settings learned from the mission's own data by maximum
// likelihood of the forward KF's GNSS innovations (tune/noise_likelihood.h, docs/TUNING.md),
// and a tuned configuration the other commands take as is.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "memsgins/io/config.h"
#include "memsgins/pipeline/job.h"
#include "memsgins/tune/noise_likelihood.h"

namespace memsgins::pipeline {

struct TuneArgs {
  std::string config_path;
  std::string out_dir;
  std::string holdout;  // --holdout WINDOWS: fixes withheld from the estimation as well
};
// Writes DIR/config_tuned.yaml (the input configuration, any kind, in the memsgins format
// with the tuned noise and GNSS std factors, output folder DIR) and DIR/tune.json.
int RunTuneCommand(const TuneArgs& args);

// One tuned number, in the configuration's units.
struct TunedValue {
  std::string name;      // "gyro white noise (ARW)", "GNSS fixed std north", ...
  std::string unit;      // "deg/sqrt(h)", "x" (a factor), ...
  double config = 0.0;   // the configured value (largest axis for per-axis values)
  double tuned = 0.0;
  double factor = 1.0;   // tuned / config (on the std)
  double relative_std = 0.0;  // 1-sigma of the factor, relative (from the log-likelihood's
                              // curvature)
  bool kept = false;          // not informed by the data (1-sigma > 50 %): the configured value
};

// WhitenessReport, TestWhitenessPerAxis, WhitenessJson: pipeline/diagnostics.h.

struct NoiseTuningResult {
  imu::ImuNoise noise;                  // tuned
  io::GnssInputSettings gnss_input;     // with the tuned std factors
  std::vector<TunedValue> values;
  double log_likelihood_config = 0.0;   // of the forward KF's innovations, configured noise
  double log_likelihood_tuned = 0.0;    // the same KF with the tuned noise
  int used_epochs = 0;
  int outer_iterations = 0;             // recordings (KF runs) along the way
  int evaluations = 0;                  // of the linear likelihood
  std::vector<WhitenessReport> whiteness;  // of the tuned KF's normalised innovations
  double seconds = 0.0;
  nlohmann::json ToJson() const;
};

// Runs the estimation on a prepared job (its IMU in memory or streamed). Land-vehicle updates
// are left out of the likelihood (a note says so). Throws memsgins::Error when the job has no
// GNSS update to learn from.
struct TuneScope {
  bool imu = true;   // the IMU noise sources
  bool gnss = true;  // the GNSS std factors
};
NoiseTuningResult TuneNoise(const JobData& data, const TuneScope& scope = {});

// The table of a result for the terminal, and its warnings (coloured innovations, no gain).
std::string FormatTuning(const NoiseTuningResult& r);
void WarnAboutTuning(const NoiseTuningResult& r);

// The configuration with the tuned noise and GNSS std factors in place.
io::ProcessingConfig WithTunedNoise(io::ProcessingConfig config, const NoiseTuningResult& r);

}  // namespace memsgins::pipeline

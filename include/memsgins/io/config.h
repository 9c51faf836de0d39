// One processing job as plain data, read from YAML: memsgins's own format, or a KF-GINS or
// OB_GINS configuration file as those tools' users already have them (docs/CONFIG.md gives
// every key, its unit and its default). Everything here is SI (rad, m, s); datasheet units
// are converted on reading by imu/units.h. The pipeline maps these settings onto the
// estimators' own option structs.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "memsgins/imu/error_model.h"
#include "memsgins/ins/alignment.h"
#include "memsgins/ins/models.h"
#include "memsgins/io/imu_csv.h"
#include "memsgins/math/so3.h"

namespace memsgins::io {

using math::Vec3;

enum class ConfigKind { kMemsgins, kKfGins, kObGins };

// Where the initial position comes from.
enum class PositionSource {
  kGiven,     // InitialState::llh, the IMU centre
  kFirstGnss  // the first GNSS fix at or after the start time, moved from the antenna to the
              // IMU centre by the lever arm (OB_GINS); llh is then unused
};

struct InitialState {
  PositionSource position_source = PositionSource::kGiven;
  Vec3 llh = Vec3::Zero();  // latitude [rad], longitude [rad], ellipsoidal height [m]
  Vec3 v_n = Vec3::Zero();  // NED [m/s]
  // ZYX roll, pitch, yaw [rad]; absent = the pipeline aligns (attitude "auto").
  std::optional<Vec3> rpy_rad;
};

// 1-sigma of the initial state.
struct InitialStd {
  Vec3 position_ned_m = Vec3::Constant(1.0);
  Vec3 velocity_ned_mps = Vec3::Constant(0.1);
  Vec3 attitude_ned_rad = Vec3::Constant(0.01);  // phi along N, E, D (docs/CONVENTIONS.md)
  Vec3 gyro_bias_rad_per_s = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  Vec3 gyro_scale = Vec3::Zero();  // dimensionless
  Vec3 accel_scale = Vec3::Zero();
};

// Initial estimates of the sensor errors the estimators carry as states.
struct SensorErrorValues {
  Vec3 gyro_bias_rad_per_s = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  Vec3 gyro_scale = Vec3::Zero();  // dimensionless (1e-6 = 1 ppm)
  Vec3 accel_scale = Vec3::Zero();
};

struct InputPaths {
  std::string imu;               // mandatory (except with InputFormat::kGnssInsSim)
  std::string gnss;              // empty = none (INS only)
  std::string truth_nav;         // optional reference trajectory (.nav), empty = none
  std::string truth_imu_errors;  // optional reference IMU-error file, empty = none
  std::string output_dir;        // mandatory
  std::string gnss_ins_sim_dir;  // InputFormat::kGnssInsSim: the simulator's output folder
};

// Where the inputs come from: the files named by InputPaths (the IMU as an i2Nav file or a
// generic column file, the GNSS as an i2Nav or RTKLIB file), or one gnss-ins-sim output folder
// holding IMU, GNSS and truth (io/gnss_ins_sim.h).
enum class InputFormat { kFiles, kGnssInsSim };
enum class GnssFormat { kI2nav, kRtklibPos };
enum class OutputFormat { kNav, kCsv, kKml, kSbet };

struct GnssInputSettings {
  GnssFormat format = GnssFormat::kI2nav;
  std::vector<int> quality;           // RTKLIB Q values kept; empty = all
  std::array<double, 7> min_std_m{};  // RTKLIB: lower bound of the std per Q (index 1..6)
  double leap_seconds = 18.0;         // RTKLIB UTC/JST time columns: GPS - UTC
  // RTKLIB velocity std [m/s] NED for the epochs whose file std is 0 or absent
  // (input.gnss_velocity_std_mps); nullopt = the file's std is needed.
  std::optional<Vec3> velocity_std_ned_mps;
  // Factors on the std of every fix per axis N, E, D (gnss.std_scale_ned), and on top of it per
  // RTKLIB quality class (gnss.std_scale_by_quality; index = Q, 0 = unknown quality), applied
  // after the floors of min_std_m: what `memsgins tune` estimates.
  Vec3 std_scale_ned = Vec3::Ones();
  std::array<Vec3, 7> std_scale_by_quality = {Vec3::Ones(), Vec3::Ones(), Vec3::Ones(),
                                              Vec3::Ones(), Vec3::Ones(), Vec3::Ones(),
                                              Vec3::Ones()};
  // The factor for a fix of quality q (0 = unknown).
  Vec3 StdScale(int q) const {
    return std_scale_ned.cwiseProduct(std_scale_by_quality[q >= 0 && q < 7 ? q : 0]);
  }
};
// The names of the quality classes in gnss.std_scale_by_quality (index = RTKLIB Q).
const char* QualityClassName(int q);

struct GnssInsSimSettings {
  int run = 0;                                // the run's sensor files (gyro-<run>.csv, ...)
  Vec3 gnss_std_ned_m = Vec3(5.0, 5.0, 7.0);  // std given to its GPS fixes
  double time_offset_s = 0.0;                 // added to its times (they start at 0)
};

struct OutputSettings {
  // Trajectory files written per estimator beside the std and IMU-error files:
  // <name>.nav, <name>.csv, <name>.kml, <name>.sbet (io/trajectory_export.h).
  std::vector<OutputFormat> formats{OutputFormat::kNav};
  int kml_max_points = 20000;  // the KML track is decimated to at most this many points
  bool kml_outages = true;     // the GNSS outages as separate, highlighted tracks
};

using OutageWindow = ins::TimeWindow;

// GNSS outages imposed on the data: explicit windows plus, when period_s > 0, one outage of
// periodic_duration_s every period_s seconds from periodic_start_s on (OB_GINS's
// outagetime / outagelen / outageperiod).
struct OutageSettings {
  std::vector<OutageWindow> windows;
  double periodic_start_s = 0.0;
  double periodic_duration_s = 0.0;
  double period_s = 0.0;  // 0 = no periodic outages
};

// The models both estimators share (ins/models.h).
using FilterMode = ins::AidingMode;
using ins::Discretization;
using ins::RobustLoss;

struct FilterSettings {
  FilterMode mode = FilterMode::kGnssCompensated;
  Discretization discretization = Discretization::kTrapezoidal;
  bool estimate_scale_factors = false;
  bool estimate_lever_arm = false;
  // Covariance propagation interval [s]; 0 = every IMU sample.
  double covariance_interval_s = 0.1;
  bool run_rts = true;
};

enum class SmootherInit { kKf, kRts };

struct SmootherSettings {
  bool enabled = true;
  double node_interval_s = 0.0;  // 0 = a node at every GNSS epoch
  bool earth_rotation = true;
  SmootherInit init_from = SmootherInit::kRts;
  int max_iterations = 50;
  bool compute_covariance = true;
  // OB_GINS: chi-square (3 dof, 95 %) reweighting of GNSS outliers, and its sliding-window
  // length in nodes (recorded; memsgins solves the whole mission in one batch).
  bool outlier_culling = false;
  int sliding_window_nodes = 0;
};

// Settings of the initial alignment the pipeline runs when no initial attitude is given
// (ins::AlignmentOptions; the defaults are its own). Pedestrians walk at 1-1.5 m/s and seldom
// stand still for long: lower both for them.
struct AlignmentSettings {
  double min_gnss_speed_mps = 2.0;  // GNSS course: consecutive fixes faster than this
  double min_still_s = 5.0;         // shorter still starts are not used for levelling
  // How far the heading may differ from the GNSS course beyond the track's own noise
  // (sideslip, IMU mounting yaw; a hand-held device points tens of degrees off its path) [rad].
  double course_model_std_rad = ins::AlignmentOptions{}.course_model_std_rad;
};

// Land-vehicle constraints (ins/models.h VehicleModel, which both estimators embed), all off
// by default; the odometer reads the IMU file's wheel-speed column(s) (imu_columns 8 or 9).
// CLI: --vehicle car | none.
using VehicleSettings = ins::VehicleModel;

struct ProcessingConfig {
  ConfigKind kind = ConfigKind::kMemsgins;
  std::string source_path;            // the file it was read from
  std::vector<std::string> warnings;  // "file:line: unknown key 'x' ignored", ...

  InputPaths paths;
  InputFormat input_format = InputFormat::kFiles;
  int imu_columns = 7;              // 7, 8 or 9 (odometer columns)
  double imu_rate_hz = 0.0;         // nominal rate, > 0
  bool imu_input_is_rates = false;  // columns hold rad/s and m/s^2 instead of increments
  // A generic column IMU file (io/imu_csv.h) instead of the i2Nav layout.
  std::optional<ImuColumnFormat> imu_format;
  // IMU gaps longer than 1.5 nominal intervals and up to this are bridged with a warning;
  // longer ones are refused.
  double imu_max_gap_s = 0.1;
  GnssInputSettings gnss_input;
  GnssInsSimSettings gnss_ins_sim;
  OutputSettings output;
  double start_time_s = -std::numeric_limits<double>::infinity();
  double end_time_s = std::numeric_limits<double>::infinity();

  std::optional<InitialState> initial_state;  // absent = align
  InitialStd initial_std;
  SensorErrorValues initial_sensor_errors;
  imu::ImuNoise noise;
  // Estimate the noise from the mission before processing (pipeline/tune.h): the IMU noise
  // (`imu_noise: auto`, or `imu_noise.auto: true`: noise is then the starting point) and the
  // GNSS std factors (`gnss.std_scale_ned: auto`). memsgins configs only.
  bool noise_auto = false;
  bool gnss_std_auto = false;
  // Calibration values compensated before the INS: only the deterministic part (bias, scale
  // factor, misalignment, nonlinearity) is used. memsgins configs only.
  std::optional<imu::ImuErrorModel> calibration;

  Vec3 lever_arm_b_m = Vec3::Zero();  // GNSS antenna in body FRD [m]
  // The GNSS measurement model of both estimators (ins/models.h): filter.gating_probability,
  // smoother.robust_loss and robust_loss_scale in the file.
  ins::GnssModel gnss_model;
  double gnss_threshold_m = std::numeric_limits<double>::infinity();  // fixes with a larger
                                                                      // std are skipped
  OutageSettings outages;
  FilterSettings filter;
  SmootherSettings smoother;
  VehicleSettings vehicle;
  AlignmentSettings alignment;
};

// `memsgins ... --vehicle car` for any configuration kind: ZUPT, ZARU and NHC on and the
// mounting's pitch and yaw estimated, every other vehicle value as configured (or its
// default, docs/CONFIG.md); "none" switches every vehicle constraint off, the odometer
// included. Throws memsgins::Error naming the valid presets for another name.
void ApplyVehiclePreset(const std::string& name, ProcessingConfig* config);
std::vector<std::string> VehiclePresetNames();

// Reads and validates a configuration, detecting its kind: a top-level "memsgins" key (the
// format version) = memsgins; "imupath" = KF-GINS; "imufile" = OB_GINS. Relative paths resolve
// against the configuration file's folder. Throws InputError(path, line, ...) naming the key
// and the expectation on any bad value, missing mandatory key, or (memsgins format) unknown
// key, with the nearest valid key suggested; unknown keys of KF-GINS / OB_GINS files are only
// warnings.
ProcessingConfig LoadConfig(const std::string& path);

// Writes config in the memsgins format (atomically); LoadConfig reads back the same values.
// Paths inside the file's folder are written relative to it, others absolute.
void SaveConfig(const ProcessingConfig& config, const std::string& path);

const char* ToString(ConfigKind kind);
const char* ToString(FilterMode mode);
const char* ToString(Discretization d);
const char* ToString(RobustLoss loss);
const char* ToString(SmootherInit init);
const char* ToString(InputFormat f);
const char* ToString(GnssFormat f);
const char* ToString(OutputFormat f);

}  // namespace memsgins::io

// libFuzzer target: io::ReadGnssInsSimFolder on a folder made from arbitrary bytes. The first
// byte picks the options (GNSS and truth read or not, a nominal rate and gap limit, a time
// window); the rest is cut at '\x1e' bytes into the folder's files in the order of kFiles,
// so an input with fewer parts leaves the later files missing (and "\x1e\x1e" writes one
// empty). Every IMU record returned must be finite and after the previous one, every GNSS
// std the configured one, every truth state finite.
#include <cmath>
#include <filesystem>
#include <string_view>

#include "fuzz_util.h"
#include "memsgins/io/gnss_ins_sim.h"

namespace {

constexpr const char* kFiles[] = {"time.csv",     "gyro-0.csv",  "accel-0.csv",
                                  "gps_time.csv", "gps-0.csv",   "gps_visibility.csv",
                                  "ref_pos.csv",  "ref_vel.csv", "ref_att_euler.csv"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace memsgins;
  if (size < 1) return 0;
  const uint8_t a = data[0];
  const std::filesystem::path dir = fuzz::ScratchDir() / "gnss_ins_sim";
  std::filesystem::create_directories(dir);
  for (const char* f : kFiles) std::filesystem::remove(dir / f);
  std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  for (const char* f : kFiles) {
    if (rest.empty()) break;
    const size_t cut = rest.find('\x1e');
    const std::string_view part = rest.substr(0, cut);
    fuzz::WriteInput(std::string("gnss_ins_sim/") + f,
                     reinterpret_cast<const uint8_t*>(part.data()), part.size());
    rest = cut == std::string_view::npos ? std::string_view() : rest.substr(cut + 1);
  }
  io::GnssInsSimReadOptions opt;
  opt.read_gnss = (a & 1) != 0;
  opt.read_truth = (a & 2) != 0;
  if ((a & 4) != 0) opt.nominal_rate_hz = 100.0;
  if ((a & 8) != 0) opt.max_gap_s = 0.05;
  if ((a & 16) != 0) {
    opt.start_s = 0.5;
    opt.end_s = 2.0;
  }
  if ((a & 32) != 0) opt.time_offset_s = 345600.0;
  opt.run = (a & 64) != 0 ? 1 : 0;  // run 1: the "-0" files are not its files
  fuzz::ExpectOnlyMemsginsErrors("gnss_ins_sim_fuzz", [&] {
    const io::GnssInsSimData d = io::ReadGnssInsSimFolder(dir.string(), opt);
    bool ok = !d.imu.empty();
    for (size_t i = 0; i < d.imu.size(); ++i) {
      ok = ok && std::isfinite(d.imu[i].t_s) && (i == 0 || d.imu[i].t_s > d.imu[i - 1].t_s) &&
           d.imu[i].dtheta_rad.allFinite() && d.imu[i].dv_mps.allFinite();
    }
    for (const ins::GnssSample& g : d.gnss) {
      ok = ok && std::isfinite(g.t_s) && g.llh.allFinite() && g.std_ned_m == opt.gnss_std_ned_m;
    }
    for (const ins::NavState& s : d.truth) {
      ok = ok && std::isfinite(s.t_s) && s.llh.allFinite() && s.v_n.allFinite() &&
           s.q_nb.coeffs().allFinite();
    }
    if (!ok) {
      std::fprintf(stderr,
                   "gnss_ins_sim_fuzz: FINDING: a record is not finite, not in time "
                   "order or has another std\n");
      std::abort();
    }
  });
  return 0;
}

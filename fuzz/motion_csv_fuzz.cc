// libFuzzer target: sim::ParseGnssInsSimMotion (gnss-ins-sim motion-definition CSV) on
// arbitrary text, in memory. Only memsgins::Error may come out; a profile that parses must
// last a finite, non-negative time from a finite start and be finite at its start and end.
#include <cmath>

#include "fuzz_util.h"
#include "memsgins/sim/motion_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace memsgins;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz::ExpectOnlyMemsginsErrors("motion_csv_fuzz", [&] {
    const sim::MotionProfile p = sim::ParseGnssInsSimMotion(text, "motion.csv");
    bool ok = std::isfinite(p.duration_s) && p.duration_s >= 0.0 && p.llh0.allFinite();
    if (ok) {
      for (const double t : {0.0, 0.5 * p.duration_s, p.duration_s}) {
        const sim::MotionSample s = p.At(t);
        ok = ok && s.rpy_rad.allFinite() && s.rpy_rate_rad_per_s.allFinite() &&
             s.v_b_mps.allFinite() && s.a_b_mps2.allFinite();
      }
    }
    if (!ok) {
      std::fprintf(stderr, "motion_csv_fuzz: FINDING: a motion profile with non-finite values\n");
      std::abort();
    }
  });
  return 0;
}

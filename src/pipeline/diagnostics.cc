#include "memsgins/pipeline/diagnostics.h"

#include <cmath>

namespace memsgins::pipeline {
namespace {

nlohmann::json CountsJson(const UpdateCounts& c) {
  return {{"used", c.used}, {"rejected", c.rejected}, {"mean_nis", c.mean_nis}};
}

nlohmann::json GnssJson(const KfGnssDiagnostics& g) {
  nlohmann::json j = {{"used", g.positions.used},
                      {"rejected", g.positions.rejected},
                      {"in_outage", g.in_outage},
                      {"outside_span", g.outside_span},
                      {"mean_nis", g.positions.mean_nis},
                      {"gate_nis", std::isfinite(g.gate_nis) ? nlohmann::json(g.gate_nis)
                                                             : nlohmann::json(nullptr)}};
  nlohmann::json rejected = nlohmann::json::array();
  for (const auto& [t_s, nis] : g.rejected) rejected.push_back({{"t_s", t_s}, {"nis", nis}});
  j["rejected_epochs"] = rejected;
  if (g.velocity) j["velocity"] = CountsJson(*g.velocity);
  j["whiteness"] = WhitenessJson(g.whiteness);
  return j;
}

nlohmann::json SolverJson(const SolverDiagnostics& s) {
  if (s.failed) return {{"status", s.status}, {"failure", s.failure}, {"report", s.report}};
  nlohmann::json j = {{"status", s.status},
                      {"converged", s.converged},
                      {"iterations", s.iterations},
                      {"solves", s.solves},
                      {"repropagated_intervals", s.repropagated_intervals},
                      {"initial_cost", s.initial_cost},
                      {"final_cost", s.final_cost},
                      {"nodes", s.nodes},
                      {"gnss_used", s.gnss_used},
                      {"covariance_ok", s.covariance_ok},
                      {"preintegration_s", s.preintegration_s},
                      {"solve_s", s.solve_s},
                      {"covariance_s", s.covariance_s},
                      {"output_s", s.output_s},
                      {"report", s.report}};
  if (s.gnss_velocity > 0) j["gnss_velocity"] = s.gnss_velocity;
  return j;
}

nlohmann::json VehicleJson(const VehicleDiagnostics& v) {
  nlohmann::json j = nlohmann::json::object();
  if (v.zupt) j["zupt"] = CountsJson(*v.zupt);
  if (v.zero_rate) j["zero_rate"] = CountsJson(*v.zero_rate);
  if (v.nhc) j["nhc"] = CountsJson(*v.nhc);
  if (v.odometer) j["odometer"] = CountsJson(*v.odometer);
  if (v.zupt_factors) j["zupt_factors"] = *v.zupt_factors;
  if (v.zero_rate_factors) j["zero_rate_factors"] = *v.zero_rate_factors;
  if (v.nhc_factors) j["nhc_factors"] = *v.nhc_factors;
  if (v.odometer_factors) j["odometer_factors"] = *v.odometer_factors;
  j["mounting_rpy_deg"] = DegreesJson(v.mounting_rpy_rad);
  j["mounting_estimated"] = v.mounting_estimated;
  if (v.mounting_std_rad) j["mounting_std_deg"] = DegreesJson(*v.mounting_std_rad);
  if (v.odometer_scale) j["odometer_scale_ppm"] = *v.odometer_scale * 1e6;
  if (v.odometer_scale_std) j["odometer_scale_std_ppm"] = *v.odometer_scale_std * 1e6;
  return j;
}

}  // namespace

nlohmann::json DegreesJson(const math::Vec3& v) {
  return nlohmann::json::array(
      {v.x() * math::kRadToDeg, v.y() * math::kRadToDeg, v.z() * math::kRadToDeg});
}

nlohmann::json DiagnosticsJson(const Diagnostics& d) {
  nlohmann::json j = nlohmann::json::object();
  if (d.gnss) j["gnss"] = GnssJson(*d.gnss);
  if (d.state_size) j["state_size"] = *d.state_size;
  if (d.rts_storage_mib) j["rts_storage_mib"] = *d.rts_storage_mib;
  if (d.solver) j["solver"] = SolverJson(*d.solver);
  if (d.vehicle) j["vehicle"] = VehicleJson(*d.vehicle);
  return j;
}

}  // namespace memsgins::pipeline

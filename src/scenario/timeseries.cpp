#include "scenario/timeseries.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/units.hpp"

namespace gh::scenario {

std::vector<std::string> timeseries_columns(bool energy_balance) {
  std::vector<std::string> c = {"step", "time", "eps1", "sigma1", "sigma2", "sigma3", "phi_deg", "epsv", "void_ratio",
                                "coordination", "coordination_no_rattlers", "rattler_fraction", "unbalanced",
                                "inertial_number", "kinetic_energy", "elastic_energy", "width", "height", "depth"};
  if (energy_balance)
    c.insert(c.end(), {"boundary_work", "friction_dissipation", "rolling_dissipation", "damping_dissipation", "opening_loss",
                       "energy_balance_error"});
  return c;
}

Coordination coordination(const dem::Engine& e, const std::vector<int>& per_sphere) {
  Coordination c;
  const auto n = static_cast<double>(per_sphere.size());
  const long total = std::accumulate(per_sphere.begin(), per_sphere.end(), 0L);
  c.all = static_cast<double>(total) / n;
  std::size_t rattlers = 0;
  for (int k : per_sphere) rattlers += k < 2;
  const auto& pc = e.pair_contacts();
  long inner = 0;
  for (std::size_t k = 0; k < pc.size(); ++k)
    if (pc.touching[k] && per_sphere[static_cast<std::size_t>(pc.pair[k].a)] >= 2 &&
        per_sphere[static_cast<std::size_t>(pc.pair[k].b)] >= 2)
      ++inner;
  const double active = n - static_cast<double>(rattlers);
  c.no_rattlers = active > 0 ? 2.0 * static_cast<double>(inner) / active : 0.0;
  c.rattler_fraction = static_cast<double>(rattlers) / n;
  return c;
}

TimeSeries::TimeSeries(bool energy_balance, double interval_strain)
    : energy_balance_(energy_balance), interval_strain_(interval_strain), csv_(timeseries_columns(energy_balance)) {}

void TimeSeries::add_step(const Vec3& stress) {
  for (int a = 0; a < 3; ++a) stress_sum_[a] += stress[a];
  ++stress_count_;
}

void TimeSeries::add_row(const dem::Engine& engine, const ShearReference& ref, const RowState& now) {
  const double e = now.eps1;
  while (next_row_eps_ <= e + 1e-12) next_row_eps_ += interval_strain_;
  const Box& b = now.box;
  Vec3 mean;
  for (int a = 0; a < 3; ++a) mean[a] = stress_count_ > 0 ? stress_sum_[a] / static_cast<double>(stress_count_) : now.stress[a];
  stress_sum_ = Vec3::Zero();
  stress_count_ = 0;
  const double s1 = mean[1], s2 = mean[2], s3 = mean[0];
  const double phi = std::asin(std::clamp((s1 - s3) / (s1 + s3), -1.0, 1.0)) * kDegreesPerRadian;
  const double volume = b.volume();
  const double epsv = (volume - ref.volume) / ref.volume;  // > 0: dilation
  const double void_ratio = (volume - ref.solid_volume) / ref.solid_volume;
  const auto per_sphere = engine.contacts_per_sphere();
  const Coordination c = coordination(engine, per_sphere);
  // Inertial number of the actual deformation: current axial strain rate v/h, mean stress p.
  const double p = ref.planar ? 0.5 * (s1 + s3) : (s1 + s2 + s3) / 3.0;
  const double rate = ref.plate_speed / b.size()[1];
  const double inertial = p > 0 ? rate * ref.d50 * std::sqrt(ref.density / p) : 0.0;
  // The stored energies computed now; work and dissipation only with the bookkeeping.
  const dem::Energy stored = engine.stored_energy();
  std::vector<double> row = {static_cast<double>(now.step), now.time, e, s1, s2, s3, phi,
                             epsv, void_ratio, c.all, c.no_rattlers, c.rattler_fraction, engine.unbalanced_force_ratio(),
                             inertial, stored.kinetic(), stored.elastic(), b.size()[0], b.size()[1], b.size()[2]};
  if (energy_balance_) {
    const dem::Energy& en = engine.energy();
    row.insert(row.end(), {en.boundary_work, en.friction_dissipation, en.rolling_dissipation, en.damping_dissipation,
                           en.opening_loss, en.balance_error()});
  }
  csv_.row(row.data(), row.size());
  if (phi > peak_phi_deg_) peak_phi_deg_ = phi, peak_eps1_ = e;
  if (now.step == 0) sigma1_at_start_ = s1;
  if (e >= 0.001) {
    const double sc = ref.confining_stress;
    max_lateral_error_ = std::max(max_lateral_error_, std::abs(s3 / sc - 1));
    if (ref.triaxial) max_lateral_error_ = std::max(max_lateral_error_, std::abs(s2 / sc - 1));
  }
}

void TimeSeries::save(ArchiveWriter& w) const {
  w.put_tag("timeseries");
  for (double v : {next_row_eps_, peak_phi_deg_, peak_eps1_, sigma1_at_start_, max_lateral_error_}) w.put(v);
  w.put(stress_sum_);
  w.put(static_cast<std::int64_t>(stress_count_));
  w.put(csv_.text());
}

void TimeSeries::load(ArchiveReader& r) {
  r.expect_tag("timeseries");
  for (double* v : {&next_row_eps_, &peak_phi_deg_, &peak_eps1_, &sigma1_at_start_, &max_lateral_error_}) *v = r.get_double();
  stress_sum_ = r.get<Vec3>();
  stress_count_ = static_cast<long>(r.get_int64());
  try {
    csv_.restore(r.get_string());
  } catch (const std::invalid_argument&) {
    r.fail(r.offset(), "timeseries: not this run's columns (another version, or output.energy_balance changed)");
  }
}

}  // namespace gh::scenario

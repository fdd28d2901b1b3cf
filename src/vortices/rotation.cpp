#include "vortices/rotation.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace gh::vortices {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ω and W at grid point (i, j) by central differences; false where a neighbour is masked.
bool velocity_gradient(const FlowMaps& f, Eigen::Index i, Eigen::Index j, double& omega, double& w) {
  const GridSpec& g = f.rx.grid;
  if (i < 1 || j < 1 || i + 1 >= g.nx || j + 1 >= g.ny) return false;
  const auto& ux = f.rx.values;
  const auto& uy = f.ry.values;
  const double h2 = 2 * g.spacing;
  const double dxux = (ux(i + 1, j) - ux(i - 1, j)) / h2, dyux = (ux(i, j + 1) - ux(i, j - 1)) / h2;
  const double dxuy = (uy(i + 1, j) - uy(i - 1, j)) / h2, dyuy = (uy(i, j + 1) - uy(i, j - 1)) / h2;
  if (!std::isfinite(dxux + dyux + dxuy + dyuy)) return false;
  omega = dxuy - dyux;
  const double sn = dxux - dyuy, ss = dxuy + dyux;
  w = sn * sn + ss * ss - omega * omega;
  return true;
}

}  // namespace

CoreCheck check_core(const FlowMaps& flow, const Extremum& e) {
  const GridSpec& g = flow.rx.grid;
  const double radius = std::isfinite(e.diameter) ? std::max(g.spacing, 0.5 * e.diameter) : g.spacing;
  const auto reach = static_cast<Eigen::Index>(std::ceil(radius / g.spacing));
  double omega_sum = 0, w_sum = 0;
  int count = 0;
  for (Eigen::Index dj = -reach; dj <= reach; ++dj)
    for (Eigen::Index di = -reach; di <= reach; ++di) {
      if (std::hypot(static_cast<double>(di), static_cast<double>(dj)) * g.spacing > radius + 1e-12) continue;
      double omega = 0, w = 0;
      if (!velocity_gradient(flow, e.i + di, e.j + dj, omega, w)) continue;
      omega_sum += omega;
      w_sum += w;
      ++count;
    }
  CoreCheck c;
  if (count == 0) {
    c.vorticity = c.okubo_weiss = kNaN;
    return c;
  }
  c.vorticity = omega_sum / count;
  c.okubo_weiss = w_sum / count;
  const bool sense = e.kind == Handedness::right ? c.vorticity < 0 : c.vorticity > 0;
  c.confirmed = c.okubo_weiss < 0 && sense;
  return c;
}

double rotation_dominated_fraction(const FlowMaps& flow) {
  long valid = 0, rotating = 0;
  for (Eigen::Index j = 0; j < flow.rx.grid.ny; ++j)
    for (Eigen::Index i = 0; i < flow.rx.grid.nx; ++i) {
      double omega = 0, w = 0;
      if (!velocity_gradient(flow, i, j, omega, w)) continue;
      ++valid;
      rotating += w < 0;
    }
  return valid > 0 ? static_cast<double>(rotating) / static_cast<double>(valid) : kNaN;
}

Eigen::VectorXd nodal_average(Eigen::Index node_count, const Eigen::MatrixXi& cells, const Eigen::VectorXd& values,
                              const Eigen::VectorXd& volume) {
  if (values.size() != cells.cols() || volume.size() != cells.cols())
    throw InputError("nodal average: one value and one volume per cell");
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(node_count), weight = Eigen::VectorXd::Zero(node_count);
  for (Eigen::Index t = 0; t < cells.cols(); ++t)
    for (Eigen::Index k = 0; k < cells.rows(); ++k) {
      sum(cells(k, t)) += volume(t) * values(t);
      weight(cells(k, t)) += volume(t);
    }
  Eigen::VectorXd out(node_count);
  for (Eigen::Index i = 0; i < node_count; ++i) out(i) = weight(i) > 0 ? sum(i) / weight(i) : kNaN;
  return out;
}

}  // namespace gh::vortices

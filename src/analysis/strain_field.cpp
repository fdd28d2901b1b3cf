#include "analysis/strain_field.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "mesh/triangulate.hpp"

namespace gh::analysis {

StrainField delaunay_strain(const Snapshot& snap) {
  if (snap.displacement.cols() != snap.size())
    throw InputError(snap.source + ": no displacement columns ux,uy,uz for the strain field");
  StrainField f;
  // 2D: the triangles of the centres in the layer's plane; ε has its in-plane block only (the
  // layer cannot strain out of its plane) and a triangle's "volume" is its area × the thickness.
  const bool planar = snap.dimension == 2;
  const int d = planar ? 2 : 3;
  const Eigen::MatrixXd points = snap.centre.topRows(d);
  f.mesh = mesh::triangulate(points, snap.radius, {}, mesh::TriangulateOptions{});
  const double thickness = planar ? snap.box.size().z() : 1.0;
  const Eigen::Index cells = f.mesh.cell_count();
  f.strain.resize(9, cells);
  f.volume.resize(cells);
  for (Eigen::Index t = 0; t < cells; ++t) {
    Eigen::MatrixXd dx(d, d), du(d, d);  // edges from node 0, as columns
    const int n0 = f.mesh.cells(0, t);
    for (int k = 1; k <= d; ++k) {
      const int nk = f.mesh.cells(k, t);
      dx.col(k - 1) = (snap.centre.col(nk) - snap.centre.col(n0)).head(d);
      du.col(k - 1) = (snap.displacement.col(nk) - snap.displacement.col(n0)).head(d);
    }
    // u(x) linear: du = G·dx for the edges, so G = du·dx⁻¹.
    Eigen::Matrix3d g = Eigen::Matrix3d::Zero();
    g.topLeftCorner(d, d) = du * dx.inverse();
    const Eigen::Matrix3d e = 0.5 * (g + g.transpose());
    f.strain.col(t) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Eigen::Matrix3d(e.transpose()).data());
    f.volume(t) = planar ? std::abs(dx.determinant()) / 2.0 * thickness : std::abs(dx.determinant()) / 6.0;
  }
  return f;
}

double in_plane_shear_strain(const Eigen::Matrix3d& e) { return std::hypot(e(0, 0) - e(1, 1), 2.0 * e(0, 1)); }

StrainMaps strain_maps(const StrainField& f, const CellMaps& maps) {
  const Grid2D& g = maps.grid;
  const auto n = static_cast<std::size_t>(g.nx * g.ny);
  std::vector<Eigen::Matrix3d> sum(n, Eigen::Matrix3d::Zero());
  std::vector<double> weight(n, 0.0);
  for (Eigen::Index t = 0; t < f.mesh.cell_count(); ++t) {
    const int corners = static_cast<int>(f.mesh.cells.rows());  // 3 in 2D, 4 in 3D
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < corners; ++k) c.head(f.mesh.points.rows()) += f.mesh.points.col(f.mesh.cells(k, t));
    c /= corners;
    if (f.mesh.points.rows() == 3 && !(c.z() >= maps.slice_z0 && c.z() < maps.slice_z1)) continue;  // 2D: every cell is in the layer
    const Eigen::Matrix3d e = Eigen::Map<const Eigen::Matrix3d>(f.strain.col(t).data()).transpose();
    for_each_cell_containing(g, maps.cell_size, c.x(), c.y(), [&](int i, int j) {
      const auto k = static_cast<std::size_t>(i + g.nx * j);
      sum[k] += f.volume(t) * e;
      weight[k] += f.volume(t);
    });
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  StrainMaps m{Eigen::ArrayXXd::Constant(g.nx, g.ny, nan), Eigen::ArrayXXd::Constant(g.nx, g.ny, nan)};
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const auto k = static_cast<std::size_t>(i + g.nx * j);
      if (!std::isfinite(maps.coordination(i, j)) || !(weight[k] > 0)) continue;
      const Eigen::Matrix3d e = sum[k] / weight[k];
      m.volumetric(i, j) = volumetric_strain(e);
      m.shear(i, j) = in_plane_shear_strain(e);
    }
  return m;
}

}  // namespace gh::analysis

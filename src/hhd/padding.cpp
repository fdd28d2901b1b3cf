#include "hhd/padding.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace gh::hhd {

namespace {

// g(t) of padding.hpp: a Gaussian with σ = R/3, shifted down by its value at R so that it reaches 0
// continuously there (a jump at the cut-off would make the grid evaluation only first-order accurate).
inline double kernel(double t, double radius) {
  if (std::abs(t) >= radius) return 0.0;
  const double two_sigma_sq = 2 * (radius / 3.0) * (radius / 3.0);
  return std::exp(-t * t / two_sigma_sq) - std::exp(-radius * radius / two_sigma_sq);
}

// Convolves each line of the dense grid along `axis` with the sampled kernel. The grid stores
// `fields` interleaved values per node, x fastest.
void convolve_axis(std::vector<double>& grid, const Eigen::Vector3i& n, int axis, int fields,
                   const std::vector<double>& taps) {
  const int half = static_cast<int>(taps.size()) - 1;  // taps[k] = g(k s), k = 0..half
  const Eigen::Index stride[3] = {1, n.x(), static_cast<Eigen::Index>(n.x()) * n.y()};
  const int len = n(axis);
  const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
  const Eigen::Index lines = static_cast<Eigen::Index>(n(o1)) * n(o2);
#pragma omp parallel
  {
    std::vector<double> in(static_cast<std::size_t>(len) * fields), out(in.size());
#pragma omp for schedule(static)
    for (Eigen::Index line = 0; line < lines; ++line) {
      const Eigen::Index i1 = line % n(o1), i2 = line / n(o1);
      const Eigen::Index base = i1 * stride[o1] + i2 * stride[o2];
      for (int i = 0; i < len; ++i)
        for (int f = 0; f < fields; ++f) in[static_cast<std::size_t>(i * fields + f)] = grid[static_cast<std::size_t>((base + i * stride[axis]) * fields + f)];
      for (int i = 0; i < len; ++i) {
        const int lo = std::max(0, i - half), hi = std::min(len - 1, i + half);
        double acc[4] = {0, 0, 0, 0};
        for (int j = lo; j <= hi; ++j) {
          const double w = taps[static_cast<std::size_t>(std::abs(j - i))];
          for (int f = 0; f < fields; ++f) acc[f] += w * in[static_cast<std::size_t>(j * fields + f)];
        }
        for (int f = 0; f < fields; ++f) out[static_cast<std::size_t>(i * fields + f)] = acc[f];
      }
      for (int i = 0; i < len; ++i)
        for (int f = 0; f < fields; ++f) grid[static_cast<std::size_t>((base + i * stride[axis]) * fields + f)] = out[static_cast<std::size_t>(i * fields + f)];
    }
  }
}

}  // namespace

Padded pad_with_virtual_nodes(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement, const VirtualOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int d = static_cast<int>(points.rows());
  const Eigen::Index n = points.cols();
  Padded out;
  if (!options.enabled) {
    out.points = points;
    out.displacement = displacement;
    out.is_virtual = Mask::Zero(n);
    return out;
  }
  if (!(options.distance > 0) || !(options.spacing > 0) || !(options.radius > 0))
    throw InputError("virtual nodes: distance, spacing and radius must be positive");
  const double s = options.spacing;
  const double margin = options.margin < 0 ? s : options.margin;
  const Eigen::VectorXd lo = points.rowwise().minCoeff(), hi = points.rowwise().maxCoeff();
  const Eigen::VectorXd origin = lo.array() - options.distance;
  Eigen::Vector3i size = Eigen::Vector3i::Ones();
  double total = 1;
  for (int a = 0; a < d; ++a) {
    size(a) = std::max(2, static_cast<int>(std::floor((hi(a) - lo(a) + 2 * options.distance) / s + 1e-9)) + 1);
    total *= size(a);
  }
  if (total > 2.0e8) throw InputError("virtual nodes: the grid would have " + std::to_string(total) + " nodes; increase the spacing");
  out.grid_size = size;
  const Eigen::Index cells = static_cast<Eigen::Index>(total);
  const int fields = d + 1;  // weight, then weight × d_a

  // Deposit every true node on its grid neighbours with multilinear weights.
  std::vector<double> grid(static_cast<std::size_t>(cells) * fields, 0.0);
  const Eigen::Index stride[3] = {1, size.x(), static_cast<Eigen::Index>(size.x()) * size.y()};
  for (Eigen::Index j = 0; j < n; ++j) {
    int i0[3] = {0, 0, 0};
    double frac[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) {
      const double f = (points(a, j) - origin(a)) / s;
      i0[a] = std::min(static_cast<int>(std::floor(f)), size(a) - 2);
      frac[a] = f - i0[a];
    }
    for (int corner = 0; corner < (1 << d); ++corner) {
      double w = 1;
      Eigen::Index idx = 0;
      for (int a = 0; a < d; ++a) {
        const int bit = (corner >> a) & 1;
        w *= bit ? frac[a] : 1 - frac[a];
        idx += (i0[a] + bit) * stride[a];
      }
      double* g = &grid[static_cast<std::size_t>(idx * fields)];
      g[0] += w;
      for (int a = 0; a < d; ++a) g[1 + a] += w * displacement(a, j);
    }
  }
  std::vector<double> taps;
  for (int k = 0; k * s <= options.radius; ++k) taps.push_back(kernel(k * s, options.radius));
  for (int a = 0; a < d; ++a) convolve_axis(grid, size, a, fields, taps);

  // Keep the grid nodes outside the (margin-enlarged) bounding box of the true nodes.
  std::vector<Eigen::Index> keep;
  for (Eigen::Index idx = 0; idx < cells; ++idx) {
    const Eigen::Index ijk[3] = {idx % size.x(), (idx / size.x()) % size.y(), idx / stride[2]};
    bool inside = true;
    for (int a = 0; a < d; ++a) {
      const double x = origin(a) + static_cast<double>(ijk[a]) * s;
      inside = inside && x > lo(a) - margin && x < hi(a) + margin;
    }
    if (!inside) keep.push_back(idx);
  }
  out.virtual_count = static_cast<Eigen::Index>(keep.size());
  out.points.resize(d, n + out.virtual_count);
  out.displacement.resize(d, n + out.virtual_count);
  out.points.leftCols(n) = points;
  out.displacement.leftCols(n) = displacement;
  out.is_virtual = Mask::Zero(n + out.virtual_count);
  out.is_virtual.tail(out.virtual_count).setOnes();
  if (d == 3) {
    out.grid.origin = origin;
    out.grid.spacing = s;
    out.grid.size = size;
    out.grid.node.assign(static_cast<std::size_t>(cells), -1);
    for (Eigen::Index v = 0; v < out.virtual_count; ++v)
      out.grid.node[static_cast<std::size_t>(keep[static_cast<std::size_t>(v)])] = static_cast<int>(n + v);
  }
  std::mt19937_64 rng(20031);  // fixed: the same input gives the same mesh
  std::uniform_real_distribution<double> offset(-options.jitter, options.jitter);
  for (Eigen::Index v = 0; v < out.virtual_count; ++v) {
    const Eigen::Index idx = keep[static_cast<std::size_t>(v)];
    const Eigen::Index ijk[3] = {idx % size.x(), (idx / size.x()) % size.y(), idx / stride[2]};
    for (int a = 0; a < d; ++a) {
      const bool outer_face = ijk[a] == 0 || ijk[a] == size(a) - 1;
      const double shift = options.jitter > 0 && !outer_face ? offset(rng) : 0.0;
      out.points(a, n + v) = origin(a) + (static_cast<double>(ijk[a]) + shift) * s;
    }
    // Multilinear interpolation of the convolved numerator and weight at the node.
    double acc[4] = {0, 0, 0, 0};
    int i0[3] = {0, 0, 0};
    double frac[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) {
      const double f = (out.points(a, n + v) - origin(a)) / s;
      i0[a] = std::clamp(static_cast<int>(std::floor(f)), 0, size(a) - 2);
      frac[a] = f - i0[a];
    }
    for (int corner = 0; corner < (1 << d); ++corner) {
      double w = 1;
      Eigen::Index cidx = 0;
      for (int a = 0; a < d; ++a) {
        const int bit = (corner >> a) & 1;
        w *= bit ? frac[a] : 1 - frac[a];
        cidx += (i0[a] + bit) * stride[a];
      }
      for (int f = 0; f < fields; ++f) acc[f] += w * grid[static_cast<std::size_t>(cidx * fields + f)];
    }
    for (int a = 0; a < d; ++a) out.displacement(a, n + v) = acc[0] > 0 ? acc[1 + a] / acc[0] : 0.0;
    out.virtual_without_weight += !(acc[0] > 0);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

Eigen::MatrixXd gaussian_average_direct(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement,
                                        const Eigen::MatrixXd& queries, double radius) {
  Eigen::MatrixXd result = Eigen::MatrixXd::Zero(displacement.rows(), queries.cols());
  for (Eigen::Index q = 0; q < queries.cols(); ++q) {
    double wsum = 0;
    for (Eigen::Index j = 0; j < points.cols(); ++j) {
      double w = 1;
      for (Eigen::Index a = 0; a < points.rows(); ++a) w *= kernel(queries(a, q) - points(a, j), radius);
      wsum += w;
      result.col(q) += w * displacement.col(j);
    }
    if (wsum > 0) result.col(q) /= wsum;
  }
  return result;
}

}  // namespace gh::hhd

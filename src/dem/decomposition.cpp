#include "dem/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.hpp"

namespace gh::dem {

namespace {

// How many bricks at least min_width wide fit along each axis of `box` (a side cut to exactly k
// widths may come out a rounding short of them: it still holds k).
Eigen::Array3d slots(const Box& box, double min_width) {
  return (box.size().array() / min_width + 1e-9).floor().max(0.0);
}

// The narrowest a side holding `ranks` bricks may be along `axis`, given the slots across it.
double side_width(int ranks, double across, double min_width) {
  return min_width * std::ceil(static_cast<double>(ranks) / across);
}

struct Bisector {
  const Vec3Array& x;
  const Eigen::VectorXd& weight;
  double min_width;
  Decomposition& d;

  int split(const Box& box, std::vector<std::int32_t> members, int first_rank, int ranks) {
    const int node = static_cast<int>(d.nodes.size());
    d.nodes.emplace_back();
    if (ranks == 1) {
      d.nodes[static_cast<std::size_t>(node)].rank = first_rank;
      d.bricks[static_cast<std::size_t>(first_rank)] = box;
      return node;
    }
    const int below = ranks / 2, above = ranks - below;
    // The longest axis along which both sides keep room for their bricks.
    const Eigen::Array3d n = slots(box, min_width);
    int axis = -1;
    double lo_cut = 0, hi_cut = 0;
    for (int k = 0; k < 3; ++k) {
      const double across = n.prod() / std::max(n[k], 1.0);
      if (across < 1.0) continue;
      double a = box.lo[k] + side_width(below, across, min_width);
      double b = box.hi[k] - side_width(above, across, min_width);
      if (a > b + 1e-9 * min_width) continue;
      if (a > b) a = b = 0.5 * (a + b);  // exactly full, but for rounding
      if (axis < 0 || box.size()[k] > box.size()[axis]) axis = k, lo_cut = a, hi_cut = b;
    }
    if (axis < 0) {
      std::ostringstream msg;
      const Vec3 s = box.size();
      msg << "domain decomposition: a brick of " << s[0] << " x " << s[1] << " x " << s[2] << " m cannot be cut into "
          << ranks << " bricks at least " << min_width
          << " m wide (the interaction range, 2 R_max + skin); use fewer ranks";
      throw InputError(msg.str());
    }
    // The weighted quantile below/ranks along the axis (ties broken by index: deterministic).
    std::sort(members.begin(), members.end(), [&](std::int32_t i, std::int32_t j) {
      return x(axis, i) != x(axis, j) ? x(axis, i) < x(axis, j) : i < j;
    });
    double total = 0.0;
    for (const std::int32_t i : members) total += weight[i];
    const double target = total * below / ranks;
    double at = box.lo[axis] + box.size()[axis] * below / ranks;  // no members: by volume
    double sum = 0.0;
    for (std::size_t j = 0; j < members.size(); ++j) {
      sum += weight[members[j]];
      if (sum >= target) {
        const double xj = x(axis, members[j]);
        at = j + 1 < members.size() ? 0.5 * (xj + x(axis, members[j + 1])) : xj;
        break;
      }
    }
    at = std::clamp(at, lo_cut, hi_cut);
    std::vector<std::int32_t> under, over;
    for (const std::int32_t i : members) (x(axis, i) < at ? under : over).push_back(i);
    Box box_below = box, box_above = box;
    box_below.hi[axis] = at;
    box_above.lo[axis] = at;
    const int b = split(box_below, std::move(under), first_rank, below);
    const int a = split(box_above, std::move(over), first_rank + below, above);
    Decomposition::Node& nd = d.nodes[static_cast<std::size_t>(node)];
    nd.axis = axis, nd.at = at, nd.below = b, nd.above = a;
    return node;
  }
};

}  // namespace

int Decomposition::owner_of(const Vec3& p) const {
  int k = 0;
  while (nodes[static_cast<std::size_t>(k)].axis >= 0) {
    const Node& nd = nodes[static_cast<std::size_t>(k)];
    k = p[nd.axis] < nd.at ? nd.below : nd.above;
  }
  return nodes[static_cast<std::size_t>(k)].rank;
}

Decomposition bisect(const Vec3Array& x, const Eigen::VectorXd& weight, const Box& domain, int ranks,
                     double min_width) {
  if (ranks < 1) throw InputError("domain decomposition: the rank count must be at least 1");
  if (!domain.valid()) throw InputError("domain decomposition: the domain box is empty");
  if (!(min_width > 0.0) || !std::isfinite(min_width))
    throw InputError("domain decomposition: the interaction range must be positive and finite");
  if (weight.size() != x.cols()) throw InputError("domain decomposition: one weight per sphere is needed");
  if (x.cols() > 0 && !((weight.array() >= 0.0).all() && weight.allFinite()))
    throw InputError("domain decomposition: weights must be finite and not negative");
  Decomposition d;
  d.domain = domain;
  d.min_width = min_width;
  d.bricks.resize(static_cast<std::size_t>(ranks));
  std::vector<std::int32_t> all(static_cast<std::size_t>(x.cols()));
  std::iota(all.begin(), all.end(), 0);
  Bisector{x, weight, min_width, d}.split(domain, std::move(all), 0, ranks);
  return d;
}

double distance_to(const Box& brick, const Vec3& p) {
  const Eigen::Array3d out = (brick.lo - p).array().max(p.array() - brick.hi.array()).max(0.0);
  return out.matrix().norm();
}

std::vector<std::int32_t> ghosts_of(const Decomposition& d, int rank, const Vec3Array& x, double range) {
  const Box& brick = d.bricks[static_cast<std::size_t>(rank)];
  std::vector<std::int32_t> out;
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    if (d.owner_of(x.col(i)) != rank && distance_to(brick, x.col(i)) < range) out.push_back(static_cast<std::int32_t>(i));
  return out;
}

}  // namespace gh::dem

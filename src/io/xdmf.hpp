#pragma once
// ParaView files: XDMF (the light XML description) + HDF5 (the heavy arrays), written through the
// HDF5 C library. Every stage's ParaView output goes through here; the files: docs/paraview.md.
//
// A Grid is one mesh with named arrays on its points or cells:
//   * a point cloud (spheres, vortex centres)              Grid::point_cloud(points)
//   * triangles, quadrilaterals or tetrahedra (HHD mesh, walls, membrane)
//                                                          Grid::cells(CellType::tetrahedron, points, cells)
//   * polylines of any lengths (vortex lines)              Grid::polylines(lines)
//   * a regular grid of points (section maps)              Grid::image(origin, spacing, {nx, ny, nz})
// Points are 3 × N (a 2 × N array is padded with z = 0); an array is components × items, one
// column per point or cell: 1 row is a scalar, 3 a vector, 9 a tensor (row-major 3×3), others a
// matrix. Integer arrays (ids, counts, flags) are stored as 32-bit integers.
//
//   gh::xdmf::Grid g = gh::xdmf::Grid::point_cloud(centres);
//   g.point_field("radius", radii.transpose()).point_field("velocity", velocities);
//   gh::xdmf::write("out/specimen.xdmf", g);   // out/specimen.xdmf + out/specimen.h5
//
// Layout of an .h5 file: one group per grid, /<grid name>/, holding `points` (N × 3 float64),
// `cells` (int32: M × nodes per cell; for polylines the XDMF Mixed list 2, n, i0 … i(n−1) per
// line; point clouds: 0 … N−1; images: none), and one dataset per array named as the array (N or
// M × components, float64 or int32). Images store no points: origin and spacing are in the XML.
//
// Time series: `Series` keeps a temporal collection (one <Grid> per step, <Time Value="…"/>)
// whose steps reference their own .h5 files; the .xdmf is rewritten after each step.
//
// Every file is written under a temporary name and renamed, so an interrupted run never leaves a
// half-written file under the final name. HDF5 failures throw RuntimeFailure naming the file
// (HDF5's own error printing is switched off).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace gh::xdmf {

enum class CellType { polyvertex, polyline, triangle, quadrilateral, tetrahedron, image };
enum class Center { node, cell };

struct Field {
  std::string name;
  Center center = Center::node;
  Eigen::MatrixXd real;    // components × items (used unless `integer`)
  Eigen::MatrixXi whole;   // components × items (used if `integer`)
  bool integer = false;
  Eigen::Index components() const { return integer ? whole.rows() : real.rows(); }
  Eigen::Index items() const { return integer ? whole.cols() : real.cols(); }
};

class Grid {
 public:
  // One vertex cell per point.
  static Grid point_cloud(const Eigen::MatrixXd& points);
  // Cells of one type: 3 × M (triangle), 4 × M (quadrilateral, tetrahedron) node indices.
  static Grid cells(CellType type, const Eigen::MatrixXd& points, const Eigen::MatrixXi& cells);
  // One polyline cell per line (3 × n_k points each, n_k ≥ 1), the points of all lines concatenated.
  static Grid polylines(const std::vector<Eigen::Matrix3Xd>& lines);
  // Regular grid of nx·ny·nz points, x fastest, then y, then z (a column-major nx × ny map).
  static Grid image(const Eigen::Vector3d& origin, const Eigen::Vector3d& spacing, std::array<Eigen::Index, 3> dims);

  // Arrays, components × items, from any Eigen expression: integer scalars are stored as int32,
  // others as float64. InputError if the name is used already, is not a plain name, or the column
  // count does not match the points / cells.
  template <class Derived>
  Grid& point_field(const std::string& name, const Eigen::MatrixBase<Derived>& values) {
    return add_field(name, Center::node, values);
  }
  template <class Derived>
  Grid& cell_field(const std::string& name, const Eigen::MatrixBase<Derived>& values) {
    return add_field(name, Center::cell, values);
  }

  CellType type() const { return type_; }
  Eigen::Index point_count() const;
  Eigen::Index cell_count() const;
  const Eigen::Matrix3Xd& points() const { return points_; }
  // Node indices: nodes per cell × M (polyvertex: 1 × N; polylines: the Mixed list as 1 × L).
  const Eigen::MatrixXi& connectivity() const { return cells_; }
  const std::vector<Field>& fields() const { return fields_; }
  const Eigen::Vector3d& origin() const { return origin_; }
  const Eigen::Vector3d& spacing() const { return spacing_; }
  const std::array<Eigen::Index, 3>& dims() const { return dims_; }

 private:
  template <class Derived>
  Grid& add_field(const std::string& name, Center c, const Eigen::MatrixBase<Derived>& values) {
    Field f{name, c, {}, {}, std::is_integral_v<typename Derived::Scalar>};
    if constexpr (std::is_integral_v<typename Derived::Scalar>)
      f.whole = values.template cast<int>();
    else
      f.real = values.template cast<double>();
    return add(std::move(f));
  }
  Grid& add(Field f);
  CellType type_ = CellType::polyvertex;
  Eigen::Matrix3Xd points_;
  Eigen::MatrixXi cells_;
  Eigen::Index line_count_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero(), spacing_ = Eigen::Vector3d::Ones();
  std::array<Eigen::Index, 3> dims_ = {0, 0, 0};
  std::vector<Field> fields_;
};

// A grid whose arrays are in an .h5 file: its name and the XDMF elements (Topology, Geometry,
// Attributes) that reference the file by its name, for an .xdmf in the same directory.
struct StoredGrid {
  std::string name;
  std::string xml;
};

// Writes the grids' arrays into `h5` (created or replaced atomically), each under /<name>/; names
// must be distinct plain names ([A-Za-z0-9_.-]). Returns their descriptions, in order.
std::vector<StoredGrid> write_h5(const std::filesystem::path& h5, const std::vector<std::pair<std::string, const Grid*>>& grids);

// Writes an .xdmf describing stored grids: one grid, or several as a spatial collection (ParaView
// shows a multiblock data set).
void write_xdmf(const std::filesystem::path& xdmf, const std::vector<StoredGrid>& grids, const std::string& name = "");

// Both files at once: `xdmf` and its .h5 next to it (same stem), the grid stored as /<name>/.
void write(const std::filesystem::path& xdmf, const Grid& grid, const std::string& name = "data");
// Several grids (a spatial collection) in one .xdmf + .h5 pair.
void write(const std::filesystem::path& xdmf, const std::vector<std::pair<std::string, const Grid*>>& grids);

// A temporal collection in one .xdmf: ParaView's time is the value given to `add`.
class Series {
 public:
  explicit Series(std::filesystem::path xdmf, std::string name = "series");
  // Appends a step (a grid already stored by write_h5 in the .xdmf's directory) and rewrites the
  // .xdmf atomically. Times need not be increasing; ParaView sorts them.
  void add(double time, const StoredGrid& grid);
  std::size_t size() const { return steps_.size(); }
  const std::filesystem::path& path() const { return path_; }
  // The steps so far, for a resumed run to continue the same series.
  const std::vector<std::string>& steps() const { return steps_; }
  void restore(std::vector<std::string> steps) { steps_ = std::move(steps); }

 private:
  std::filesystem::path path_;
  std::string name_;
  std::vector<std::string> steps_;  // <Grid> elements with their <Time>
};

// One dataset of an .h5 file (as write_h5 stores them: /<grid>/points, /<grid>/cells,
// /<grid>/<field>), converted to double by HDF5: its shape in HDF5's row-major order and values.
// InputError naming the file and dataset for a file that is missing, not HDF5 or corrupt, or
// a dataset that is absent or cannot be read.
struct H5Dataset {
  std::vector<std::size_t> dims;
  bool integer = false;  // stored as integers
  std::size_t type_size = 0;  // bytes per stored number
  std::vector<double> values;
};
H5Dataset read_h5_dataset(const std::filesystem::path& h5, const std::string& dataset);

// Text safe inside an XML attribute or element (& < > " escaped).
std::string xml_escape(std::string_view s);

}  // namespace gh::xdmf

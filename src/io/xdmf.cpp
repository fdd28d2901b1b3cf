#include "io/xdmf.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh::xdmf {

namespace {

bool plain_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

const char* topology_name(CellType t) {
  switch (t) {
    case CellType::polyvertex: return "Polyvertex";
    case CellType::polyline: return "Mixed";
    case CellType::triangle: return "Triangle";
    case CellType::quadrilateral: return "Quadrilateral";
    case CellType::tetrahedron: return "Tetrahedron";
    case CellType::image: return "3DCoRectMesh";
  }
  return "";
}

// ---- HDF5 -----------------------------------------------------------------------------------

// Text of the innermost entry of HDF5's error stack (the most specific reason), then clears it.
std::string hdf5_reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto* r = static_cast<std::string*>(data);
        if (r->empty() && e->desc) *r = std::string(e->func_name ? e->func_name : "?") + ": " + e->desc;
        return 0;
      },
      &reason);
  H5Eclear2(H5E_DEFAULT);
  return reason.empty() ? "HDF5 error" : reason;
}

// An HDF5 handle closed by the function it came with.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  // Closes now, reporting failure (a file's close is where its data reaches the disk).
  bool close() {
    const hid_t id = id_;
    id_ = -1;
    return id < 0 || close_(id) >= 0;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 closes whatever it still has open at exit. A file whose flush failed (a full disk: the
// dataset close and then the file close both fail) stays in its table half-closed, and HDF5 1.10's
// exit-time close of it crashed the process after we had reported the error. Every file we write is
// closed (or given up and unlinked) explicitly, so the exit-time cleanup is switched off. It must
// be asked for before the library's first use: at static initialisation.
[[maybe_unused]] const herr_t no_hdf5_atexit = H5dont_atexit();

class H5Writer {
 public:
  explicit H5Writer(std::filesystem::path final_path) : final_(std::move(final_path)) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // we report errors ourselves
    tmp_ = final_.string() + ".tmp." + std::to_string(::getpid());
    file_ = H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file_ < 0) fail("create");
  }
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;
  ~H5Writer() {
    if (file_ >= 0) H5Fclose(file_);  // after a failure: fails again, and is given up
    H5Eclear2(H5E_DEFAULT);           // what that pushed on HDF5's error stack (freed only at exit)
    if (!committed_) ::unlink(tmp_.c_str());
  }

  void group(const std::string& name) {
    Handle g(H5Gcreate2(file_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (g.get() < 0) fail("group " + name);
  }

  // A dataset of `dims` from contiguous row-major (C order) data.
  void dataset(const std::string& name, const std::vector<hsize_t>& dims, const double* data) {
    write(name, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data);
  }
  void dataset(const std::string& name, const std::vector<hsize_t>& dims, const int* data) {
    write(name, dims, H5T_STD_I32LE, H5T_NATIVE_INT, data);
  }

  // Closes the file, flushes it to disk and renames it to the final name.
  void commit() {
    const hid_t f = file_;
    file_ = -1;
    if (H5Fclose(f) < 0) fail("close");
    const int fd = ::open(tmp_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::fsync(fd) != 0) {
      const std::string reason = std::strerror(errno);
      if (fd >= 0) ::close(fd);
      throw RuntimeFailure("cannot write " + final_.string() + " (fsync): " + reason);
    }
    ::close(fd);
    if (::rename(tmp_.c_str(), final_.c_str()) != 0)
      throw RuntimeFailure("cannot write " + final_.string() + " (rename): " + std::strerror(errno));
    committed_ = true;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    throw RuntimeFailure("cannot write " + final_.string() + " (HDF5 " + what + "): " + hdf5_reason());
  }
  void write(const std::string& name, const std::vector<hsize_t>& dims, hid_t file_type, hid_t mem_type, const void* data) {
    hsize_t total = 1;
    for (hsize_t d : dims) total *= d;
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    if (space.get() < 0) fail("dataspace " + name);
    Handle set(H5Dcreate2(file_, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
    if (set.get() < 0) fail("dataset " + name);
    if (total > 0 && H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) fail("write " + name);
    if (!set.close()) fail("close " + name);
  }

  std::filesystem::path final_;
  std::string tmp_;
  hid_t file_ = -1;
  bool committed_ = false;
};

// ---- XML ------------------------------------------------------------------------------------

std::string dims_text(const std::vector<hsize_t>& dims) {
  std::string s;
  for (hsize_t d : dims) {
    if (!s.empty()) s += ' ';
    s += std::to_string(d);
  }
  return s;
}

std::string data_item(const std::vector<hsize_t>& dims, bool integer, const std::string& ref) {
  return "<DataItem Dimensions=\"" + dims_text(dims) + "\" NumberType=\"" + (integer ? "Int" : "Float") +
         "\" Precision=\"" + (integer ? "4" : "8") + "\" Format=\"HDF\">" + xml_escape(ref) + "</DataItem>";
}

std::string numbers_text(double a, double b, double c) {
  std::string s;
  append_number(s, a);
  s += ' ';
  append_number(s, b);
  s += ' ';
  append_number(s, c);
  return s;
}

const char* attribute_type(Eigen::Index components) {
  switch (components) {
    case 1: return "Scalar";
    case 3: return "Vector";
    case 6: return "Tensor6";
    case 9: return "Tensor";
    default: return "Matrix";
  }
}

// Stores one grid under /<name>/ and returns its XDMF elements.
std::string store(H5Writer& w, const std::string& file_name, const std::string& name, const Grid& g) {
  const std::string group = "/" + name;
  const std::string ref = file_name + ":" + group + "/";
  w.group(group);
  std::string xml;
  const auto n_points = static_cast<hsize_t>(g.point_count());
  const auto n_cells = static_cast<hsize_t>(g.cell_count());
  const auto& d = g.dims();
  // Node-centred arrays of an image take its (nz, ny, nx) shape, as XDMF's CoRectMesh expects.
  const std::vector<hsize_t> image_shape = {static_cast<hsize_t>(d[2]), static_cast<hsize_t>(d[1]),
                                            static_cast<hsize_t>(d[0])};
  if (g.type() == CellType::image) {
    xml += "\n  <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" + dims_text(image_shape) + "\"/>";
    xml += "\n  <Geometry GeometryType=\"ORIGIN_DXDYDZ\">";
    const auto& o = g.origin();
    const auto& s = g.spacing();
    xml += "<DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" + numbers_text(o[2], o[1], o[0]) +
           "</DataItem>";
    xml += "<DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" + numbers_text(s[2], s[1], s[0]) +
           "</DataItem>";
    xml += "</Geometry>";
  } else {
    const Eigen::MatrixXi& c = g.connectivity();
    std::vector<hsize_t> cdims;
    if (g.type() == CellType::polyline)
      cdims = {static_cast<hsize_t>(c.size())};
    else
      cdims = {static_cast<hsize_t>(c.cols()), static_cast<hsize_t>(c.rows())};
    w.dataset(group + "/cells", cdims, c.data());
    xml += std::string("\n  <Topology TopologyType=\"") + topology_name(g.type()) + "\" NumberOfElements=\"" +
           std::to_string(n_cells) + "\"";
    if (g.type() != CellType::polyline) xml += " NodesPerElement=\"" + std::to_string(c.rows()) + "\"";
    xml += ">" + data_item(cdims, true, ref + "cells") + "</Topology>";
    const std::vector<hsize_t> pdims = {n_points, 3};
    w.dataset(group + "/points", pdims, g.points().data());
    xml += "\n  <Geometry GeometryType=\"XYZ\">" + data_item(pdims, false, ref + "points") + "</Geometry>";
  }
  for (const Field& f : g.fields()) {
    const auto comps = static_cast<hsize_t>(f.components());
    std::vector<hsize_t> fdims;
    if (g.type() == CellType::image && f.center == Center::node)
      fdims = image_shape;
    else
      fdims = {f.center == Center::node ? n_points : n_cells};
    if (comps != 1) fdims.push_back(comps);
    if (f.integer)
      w.dataset(group + "/" + f.name, fdims, f.whole.data());
    else
      w.dataset(group + "/" + f.name, fdims, f.real.data());
    xml += "\n  <Attribute Name=\"" + xml_escape(f.name) + "\" AttributeType=\"" + attribute_type(f.components()) +
           "\" Center=\"" + (f.center == Center::node ? "Node" : "Cell") + "\">" +
           data_item(fdims, f.integer, ref + f.name) + "</Attribute>";
  }
  return xml;
}

std::string grid_element(const StoredGrid& g, const std::string& inner_prefix = "") {
  return "<Grid Name=\"" + xml_escape(g.name) + "\" GridType=\"Uniform\">" + inner_prefix + g.xml + "\n</Grid>\n";
}

const char* kHead = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n";
const char* kTail = "</Domain>\n</Xdmf>\n";

std::filesystem::path h5_next_to(const std::filesystem::path& xdmf) {
  std::filesystem::path h5 = xdmf;
  h5.replace_extension(".h5");
  return h5;
}

}  // namespace

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// ---- Grid -----------------------------------------------------------------------------------

namespace {
Eigen::Matrix3Xd padded_points(const Eigen::MatrixXd& p) {
  if (p.rows() != 2 && p.rows() != 3)
    throw InputError("xdmf: points must be 2 × N or 3 × N, not " + std::to_string(p.rows()) + " rows");
  Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, p.cols());
  out.topRows(p.rows()) = p;
  return out;
}
}  // namespace

Grid Grid::point_cloud(const Eigen::MatrixXd& points) {
  Grid g;
  g.type_ = CellType::polyvertex;
  g.points_ = padded_points(points);
  g.cells_.resize(1, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) g.cells_(0, i) = static_cast<int>(i);
  return g;
}

Grid Grid::cells(CellType type, const Eigen::MatrixXd& points, const Eigen::MatrixXi& cells) {
  const int k = type == CellType::triangle ? 3 : (type == CellType::quadrilateral || type == CellType::tetrahedron) ? 4 : 0;
  if (k == 0) throw InputError("xdmf: Grid::cells takes triangles, quadrilaterals or tetrahedra");
  if (cells.rows() != k)
    throw InputError("xdmf: " + std::string(topology_name(type)) + " cells need " + std::to_string(k) + " nodes, not " +
                     std::to_string(cells.rows()));
  if (cells.size() > 0 && (cells.minCoeff() < 0 || cells.maxCoeff() >= points.cols()))
    throw InputError("xdmf: a cell refers to a node outside 0.." + std::to_string(points.cols() - 1));
  Grid g;
  g.type_ = type;
  g.points_ = padded_points(points);
  g.cells_ = cells;
  return g;
}

Grid Grid::polylines(const std::vector<Eigen::Matrix3Xd>& lines) {
  Grid g;
  g.type_ = CellType::polyline;
  Eigen::Index n = 0;
  for (const auto& l : lines) {
    if (l.cols() < 1) throw InputError("xdmf: a polyline needs at least one point");
    n += l.cols();
  }
  g.points_.resize(3, n);
  g.cells_.resize(1, n + 2 * static_cast<Eigen::Index>(lines.size()));
  Eigen::Index p = 0, c = 0;
  for (const auto& l : lines) {
    g.cells_(0, c++) = 2;  // XDMF's Polyline in a Mixed topology, followed by its node count
    g.cells_(0, c++) = static_cast<int>(l.cols());
    for (Eigen::Index k = 0; k < l.cols(); ++k) {
      g.points_.col(p) = l.col(k);
      g.cells_(0, c++) = static_cast<int>(p++);
    }
  }
  g.line_count_ = static_cast<Eigen::Index>(lines.size());
  return g;
}

Grid Grid::image(const Eigen::Vector3d& origin, const Eigen::Vector3d& spacing, std::array<Eigen::Index, 3> dims) {
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1) throw InputError("xdmf: an image needs at least one point per axis");
  Grid g;
  g.type_ = CellType::image;
  g.origin_ = origin;
  g.spacing_ = spacing;
  g.dims_ = dims;
  return g;
}

Eigen::Index Grid::point_count() const {
  return type_ == CellType::image ? dims_[0] * dims_[1] * dims_[2] : points_.cols();
}

Eigen::Index Grid::cell_count() const {
  switch (type_) {
    case CellType::polyline: return line_count_;
    case CellType::image:
      return std::max<Eigen::Index>(dims_[0] - 1, 1) * std::max<Eigen::Index>(dims_[1] - 1, 1) *
             std::max<Eigen::Index>(dims_[2] - 1, 1);
    default: return cells_.cols();
  }
}

Grid& Grid::add(Field f) {
  if (!plain_name(f.name) || f.name == "points" || f.name == "cells")
    throw InputError("xdmf: array name '" + f.name + "' (plain names [A-Za-z0-9_.-], not points or cells)");
  for (const Field& o : fields_)
    if (o.name == f.name) throw InputError("xdmf: two arrays named '" + f.name + "'");
  if (type_ == CellType::image && f.center == Center::cell) throw InputError("xdmf: images take point arrays only");
  const Eigen::Index want = f.center == Center::node ? point_count() : cell_count();
  if (f.items() != want)
    throw InputError("xdmf: array '" + f.name + "' has " + std::to_string(f.items()) + " columns for " + std::to_string(want) +
                     (f.center == Center::node ? " points" : " cells"));
  if (f.components() < 1) throw InputError("xdmf: array '" + f.name + "' has no components");
  fields_.push_back(std::move(f));
  return *this;
}

// ---- files ----------------------------------------------------------------------------------

std::vector<StoredGrid> write_h5(const std::filesystem::path& h5, const std::vector<std::pair<std::string, const Grid*>>& grids) {
  for (std::size_t i = 0; i < grids.size(); ++i) {
    if (!plain_name(grids[i].first)) throw InputError("xdmf: grid name '" + grids[i].first + "' (plain names [A-Za-z0-9_.-])");
    for (std::size_t j = 0; j < i; ++j)
      if (grids[j].first == grids[i].first) throw InputError("xdmf: two grids named '" + grids[i].first + "'");
  }
  H5Writer w(h5);
  std::vector<StoredGrid> out;
  const std::string file_name = h5.filename().string();
  for (const auto& [name, grid] : grids) out.push_back({name, store(w, file_name, name, *grid)});
  w.commit();
  return out;
}

void write_xdmf(const std::filesystem::path& xdmf, const std::vector<StoredGrid>& grids, const std::string& name) {
  std::string t = kHead;
  if (grids.size() == 1) {
    t += grid_element(grids.front());
  } else {
    t += "<Grid Name=\"" + xml_escape(name.empty() ? xdmf.stem().string() : name) +
         "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    for (const auto& g : grids) t += grid_element(g);
    t += "</Grid>\n";
  }
  t += kTail;
  write_file_atomic(xdmf, t);
}

void write(const std::filesystem::path& xdmf, const Grid& grid, const std::string& name) {
  write(xdmf, {{name, &grid}});
}

void write(const std::filesystem::path& xdmf, const std::vector<std::pair<std::string, const Grid*>>& grids) {
  write_xdmf(xdmf, write_h5(h5_next_to(xdmf), grids));
}

Series::Series(std::filesystem::path xdmf, std::string name) : path_(std::move(xdmf)), name_(std::move(name)) {}

void Series::add(double time, const StoredGrid& grid) {
  std::string tv;
  append_number(tv, time);
  steps_.push_back(grid_element(grid, "\n  <Time Value=\"" + tv + "\"/>"));
  std::string t = kHead;
  t += "<Grid Name=\"" + xml_escape(name_) + "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& s : steps_) t += s;
  t += "</Grid>\n";
  t += kTail;
  write_file_atomic(path_, t);
}


H5Dataset read_h5_dataset(const std::filesystem::path& h5, const std::string& dataset) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported as InputError below
  const std::string where = h5.string() + ":" + dataset;
  if (std::error_code ec; !std::filesystem::is_regular_file(h5, ec)) throw InputError(h5.string() + ": no such file");
  Handle file(H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.get() < 0) throw InputError(h5.string() + ": not a readable HDF5 file");
  if (H5Lexists(file.get(), dataset.substr(0, dataset.rfind('/')).c_str(), H5P_DEFAULT) <= 0 ||
      H5Lexists(file.get(), dataset.c_str(), H5P_DEFAULT) <= 0)
    throw InputError(where + ": no such dataset");
  Handle set(H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (set.get() < 0) throw InputError(where + ": cannot open the dataset");
  Handle space(H5Dget_space(set.get()), H5Sclose), type(H5Dget_type(set.get()), H5Tclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > 8) throw InputError(where + ": unreadable shape");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  H5Dataset d;
  std::size_t count = 1;
  for (const hsize_t n : dims) {
    d.dims.push_back(static_cast<std::size_t>(n));
    count *= static_cast<std::size_t>(n);
  }
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) throw InputError(where + ": not a numeric dataset");
  d.integer = cls == H5T_INTEGER;
  d.type_size = H5Tget_size(type.get());
  d.values.resize(count);
  if (count > 0 && H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.values.data()) < 0) {
    H5Eclear2(H5E_DEFAULT);
    throw InputError(where + ": cannot read the data (corrupt file?)");
  }
  return d;
}

}  // namespace gh::xdmf

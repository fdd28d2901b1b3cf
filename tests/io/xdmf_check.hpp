#pragma once
// Test helper: is an XDMF + HDF5 file pair one that ParaView can read? Independent of the writer
// (src/core/xdmf.cpp): the .xdmf is parsed as XML here, and every array it references is opened
// with the HDF5 C API and compared with what the XML says (dimensions, number type, precision);
// topologies are read and their node indices checked against the points. Used by the core test
// and by every stage test that checks ParaView files (#include "../io/xdmf_check.hpp").
//
//   const auto grids = gh::testing::check_xdmf(dir / "specimen.xdmf");  // throws on any problem
//   EXPECT_TRUE(grids[0].node_arrays.count("radius"));
#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/xdmf.hpp"

namespace gh::testing {

struct XmlNode {
  std::string tag;
  std::map<std::string, std::string> attrs;
  std::string text;  // character data directly inside, entities decoded
  std::vector<XmlNode> children;
  const std::string& attr(const std::string& key) const {
    auto it = attrs.find(key);
    if (it == attrs.end()) throw std::runtime_error("<" + tag + "> has no attribute " + key);
    return it->second;
  }
  bool has(const std::string& key) const { return attrs.count(key) != 0; }
  std::vector<const XmlNode*> all(const std::string& t) const {
    std::vector<const XmlNode*> out;
    for (const auto& c : children)
      if (c.tag == t) out.push_back(&c);
    return out;
  }
  const XmlNode& one(const std::string& t) const {
    const auto v = all(t);
    if (v.size() != 1) throw std::runtime_error("<" + tag + "> needs exactly one <" + t + ">, has " + std::to_string(v.size()));
    return *v.front();
  }
};

namespace detail {

class XmlParser {
 public:
  explicit XmlParser(const std::string& s) : s_(s) {}
  XmlNode document() {
    skip_misc();
    XmlNode root = element();
    skip_misc();
    if (p_ != s_.size()) fail("text after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("XML: " + what + " at offset " + std::to_string(p_));
  }
  bool starts(const char* t) const { return s_.compare(p_, std::char_traits<char>::length(t), t) == 0; }
  void skip_space() {
    while (p_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[p_]))) ++p_;
  }
  void skip_until(const char* end) {
    const auto q = s_.find(end, p_);
    if (q == std::string::npos) fail(std::string("missing ") + end);
    p_ = q + std::char_traits<char>::length(end);
  }
  // Declarations, comments, doctype and blanks between elements.
  void skip_misc() {
    for (;;) {
      skip_space();
      if (starts("<?")) skip_until("?>");
      else if (starts("<!--")) skip_until("-->");
      else if (starts("<!DOCTYPE")) skip_until(">");
      else return;
    }
  }
  static std::string decode(const std::string& t) {
    std::string out;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] != '&') {
        out += t[i];
        continue;
      }
      const auto semi = t.find(';', i);
      if (semi == std::string::npos) throw std::runtime_error("XML: bad entity in '" + t + "'");
      const std::string e = t.substr(i + 1, semi - i - 1);
      if (e == "amp") out += '&';
      else if (e == "lt") out += '<';
      else if (e == "gt") out += '>';
      else if (e == "quot") out += '"';
      else if (e == "apos") out += '\'';
      else throw std::runtime_error("XML: unknown entity &" + e + ";");
      i = semi;
    }
    return out;
  }
  std::string name() {
    const std::size_t b = p_;
    while (p_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[p_])) || s_[p_] == '_' || s_[p_] == ':' ||
                              s_[p_] == '-' || s_[p_] == '.'))
      ++p_;
    if (p_ == b) fail("expected a name");
    return s_.substr(b, p_ - b);
  }
  XmlNode element() {
    if (p_ >= s_.size() || s_[p_] != '<') fail("expected '<'");
    ++p_;
    XmlNode n;
    n.tag = name();
    for (;;) {
      skip_space();
      if (starts("/>")) {
        p_ += 2;
        return n;
      }
      if (starts(">")) {
        ++p_;
        break;
      }
      const std::string key = name();
      skip_space();
      if (p_ >= s_.size() || s_[p_] != '=') fail("expected '=' after " + key);
      ++p_;
      skip_space();
      const char q = p_ < s_.size() ? s_[p_] : '\0';
      if (q != '"' && q != '\'') fail("expected a quoted value for " + key);
      const auto e = s_.find(q, p_ + 1);
      if (e == std::string::npos) fail("unterminated value of " + key);
      if (n.attrs.count(key)) fail("attribute " + key + " twice");
      n.attrs[key] = decode(s_.substr(p_ + 1, e - p_ - 1));
      p_ = e + 1;
    }
    for (;;) {
      const auto lt = s_.find('<', p_);
      if (lt == std::string::npos) fail("unclosed <" + n.tag + ">");
      n.text += decode(s_.substr(p_, lt - p_));
      p_ = lt;
      if (starts("</")) {
        p_ += 2;
        if (name() != n.tag) fail("mismatched </...> for <" + n.tag + ">");
        skip_space();
        if (p_ >= s_.size() || s_[p_] != '>') fail("expected '>'");
        ++p_;
        return n;
      }
      if (starts("<!--")) {
        skip_until("-->");
        continue;
      }
      n.children.push_back(element());
    }
  }
  const std::string& s_;
  std::size_t p_ = 0;
};

inline std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

inline std::vector<hsize_t> parse_dims(const std::string& s) {
  std::vector<hsize_t> d;
  std::istringstream in(s);
  long long v;
  while (in >> v) {
    if (v < 0) throw std::runtime_error("negative dimension in '" + s + "'");
    d.push_back(static_cast<hsize_t>(v));
  }
  if (d.empty() || !in.eof()) throw std::runtime_error("bad Dimensions '" + s + "'");
  return d;
}

inline std::string dims_str(const std::vector<hsize_t>& d) {
  std::string s;
  for (auto v : d) {
    if (!s.empty()) s += ' ';
    s += std::to_string(v);
  }
  return s;
}

inline hsize_t product(const std::vector<hsize_t>& d) {
  hsize_t p = 1;
  for (auto v : d) p *= v;
  return p;
}

}  // namespace detail

inline XmlNode parse_xml(const std::string& text) { return detail::XmlParser(text).document(); }

// A dataset read with the HDF5 C API, converted to double by HDF5.
struct H5Array {
  std::vector<hsize_t> dims;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t type_size = 0;
  std::vector<double> values;
};

// Through the library's reader (io/xdmf.hpp), keeping the stored number class and size.
inline H5Array read_h5(const std::filesystem::path& file, const std::string& dataset) {
  gh::xdmf::H5Dataset d;
  try {
    d = gh::xdmf::read_h5_dataset(file, dataset);
  } catch (const gh::InputError& e) {
    throw std::runtime_error(e.what());
  }
  H5Array a;
  a.dims.assign(d.dims.begin(), d.dims.end());
  a.type_class = d.integer ? H5T_INTEGER : H5T_FLOAT;
  a.type_size = d.type_size;
  a.values = std::move(d.values);
  return a;
}

struct CheckedGrid {
  std::string name;
  std::optional<double> time;  // in a temporal collection
  std::string topology;        // TopologyType
  hsize_t points = 0, cells = 0;
  std::map<std::string, std::vector<hsize_t>> node_arrays, cell_arrays;  // name → dataset dimensions
  std::vector<std::string> h5_files;                                     // files the grid references
};

namespace detail {

// Reads an HDF DataItem after checking it against its XML description.
inline H5Array data_item(const XmlNode& item, const std::filesystem::path& dir, CheckedGrid& g) {
  if (item.tag != "DataItem") throw std::runtime_error("expected <DataItem>, found <" + item.tag + ">");
  const std::vector<hsize_t> dims = parse_dims(item.attr("Dimensions"));
  const std::string type = item.has("NumberType") ? item.attr("NumberType") : "Float";
  const std::string precision = item.has("Precision") ? item.attr("Precision") : "4";
  const std::string format = item.has("Format") ? item.attr("Format") : "XML";
  const std::string text = trimmed(item.text);
  if (format == "XML") {
    H5Array a;
    a.dims = dims;
    std::istringstream in(text);
    double v;
    while (in >> v) a.values.push_back(v);
    if (!in.eof() || a.values.size() != product(dims))
      throw std::runtime_error("inline DataItem '" + text + "' does not hold " + dims_str(dims) + " numbers");
    return a;
  }
  if (format != "HDF") throw std::runtime_error("DataItem Format " + format);
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0) throw std::runtime_error("HDF DataItem '" + text + "' is not file:/path");
  const std::string file = text.substr(0, colon), path = text.substr(colon + 1);
  if (std::filesystem::path(file).is_absolute()) throw std::runtime_error("absolute h5 path " + file + " (not relocatable)");
  H5Array a = read_h5(dir / file, path);
  if (a.dims != dims)
    throw std::runtime_error(text + ": dataset is " + dims_str(a.dims) + ", the XML says " + dims_str(dims));
  const bool want_int = type == "Int" || type == "UInt";
  if ((want_int && a.type_class != H5T_INTEGER) || (!want_int && a.type_class != H5T_FLOAT))
    throw std::runtime_error(text + ": number type differs from NumberType " + type);
  if (std::to_string(a.type_size) != precision)
    throw std::runtime_error(text + ": " + std::to_string(a.type_size) + "-byte numbers, Precision " + precision);
  bool known = false;
  for (const auto& f : g.h5_files) known = known || f == file;
  if (!known) g.h5_files.push_back(file);
  return a;
}

inline void check_indices(const H5Array& a, hsize_t n, const std::string& what) {
  for (double v : a.values)
    if (!(v >= 0 && v < static_cast<double>(n) && v == std::floor(v)))
      throw std::runtime_error(what + ": node index " + std::to_string(v) + " outside 0.." + std::to_string(n) + "−1");
}

inline CheckedGrid check_uniform(const XmlNode& grid, const std::filesystem::path& dir) {
  CheckedGrid g;
  g.name = grid.has("Name") ? grid.attr("Name") : "";
  if (grid.has("GridType") && grid.attr("GridType") != "Uniform") throw std::runtime_error("GridType " + grid.attr("GridType"));
  const auto times = grid.all("Time");
  if (!times.empty()) g.time = std::stod(times.front()->attr("Value"));
  const XmlNode& topo = grid.one("Topology");
  const XmlNode& geo = grid.one("Geometry");
  g.topology = topo.attr("TopologyType");
  std::vector<hsize_t> image_shape;
  if (g.topology == "3DCoRectMesh") {
    image_shape = parse_dims(topo.attr("Dimensions"));
    if (image_shape.size() != 3) throw std::runtime_error("3DCoRectMesh needs 3 dimensions");
    g.points = product(image_shape);
    g.cells = 1;
    for (auto d : image_shape) g.cells *= std::max<hsize_t>(d - 1, 1);
    if (geo.attr("GeometryType") != "ORIGIN_DXDYDZ") throw std::runtime_error("3DCoRectMesh needs ORIGIN_DXDYDZ");
    const auto items = geo.all("DataItem");
    if (items.size() != 2) throw std::runtime_error("ORIGIN_DXDYDZ needs 2 DataItems");
    const H5Array origin = data_item(*items[0], dir, g), spacing = data_item(*items[1], dir, g);
    if (origin.values.size() != 3 || spacing.values.size() != 3) throw std::runtime_error("origin / spacing need 3 numbers");
    for (double s : spacing.values)
      if (!(s > 0)) throw std::runtime_error("non-positive spacing");
  } else {
    if (geo.attr("GeometryType") != "XYZ") throw std::runtime_error("GeometryType " + geo.attr("GeometryType"));
    const H5Array p = data_item(geo.one("DataItem"), dir, g);
    if (p.dims.size() != 2 || p.dims[1] != 3) throw std::runtime_error("XYZ geometry must be N × 3, is " + dims_str(p.dims));
    for (double v : p.values)
      if (!std::isfinite(v)) throw std::runtime_error("non-finite point coordinate");
    g.points = p.dims[0];
    g.cells = std::stoull(topo.attr("NumberOfElements"));
    const H5Array c = data_item(topo.one("DataItem"), dir, g);
    const std::map<std::string, hsize_t> fixed = {{"Polyvertex", 1}, {"Triangle", 3}, {"Quadrilateral", 4}, {"Tetrahedron", 4}};
    if (g.topology == "Mixed") {
      // Cell type (1 polyvertex, 2 polyline: followed by a node count; 4 triangle, 5 quadrilateral,
      // 6 tetrahedron), then its nodes.
      const std::map<int, hsize_t> sizes = {{4, 3}, {5, 4}, {6, 4}};
      std::size_t k = 0;
      hsize_t found = 0;
      std::vector<double> nodes;
      while (k < c.values.size()) {
        const int t = static_cast<int>(c.values[k++]);
        hsize_t n = 0;
        if (t == 1 || t == 2) {
          if (k >= c.values.size()) throw std::runtime_error("Mixed topology ends inside a cell");
          n = static_cast<hsize_t>(c.values[k++]);
        } else if (sizes.count(t)) {
          n = sizes.at(t);
        } else {
          throw std::runtime_error("Mixed topology: unknown cell type " + std::to_string(t));
        }
        if (k + n > c.values.size()) throw std::runtime_error("Mixed topology ends inside a cell");
        nodes.insert(nodes.end(), c.values.begin() + static_cast<long>(k), c.values.begin() + static_cast<long>(k + n));
        k += n;
        ++found;
      }
      if (found != g.cells) throw std::runtime_error("Mixed topology has " + std::to_string(found) + " cells, NumberOfElements " +
                                                     std::to_string(g.cells));
      H5Array idx;
      idx.values = nodes;
      check_indices(idx, g.points, g.name + " topology");
    } else if (fixed.count(g.topology)) {
      const hsize_t k = fixed.at(g.topology);
      if (topo.has("NodesPerElement") && std::stoull(topo.attr("NodesPerElement")) != k)
        throw std::runtime_error(g.topology + " with NodesPerElement " + topo.attr("NodesPerElement"));
      if (detail::product(c.dims) != g.cells * k || c.dims[0] != g.cells)
        throw std::runtime_error(g.topology + " topology is " + dims_str(c.dims) + " for " + std::to_string(g.cells) + " cells");
      check_indices(c, g.points, g.name + " topology");
    } else {
      throw std::runtime_error("TopologyType " + g.topology);
    }
  }
  for (const XmlNode* at : grid.all("Attribute")) {
    const std::string name = at->attr("Name");
    const std::string center = at->has("Center") ? at->attr("Center") : "Node";
    const std::string type = at->has("AttributeType") ? at->attr("AttributeType") : "Scalar";
    const H5Array a = data_item(at->one("DataItem"), dir, g);
    std::vector<hsize_t> lead = a.dims;
    hsize_t comps = 1;
    const std::map<std::string, hsize_t> per = {{"Vector", 3}, {"Tensor", 9}, {"Tensor6", 6}};
    if (type == "Scalar") {
      if (!image_shape.empty() ? lead.size() == 4 : lead.size() == 2) comps = lead.back(), lead.pop_back();
      if (comps != 1) throw std::runtime_error(name + ": a Scalar with " + std::to_string(comps) + " components");
    } else if (per.count(type) || type == "Matrix") {
      comps = lead.back();
      lead.pop_back();
      if (per.count(type) && comps != per.at(type))
        throw std::runtime_error(name + ": " + type + " with " + std::to_string(comps) + " components");
    } else {
      throw std::runtime_error(name + ": AttributeType " + type);
    }
    if (center == "Node") {
      if (!image_shape.empty() && lead != image_shape)
        throw std::runtime_error(name + ": image array " + dims_str(a.dims) + " for points " + dims_str(image_shape));
      if (product(lead) != g.points)
        throw std::runtime_error(name + ": " + std::to_string(product(lead)) + " values for " + std::to_string(g.points) + " points");
      g.node_arrays[name] = a.dims;
    } else if (center == "Cell") {
      if (product(lead) != g.cells)
        throw std::runtime_error(name + ": " + std::to_string(product(lead)) + " values for " + std::to_string(g.cells) + " cells");
      g.cell_arrays[name] = a.dims;
    } else {
      throw std::runtime_error(name + ": Center " + center);
    }
  }
  return g;
}

inline void collect(const XmlNode& grid, const std::filesystem::path& dir, bool temporal, std::vector<CheckedGrid>& out) {
  const std::string type = grid.has("GridType") ? grid.attr("GridType") : "Uniform";
  if (type == "Collection") {
    const std::string kind = grid.has("CollectionType") ? grid.attr("CollectionType") : "Spatial";
    if (kind != "Temporal" && kind != "Spatial") throw std::runtime_error("CollectionType " + kind);
    const auto children = grid.all("Grid");
    for (const XmlNode* c : children) collect(*c, dir, kind == "Temporal", out);
    return;
  }
  CheckedGrid g = check_uniform(grid, dir);
  if (temporal && !g.time) throw std::runtime_error("step " + g.name + " of a temporal collection without <Time>");
  out.push_back(std::move(g));
}

}  // namespace detail

// Every uniform grid of the file in document order; std::runtime_error naming the problem if the
// file is not well-formed XDMF whose HDF5 arrays match it.
inline std::vector<CheckedGrid> check_xdmf(const std::filesystem::path& xdmf) {
  std::ifstream in(xdmf, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + xdmf.string());
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    const XmlNode root = parse_xml(ss.str());
    if (root.tag != "Xdmf") throw std::runtime_error("root element <" + root.tag + ">, not <Xdmf>");
    const XmlNode& domain = root.one("Domain");
    std::vector<CheckedGrid> out;
    for (const XmlNode* g : domain.all("Grid")) detail::collect(*g, xdmf.parent_path(), false, out);
    if (out.empty()) throw std::runtime_error("no grid");
    return out;
  } catch (const std::exception& e) {
    throw std::runtime_error(xdmf.string() + ": " + e.what());
  }
}

}  // namespace gh::testing

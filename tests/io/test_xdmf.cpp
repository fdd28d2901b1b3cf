// XDMF + HDF5 output: each kind of grid written, read back with the HDF5 C API (shapes and
// values), and its .xdmf checked against the .h5 by the independent checker in xdmf_check.hpp.
#include "io/xdmf.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "xdmf_check.hpp"

namespace fs = std::filesystem;
using gh::testing::check_xdmf;
using gh::testing::read_h5;
using gh::xdmf::CellType;
using gh::xdmf::Grid;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gh_xdmf_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// No temporary left behind by a write (name.tmp.<pid>).
std::size_t temporaries(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

void expect_values(const gh::testing::H5Array& a, const Eigen::MatrixXd& m) {
  ASSERT_EQ(a.values.size(), static_cast<std::size_t>(m.size()));
  for (Eigen::Index k = 0; k < m.size(); ++k) EXPECT_EQ(a.values[static_cast<std::size_t>(k)], m.data()[k]) << k;
}

}  // namespace

TEST(Xdmf, PointCloudWithScalarVectorAndIntegerArrays) {
  const fs::path d = scratch("points");
  const Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 7);
  const Eigen::RowVectorXd r = Eigen::RowVectorXd::LinSpaced(7, 0.1, 0.7);
  const Eigen::Matrix3Xd v = Eigen::Matrix3Xd::Random(3, 7);
  Eigen::MatrixXi id(1, 7);
  id << 5, 3, 9, 1, 0, 2, 8;
  Grid g = Grid::point_cloud(p);
  g.point_field("radius", r).point_field("velocity", v).point_field("id", id);
  gh::xdmf::write(d / "cloud.xdmf", g, "spheres");

  const auto grids = check_xdmf(d / "cloud.xdmf");
  ASSERT_EQ(grids.size(), 1u);
  EXPECT_EQ(grids[0].name, "spheres");
  EXPECT_EQ(grids[0].topology, "Polyvertex");
  EXPECT_EQ(grids[0].points, 7u);
  EXPECT_EQ(grids[0].cells, 7u);
  EXPECT_EQ(grids[0].node_arrays.at("radius"), (std::vector<hsize_t>{7}));
  EXPECT_EQ(grids[0].node_arrays.at("velocity"), (std::vector<hsize_t>{7, 3}));
  EXPECT_EQ(grids[0].h5_files, std::vector<std::string>{"cloud.h5"});

  const auto pts = read_h5(d / "cloud.h5", "/spheres/points");
  EXPECT_EQ(pts.dims, (std::vector<hsize_t>{7, 3}));
  expect_values(pts, p);
  expect_values(read_h5(d / "cloud.h5", "/spheres/radius"), r);
  expect_values(read_h5(d / "cloud.h5", "/spheres/velocity"), v);
  const auto ids = read_h5(d / "cloud.h5", "/spheres/id");
  EXPECT_EQ(ids.type_class, H5T_INTEGER);
  expect_values(ids, id.cast<double>());
  EXPECT_EQ(temporaries(d), 0u);
  fs::remove_all(d);
}

TEST(Xdmf, TetrahedraAndTrianglesWithPointAndCellArrays) {
  const fs::path d = scratch("simplices");
  Eigen::Matrix3Xd p(3, 5);
  p << 0, 1, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 0, 1, 1;
  Eigen::MatrixXi tets(4, 2);
  tets << 0, 1, 1, 2, 2, 3, 3, 4;
  Grid g = Grid::cells(CellType::tetrahedron, p, tets);
  const Eigen::MatrixXd grad = Eigen::MatrixXd::Random(3, 2);
  const Eigen::MatrixXd tensor = Eigen::MatrixXd::Random(9, 2);
  g.point_field("u", Eigen::RowVectorXd::LinSpaced(5, 0, 4)).cell_field("grad_u", grad).cell_field("strain", tensor);
  gh::xdmf::write(d / "mesh.xdmf", g, "mesh");
  const auto grids = check_xdmf(d / "mesh.xdmf");
  ASSERT_EQ(grids.size(), 1u);
  EXPECT_EQ(grids[0].topology, "Tetrahedron");
  EXPECT_EQ(grids[0].cells, 2u);
  EXPECT_EQ(grids[0].cell_arrays.at("grad_u"), (std::vector<hsize_t>{2, 3}));
  EXPECT_EQ(grids[0].cell_arrays.at("strain"), (std::vector<hsize_t>{2, 9}));
  const auto c = read_h5(d / "mesh.h5", "/mesh/cells");
  EXPECT_EQ(c.dims, (std::vector<hsize_t>{2, 4}));
  expect_values(c, tets.cast<double>());
  expect_values(read_h5(d / "mesh.h5", "/mesh/grad_u"), grad);

  // 2D points are padded with z = 0.
  Eigen::MatrixXd p2(2, 3);
  p2 << 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXi tri(3, 1);
  tri << 0, 1, 2;
  gh::xdmf::write(d / "tri.xdmf", Grid::cells(CellType::triangle, p2, tri).cell_field("area", Eigen::MatrixXd::Constant(1, 1, 0.5)));
  EXPECT_EQ(check_xdmf(d / "tri.xdmf")[0].topology, "Triangle");
  const auto pts = read_h5(d / "tri.h5", "/data/points");
  EXPECT_EQ(pts.values, (std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  fs::remove_all(d);
}

TEST(Xdmf, QuadrilateralSurfaces) {
  const fs::path d = scratch("quads");
  Eigen::Matrix3Xd p(3, 6);
  p << 0, 1, 2, 0, 1, 2, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0;
  Eigen::MatrixXi q(4, 2);
  q << 0, 1, 1, 2, 4, 5, 3, 4;
  Eigen::MatrixXi face(1, 2);
  face << 7, 8;
  gh::xdmf::write(d / "walls.xdmf", Grid::cells(CellType::quadrilateral, p, q).cell_field("face", face), "walls");
  const auto g = check_xdmf(d / "walls.xdmf");
  EXPECT_EQ(g[0].topology, "Quadrilateral");
  EXPECT_EQ(g[0].cells, 2u);
  expect_values(read_h5(d / "walls.h5", "/walls/face"), face.cast<double>());
  fs::remove_all(d);
}

TEST(Xdmf, PolylinesOfDifferentLengthsWithLineAttributes) {
  const fs::path d = scratch("lines");
  std::vector<Eigen::Matrix3Xd> lines(2);
  lines[0] = Eigen::Matrix3Xd::Random(3, 3);
  lines[1] = Eigen::Matrix3Xd::Random(3, 2);
  Eigen::MatrixXi hand(1, 2);
  hand << 1, -1;
  Grid g = Grid::polylines(lines);
  EXPECT_EQ(g.cell_count(), 2);
  EXPECT_EQ(g.point_count(), 5);
  g.cell_field("handedness", hand);
  gh::xdmf::write(d / "lines.xdmf", g, "lines");
  const auto grids = check_xdmf(d / "lines.xdmf");
  EXPECT_EQ(grids[0].topology, "Mixed");
  EXPECT_EQ(grids[0].cells, 2u);
  EXPECT_EQ(grids[0].points, 5u);
  // XDMF Mixed: 2 (polyline), node count, nodes … per line.
  EXPECT_EQ(read_h5(d / "lines.h5", "/lines/cells").values, (std::vector<double>{2, 3, 0, 1, 2, 2, 2, 3, 4}));
  const auto pts = read_h5(d / "lines.h5", "/lines/points");
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(pts.values[static_cast<std::size_t>(a)], lines[0](a, 0));
    EXPECT_EQ(pts.values[static_cast<std::size_t>(12 + a)], lines[1](a, 1));
  }
  // No lines at all is a valid, empty file.
  gh::xdmf::write(d / "none.xdmf", Grid::polylines({}).cell_field("handedness", Eigen::MatrixXi(1, 0)), "lines");
  const auto none = check_xdmf(d / "none.xdmf");
  EXPECT_EQ(none[0].cells, 0u);
  EXPECT_EQ(none[0].points, 0u);
  fs::remove_all(d);
}

TEST(Xdmf, ImageMapWithMaskedPointsAndSpatialCollection) {
  const fs::path d = scratch("image");
  Eigen::MatrixXd m(4, 3);  // nx × ny, x fastest
  m << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, std::nan("");
  Grid a = Grid::image(Eigen::Vector3d(0.1, 0.2, 0.005), Eigen::Vector3d(0.01, 0.01, 0.01), {4, 3, 1});
  a.point_field("vz", Eigen::Map<const Eigen::RowVectorXd>(m.data(), m.size()));
  Grid b = Grid::image(Eigen::Vector3d(0.1, 0.2, 0.010), Eigen::Vector3d(0.01, 0.01, 0.01), {4, 3, 1});
  b.point_field("vz", Eigen::RowVectorXd::Zero(12));
  gh::xdmf::write(d / "maps.xdmf", {{"section_0.005", &a}, {"section_0.01", &b}});
  const auto grids = check_xdmf(d / "maps.xdmf");
  ASSERT_EQ(grids.size(), 2u);
  EXPECT_EQ(grids[0].topology, "3DCoRectMesh");
  EXPECT_EQ(grids[0].points, 12u);
  EXPECT_EQ(grids[1].name, "section_0.01");
  const auto vz = read_h5(d / "maps.h5", "/section_0.005/vz");
  EXPECT_EQ(vz.dims, (std::vector<hsize_t>{1, 3, 4}));
  EXPECT_EQ(vz.values[4], m(0, 1));  // (i = 0, j = 1): second row of x-fastest points
  EXPECT_TRUE(std::isnan(vz.values[11]));
  // Origin and spacing in XDMF's z, y, x order.
  const std::string xml = gh::read_file(d / "maps.xdmf");
  EXPECT_NE(xml.find(">0.005 0.2 0.1</DataItem>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("CollectionType=\"Spatial\""), std::string::npos);
  fs::remove_all(d);
}

TEST(Xdmf, TemporalSeriesRewrittenAfterEachStep) {
  const fs::path d = scratch("series");
  gh::xdmf::Series s(d / "particles.xdmf", "particles");
  for (int k = 0; k < 3; ++k) {
    const double t = 0.005 * k;
    Grid g = Grid::point_cloud(Eigen::Matrix3Xd::Constant(3, 4, t));
    g.point_field("radius", Eigen::RowVectorXd::Constant(4, 1.0 + k));
    const std::string h5 = "step_" + std::to_string(k) + ".h5";
    const auto stored = gh::xdmf::write_h5(d / h5, {{"particles", &g}});
    s.add(t, stored.front());
    const auto grids = check_xdmf(d / "particles.xdmf");
    ASSERT_EQ(grids.size(), static_cast<std::size_t>(k + 1));
    EXPECT_EQ(*grids.back().time, t);
    EXPECT_EQ(grids.back().h5_files, std::vector<std::string>{h5});
  }
  EXPECT_EQ(read_h5(d / "step_2.h5", "/particles/radius").values, std::vector<double>(4, 3.0));
  EXPECT_NE(gh::read_file(d / "particles.xdmf").find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_EQ(temporaries(d), 0u);
  fs::remove_all(d);
}

TEST(Xdmf, BadArraysAreInputErrors) {
  Grid g = Grid::point_cloud(Eigen::Matrix3Xd::Zero(3, 4));
  EXPECT_THROW(g.point_field("r", Eigen::RowVectorXd::Zero(3)), gh::InputError);   // 3 values, 4 points
  EXPECT_THROW(g.point_field("a b", Eigen::RowVectorXd::Zero(4)), gh::InputError); // not a plain name
  EXPECT_THROW(g.point_field("points", Eigen::RowVectorXd::Zero(4)), gh::InputError);
  g.point_field("r", Eigen::RowVectorXd::Zero(4));
  EXPECT_THROW(g.point_field("r", Eigen::RowVectorXd::Zero(4)), gh::InputError);   // twice
  Eigen::MatrixXi bad(3, 1);
  bad << 0, 1, 5;
  EXPECT_THROW(Grid::cells(CellType::triangle, Eigen::Matrix3Xd::Zero(3, 3), bad), gh::InputError);
  EXPECT_THROW(Grid::cells(CellType::tetrahedron, Eigen::Matrix3Xd::Zero(3, 3), bad), gh::InputError);
}

TEST(Xdmf, UnwritableFileIsARuntimeFailureNamingItWithoutHdf5Noise) {
  const fs::path d = scratch("fail");
  const fs::path target = d / "missing_dir" / "x.xdmf";
  testing::internal::CaptureStderr();
  try {
    gh::xdmf::write(target, Grid::point_cloud(Eigen::Matrix3Xd::Zero(3, 2)));
    ADD_FAILURE() << "no error";
  } catch (const gh::RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find((d / "missing_dir" / "x.h5").string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  // An existing pair is left intact when a rewrite fails half way: the .h5 is written first, under
  // a temporary name, and a bad grid name stops it before anything is renamed.
  Grid g = Grid::point_cloud(Eigen::Matrix3Xd::Zero(3, 2));
  gh::xdmf::write(d / "ok.xdmf", g, "a");
  const std::string before = gh::read_file(d / "ok.xdmf");
  EXPECT_THROW(gh::xdmf::write(d / "ok.xdmf", g, "bad name"), gh::InputError);
  EXPECT_EQ(gh::read_file(d / "ok.xdmf"), before);
  check_xdmf(d / "ok.xdmf");
  EXPECT_EQ(temporaries(d), 0u);
  fs::remove_all(d);
}

TEST(XdmfCheck, CatchesAMismatchBetweenTheXmlAndTheH5) {
  const fs::path d = scratch("check");
  gh::xdmf::write(d / "c.xdmf", Grid::point_cloud(Eigen::Matrix3Xd::Zero(3, 5)).point_field("r", Eigen::RowVectorXd::Zero(5)), "c");
  std::string xml = gh::read_file(d / "c.xdmf");
  auto tamper = [&](const std::string& from, const std::string& to) {
    std::string t = xml;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    gh::write_file_atomic(d / "t.xdmf", t);
    EXPECT_THROW(check_xdmf(d / "t.xdmf"), std::runtime_error) << from << " → " << to;
  };
  tamper("Dimensions=\"5 3\"", "Dimensions=\"6 3\"");  // geometry shape
  tamper("c.h5:/c/r", "c.h5:/c/missing");              // dataset path
  tamper("c.h5:/c/r", "other.h5:/c/r");                // file
  tamper("NumberOfElements=\"5\"", "NumberOfElements=\"4\"");
  tamper("</Xdmf>", "");                               // not well-formed XML
  fs::remove_all(d);
}

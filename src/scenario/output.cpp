#include "scenario/output.hpp"

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "io/contacts_csv.hpp"

namespace gh::scenario {

void write_snapshot_csv(const std::filesystem::path& path, const SnapshotView& v) {
  std::vector<std::string> cols = io::snapshot_columns();
  std::vector<io::StepWindow> windows;
  for (const auto& sw : v.step_windows) {
    windows.push_back({sw.nominal, sw.steps});
    for (const std::string& c : io::increment_columns(sw.nominal)) cols.push_back(c);
  }
  std::vector<std::string> head = {io::box_comment(v.box), io::state_comment({v.eps1, static_cast<long>(v.step), v.time}),
                                   io::increments_comment(v.window_steps, windows)};
  if (v.dimension == 2) head.insert(head.begin() + 1, io::dimension_comment(2));
  CsvWriter w(cols, head);
  const dem::Spheres& s = *v.spheres;
  const Vec3Array& start = *v.window_start;
  std::vector<double> row(cols.size());
  for (std::size_t i : *v.id_order) {
    const auto c = static_cast<Eigen::Index>(i);
    row[0] = static_cast<double>(s.id[i]);
    for (int k = 0; k < 3; ++k) {
      row[1 + k] = s.position(k, c);
      row[5 + k] = s.velocity(k, c);
      row[8 + k] = s.angular_velocity(k, c);
      row[11 + k] = s.rotation(k, c);
      row[14 + k] = s.position(k, c) - s.reference_position(k, c);
      row[17 + k] = s.position(k, c) - start(k, c);
    }
    row[4] = s.radius[c];
    row[20] = static_cast<double>((*v.contacts)[i]);
    for (std::size_t k = 0; k < v.step_windows.size(); ++k)
      for (int a = 0; a < 3; ++a) row[21 + 3 * k + static_cast<std::size_t>(a)] = s.position(a, c) - (*v.step_windows[k].start)(a, c);
    w.row(row.data(), row.size());
  }
  w.write(path);
}

xdmf::Grid particles_grid(const SnapshotView& v) {
  const dem::Spheres& s = *v.spheres;
  const Vec3Array& start = *v.window_start;
  const auto& order = *v.id_order;
  const auto n = static_cast<Eigen::Index>(order.size());
  Eigen::Matrix3Xd x(3, n), vel(3, n), w(3, n), rot(3, n), u(3, n), d(3, n);
  Eigen::RowVectorXd r(n);
  Eigen::MatrixXi id(1, n), contacts(1, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::size_t i = order[static_cast<std::size_t>(k)];
    const auto c = static_cast<Eigen::Index>(i);
    x.col(k) = s.position.col(c);
    vel.col(k) = s.velocity.col(c);
    w.col(k) = s.angular_velocity.col(c);
    rot.col(k) = s.rotation.col(c);
    u.col(k) = s.position.col(c) - s.reference_position.col(c);
    d.col(k) = s.position.col(c) - start.col(c);
    r[k] = s.radius[c];
    id(0, k) = static_cast<int>(s.id[i]);
    contacts(0, k) = (*v.contacts)[i];
  }
  xdmf::Grid g = xdmf::Grid::point_cloud(x);
  g.point_field("id", id)
      .point_field("radius", r)
      .point_field("contacts", contacts)
      .point_field("velocity", vel)
      .point_field("angular_velocity", w)
      .point_field("rotation", rot)
      .point_field("displacement", u)
      .point_field("increment", d);
  return g;
}

std::optional<xdmf::Grid> walls_grid(const SnapshotView& v) {
  // Corner k of the box: bit a of k set = the upper bound along axis a.
  Eigen::Matrix3Xd corners(3, 8);
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a) corners(a, k) = (k >> a) & 1 ? v.box.hi[a] : v.box.lo[a];
  std::vector<std::array<int, 5>> faces;  // four corners and the face number
  for (int f = 0; f < 6; ++f) {
    if (!v.wall_faces[static_cast<std::size_t>(f)]) continue;
    const int a = f / 2, side = f % 2, b = (a + 1) % 3, c = (a + 2) % 3;
    auto corner = [&](int hb, int hc) { return (side << a) | (hb << b) | (hc << c); };
    faces.push_back({corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1), f});
  }
  if (faces.empty()) return std::nullopt;
  Eigen::MatrixXi quads(4, static_cast<Eigen::Index>(faces.size())), face(1, quads.cols());
  for (Eigen::Index q = 0; q < quads.cols(); ++q) {
    for (int k = 0; k < 4; ++k) quads(k, q) = faces[static_cast<std::size_t>(q)][static_cast<std::size_t>(k)];
    face(0, q) = faces[static_cast<std::size_t>(q)][4];
  }
  xdmf::Grid g = xdmf::Grid::cells(xdmf::CellType::quadrilateral, corners, quads);
  g.cell_field("face", face);
  return g;
}

ParaviewSeries::ParaviewSeries(const std::filesystem::path& dir)
    : dir_(dir), particles_(dir / "particles.xdmf", "particles"), walls_(dir / "walls.xdmf", "walls"),
      membrane_(dir / "membrane.xdmf", "membrane") {}

void ParaviewSeries::add(const std::string& stem, const SnapshotView& v) {
  const xdmf::Grid particles = particles_grid(v);
  const std::optional<xdmf::Grid> walls = walls_grid(v);
  std::optional<xdmf::Grid> membrane;
  if (v.membrane) {
    const auto& m = *v.membrane;
    membrane = xdmf::Grid::cells(m.faces.rows() == 3 ? xdmf::CellType::triangle : xdmf::CellType::quadrilateral, m.nodes,
                                 m.faces);
  }
  std::vector<std::pair<std::string, const xdmf::Grid*>> grids = {{"particles", &particles}};
  if (walls) grids.push_back({"walls", &*walls});
  if (membrane) grids.push_back({"membrane", &*membrane});
  const auto stored = xdmf::write_h5(dir_ / (stem + ".h5"), grids);
  for (std::size_t k = 0; k < grids.size(); ++k) {
    xdmf::Series& s = grids[k].first == "particles" ? particles_ : grids[k].first == "walls" ? walls_ : membrane_;
    s.add(v.eps1, stored[k]);
  }
}

void ParaviewSeries::save(ArchiveWriter& out) const {
  out.put_tag("paraview-series");
  for (const xdmf::Series* s : {&particles_, &walls_, &membrane_}) {
    out.put(static_cast<std::uint64_t>(s->steps().size()));
    for (const std::string& step : s->steps()) out.put(step);
  }
}

void ParaviewSeries::load(ArchiveReader& in) {
  in.expect_tag("paraview-series");
  for (xdmf::Series* s : {&particles_, &walls_, &membrane_}) {
    const std::uint64_t n = in.get_uint64();
    if (n > in.remaining()) in.fail(in.offset(), "paraview series: bad step count");
    std::vector<std::string> steps(static_cast<std::size_t>(n));
    for (auto& step : steps) step = in.get_string();
    s->restore(std::move(steps));
  }
}

namespace {

// The engine's contacts and the external loads (a membrane's) by sphere id, for the contacts file.
io::ContactTable contact_table(const dem::Engine& engine) {
  const dem::Spheres& s = engine.spheres();
  const std::vector<dem::ContactForce> contacts = engine.contact_forces();
  std::vector<Eigen::Index> loaded;
  for (Eigen::Index i = 0; i < s.external_force.cols(); ++i)
    if (!s.external_force.col(i).isZero()) loaded.push_back(i);
  io::ContactTable t;
  const auto n = static_cast<Eigen::Index>(contacts.size() + loaded.size());
  t.force.resize(3, n);
  t.point.resize(3, n);
  t.normal.resize(3, n);
  Eigen::Index k = 0;
  for (const dem::ContactForce& c : contacts) {
    t.a.push_back(s.id[static_cast<std::size_t>(c.a)]);
    t.kind.push_back(c.wall() ? io::ContactKind::wall : io::ContactKind::sphere);
    t.b.push_back(c.wall() ? -1 - c.b : s.id[static_cast<std::size_t>(c.b)]);
    t.force.col(k) = c.force, t.point.col(k) = c.point, t.normal.col(k) = c.normal;
    ++k;
  }
  for (const Eigen::Index i : loaded) {
    const Vec3 f = s.external_force.col(i);
    t.a.push_back(s.id[static_cast<std::size_t>(i)]);
    t.kind.push_back(io::ContactKind::external);
    t.b.push_back(-1);
    t.force.col(k) = f;
    t.normal.col(k) = f.normalized();
    t.point.col(k) = s.position.col(i) - s.radius[i] * t.normal.col(k);  // where a load through the centre enters the grain
    ++k;
  }
  return t;
}

}  // namespace

void write_snapshot_files(const std::filesystem::path& dir, const std::string& stem, const SnapshotView& v, const dem::Engine& engine,
                          bool contacts, std::optional<ParaviewSeries>* paraview) {
  write_snapshot_csv(dir / (stem + ".csv"), v);
  if (contacts) io::write_contacts_csv(dir / ("contacts_" + stem + ".csv"), contact_table(engine), {v.eps1, static_cast<long>(v.step), v.time});
  if (paraview) {
    if (!*paraview) paraview->emplace(dir);
    (*paraview)->add(stem, v);
  }
}

void set_windows(SnapshotView& v, const SnapshotTarget& t) {
  v.window_start = &t.start_position;
  v.window_steps = v.step - t.start_step;
  v.step_windows.clear();
  for (const auto& w : t.step_windows)
    if (w.captured_at >= 0) v.step_windows.push_back({w.nominal, v.step - w.captured_at, &w.position});
}

}  // namespace gh::scenario

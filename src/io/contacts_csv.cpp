#include "io/contacts_csv.hpp"

#include <cmath>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"

namespace gh::io {

namespace {
const std::vector<std::string> kColumns = {"a", "kind", "b", "fx", "fy", "fz", "px", "py", "pz", "nx", "ny", "nz"};
}

void write_contacts_csv(const std::filesystem::path& path, const ContactTable& t, const RunState& state) {
  CsvWriter w(kColumns, {state_comment(state)});
  for (std::size_t k = 0; k < t.size(); ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    w.row({static_cast<double>(t.a[k]), static_cast<double>(static_cast<int>(t.kind[k])), static_cast<double>(t.b[k]), t.force(0, c),
           t.force(1, c), t.force(2, c), t.point(0, c), t.point(1, c), t.point(2, c), t.normal(0, c), t.normal(1, c), t.normal(2, c)});
  }
  w.write(path);
}

ContactTable parse_contacts_csv(std::string_view text, const std::string& source) {
  const CsvTable t = parse_csv(text, source, kColumns);
  const auto n = static_cast<Eigen::Index>(t.rows.rows());
  ContactTable out;
  auto integer = [&](const Eigen::VectorXd& col, Eigen::Index i, const char* name) {
    if (col(i) != std::floor(col(i)) || std::abs(col(i)) > 9e15)
      throw InputError(source + ":" + std::to_string(t.line_of_row[static_cast<std::size_t>(i)]) + ": " + name + " is not an integer");
    return static_cast<std::int64_t>(col(i));
  };
  const Eigen::VectorXd a = t.column("a"), kind = t.column("kind"), b = t.column("b");
  for (Eigen::Index i = 0; i < n; ++i) {
    out.a.push_back(integer(a, i, "a"));
    out.b.push_back(integer(b, i, "b"));
    const std::int64_t k = integer(kind, i, "kind");
    if (k < 0 || k > 2)
      throw InputError(source + ":" + std::to_string(t.line_of_row[static_cast<std::size_t>(i)]) + ": kind " + std::to_string(k) +
                       " is not 0 (sphere), 1 (wall) or 2 (external load)");
    out.kind.push_back(static_cast<ContactKind>(k));
  }
  auto block = [&](const char* x, const char* y, const char* z) {
    Eigen::Matrix3Xd m(3, n);
    m.row(0) = t.column(x).transpose();
    m.row(1) = t.column(y).transpose();
    m.row(2) = t.column(z).transpose();
    return m;
  };
  out.force = block("fx", "fy", "fz");
  out.point = block("px", "py", "pz");
  out.normal = block("nx", "ny", "nz");
  return out;
}

ContactTable read_contacts_csv(const std::filesystem::path& path) { return parse_contacts_csv(read_file(path), path.string()); }

}  // namespace gh::io

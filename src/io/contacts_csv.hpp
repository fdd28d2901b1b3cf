#pragma once
// The contact list of a snapshot (`output.contacts = true`: snapshots/contacts_eps_<ε1>.csv), for
// the micromechanics (dem/micromechanics.hpp, `grainhodge analyze`): one writer, one reader.
//
//   # eps1 <value> step <n> time <t>
//   a,kind,b,fx,fy,fz,px,py,pz,nx,ny,nz
// a: sphere id; kind 0: a sphere–sphere contact with sphere id b, the force on b; kind 1: a wall
// contact, b the engine's wall index, the force on a; kind 2: an external load on a (a membrane's
// pressure), b = −1, the force on a. p: the point the force acts at (a contact's middle of the
// overlap; an external load: where it enters the grain's surface, x_a − R·f/|f|); n: the unit
// normal a → b (wall → sphere; an external load: its direction). SI units.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "io/snapshot_format.hpp"

namespace gh::io {

enum class ContactKind : int { sphere = 0, wall = 1, external = 2 };

struct ContactTable {
  std::vector<std::int64_t> a, b;
  std::vector<ContactKind> kind;
  Eigen::Matrix3Xd force, point, normal;
  std::size_t size() const { return a.size(); }
};

void write_contacts_csv(const std::filesystem::path& path, const ContactTable& t, const RunState& state);
// InputError naming the file and line: missing columns, a kind other than 0, 1, 2, ids that are
// not integers, non-finite values.
ContactTable parse_contacts_csv(std::string_view text, const std::string& source);
ContactTable read_contacts_csv(const std::filesystem::path& path);

}  // namespace gh::io

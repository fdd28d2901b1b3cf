#pragma once
// The micromechanics of a snapshot from its contact list (io/contacts_csv.hpp, written by runs with
// `output.contacts = true`): the Love–Weber stress averaged over the snapshot's box and the
// contact-normal fabric (dem/micromechanics.hpp has the formulas). Compression positive.
#include <Eigen/Core>
#include <cstddef>

#include "analysis/snapshot.hpp"
#include "io/contacts_csv.hpp"

namespace gh::analysis {

struct Micromechanics {
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();  // Love–Weber over the box volume [Pa]
  Eigen::Matrix3d fabric = Eigen::Matrix3d::Zero();  // of the sphere–sphere contacts
  double anisotropy = 0.0;                           // a_1 − a_3
  std::size_t sphere_contacts = 0, wall_contacts = 0, external_loads = 0;
};

// InputError naming `source` when a contact names a sphere id the snapshot does not hold.
Micromechanics micromechanics(const Snapshot& snapshot, const io::ContactTable& contacts, const std::string& source);

}  // namespace gh::analysis

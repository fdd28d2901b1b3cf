#pragma once
// Specimen generator: a cloud of spheres drawn from a grading curve, placed without overlaps in an
// enlarged box, compacted by six servo walls to a target void ratio e0 under an isotropic confining
// stress σc, relaxed to equilibrium, with the paper's friction restored. docs/specimen.md.
//
// Densification (reduced-friction compaction, the idea of YADE's REFD loop):
//   1. the walls close in with one isotropic strain (the box keeps the target's shape), servoed so
//      that the mean wall stress approaches σc, with the inter-particle friction lowered to
//      `initial_friction`;
//   2. once the assembly is in equilibrium at σc (unbalanced force ratio < stage_unbalanced and the
//      mean wall stress within stress_tolerance of σc), e is measured; while e > e0 + e0_tolerance
//      the friction is multiplied by friction_factor (set to 0 below min_friction) and step 2
//      repeats — less friction lets grains slide into a denser arrangement. A stage that reaches
//      e ≤ e0 + e0_tolerance under σc ends there;
//   3. the paper's friction is restored and the assembly relaxed, each wall servoed to σc on its
//      own, to the final criterion (unbalanced ratio < unbalanced_tolerance, every wall stress
//      within stress_tolerance of σc).
// During generation the densities are scaled (CompactionParams::density_scaling) for a longer
// stable time step; the result holds positions and radii only.
// If even frictionless compaction leaves e above the target the method cannot reach it and the
// generator fails (RuntimeFailure) naming the e it reached.
//
// Void ratio: e = (V_box − V_s)/V_s with V_box the box bounded by the walls' planes (their inner
// faces: the walls are rigid planes of zero thickness) and V_s = Σ 4/3·π·R³. The wall zone — the
// looser layer of grains against each wall — is part of the specimen, as in a laboratory specimen
// whose volume is measured between its platens; sphere–sphere and sphere–wall overlaps (≈ 0.1–0.5 %
// of a radius at 200 kPa) are not subtracted from V_s: their lens volumes are below 1e-4 of V_s.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/guards.hpp"
#include "dem/material.hpp"
#include "specimen/grading.hpp"
#include "specimen/packing.hpp"

namespace gh::specimen {

struct CompactionParams {
  double loose_solid_fraction = 0.30;  // solid fraction of the initial cloud (random placement) [-]
  double initial_friction = 10.0 * M_PI / 180.0;  // friction angle during the first compaction [rad]
  double friction_factor = 0.5;        // friction multiplier between densification stages (0, 1)
  double min_friction = 0.1 * M_PI / 180.0;  // below this the next stage is frictionless [rad]
  double strain_rate = 20.0;           // cap on the walls' closing speed / half box length [1/s]
  double damping = 0.3;                // Cundall local damping during compaction and relaxation [-]
  double servo_gain = 0.5;             // Wall::servo_gain [-]
  double time_step_factor = 0.5;       // dt = factor · p_wave_time_step [-]
  // Density scaling: during generation each sphere of radius R gets the density ρ·(R_max/R)², so
  // every sphere has the largest one's natural period and dt is set by R_max instead of R_min.
  // A static equilibrium does not depend on the masses, and only positions and radii are written.
  bool density_scaling = true;
  double e0_tolerance = 0.005;         // accepted |e − e0| [-]
  double stress_tolerance = 0.02;      // accepted |σ_wall − σc|/σc [-]
  double stage_unbalanced = 1e-2;      // equilibrium criterion between densification stages [-]
  double unbalanced_tolerance = 1e-3;  // final equilibrium criterion [-]
  // Opening (docs/specimen.md §3, "Fewer contacts at the same e0"): when > 0, the densified
  // assembly is settled at its stage's friction, dilated about the box centre by this linear
  // strain (centres and walls; every contact opens once it exceeds the overlaps, ≈ 0.1–0.5 % of a
  // radius), and compressed again to σc with the paper's friction, which jams it with fewer
  // contacts at almost the same e. 0: off (the default).
  double opening_strain = 0.0;         // [-]
  long max_steps = 2'000'000;          // RuntimeFailure beyond this
  long check_interval = 100;           // steps between equilibrium checks
  long progress_interval = 2000;       // steps between progress lines on stderr
};

struct SpecimenParams {
  // 2: a layer of spheres in plane motion (docs/specimen.md, "2D"): four walls in x and y, every
  // centre on the mid-plane of the box's z range, which is the layer's thickness (the depth over
  // which wall forces make stresses); void ratio and coordination of the discs in the plane.
  int dimension = 3;
  Vec3 box_size = Vec3(0.04, 0.14, 0.08);  // target final box (x width, y height, z depth or 2D thickness) [m]
  GradingCurve grading = GradingCurve::linear(1.25e-3, 3.75e-3);
  double e0 = 0.53;                        // target void ratio [-]
  double confining_stress = 200e3;         // σc [Pa]
  std::uint64_t seed = 1;
  dem::Material material;                  // the paper's constants (friction restored at the end)
  dem::WallMaterial wall_material;         // frictionless walls
  CompactionParams compaction;
  bool quiet = false;                      // no progress lines on stderr
  int threads = 0;                         // OpenMP threads of the engine (0: OpenMP's default);
                                           // the packing is the same bits for any count
  // Split the compaction into one domain per rank of MPI_COMM_WORLD (dem/mpi_domain.hpp; MPI
  // initialised, generate() called on every rank with the same parameters): the packing is the
  // same bits as in one process, for any rank count.
  bool mpi = false;
};

// Lowest e0 the method is accepted to aim at. Frictionless random close packings of spheres with
// d_max/d_min ≈ 3 reach a solid fraction of about 0.66–0.67 (e ≈ 0.50–0.52) in the bulk, and the
// looser layer against the walls raises the void ratio of a walled box above that; wider gradings
// pack denser (smaller grains fill the voids). The bound is therefore 0.50 for d_max/d_min ≤ 3 and
// lowered to 0.40 for the widest gradings, interpolated in log(d_max/d_min) up to a ratio of 10.
// In 2D the same for the discs in the plane: frictionless compaction of the paper's grading in a
// 4 × 14 cm layer stops at e = 0.193 (area fraction 0.838, measured); the bound is 0.18, lowered
// to 0.13 for the widest gradings in the same way.
double lowest_reachable_e0(const GradingCurve& g, int dimension = 3);

// Throws InputError listing every problem: non-positive sizes, stresses, densities, moduli; a box
// dimension below d_max; e0 outside [lowest_reachable_e0, 1/loose_solid_fraction − 1); parameters
// out of range.
void validate(const SpecimenParams& p);

// The expected size of a generation, checked before it starts (unit slips, memory): the sphere
// count box volume / (1 + e0) / the grading's mean grain volume, and the memory it needs.
struct SpecimenEstimate {
  double spheres = 0;
  double memory_bytes = 0;
  std::vector<std::string> warnings;
};
// InputError listing every refusal (a box in mm, young in GPa, σc in kPa, memory above the limit).
SpecimenEstimate preflight(const SpecimenParams& p, const GuardLimits& limits);

struct SpecimenResult {
  Packing packing;              // final centres, radii and wall box
  double e0 = 0.0;              // measured void ratio
  double coordination = 0.0;    // 2 · sphere–sphere contacts / spheres
  double wall_stress[6] = {};   // x−, x+, y−, y+, z−, z+ [Pa], compressive positive (2D: no z walls, 0)
  double grading_deviation = 0.0;  // max |ΔF| (mass fraction)
  double unbalanced = 0.0;      // final unbalanced force ratio
  double compaction_friction = 0.0;  // friction of the last densification stage [rad]
  int stages = 0;               // densification stages run
  double mean_overlap = 0.0, max_overlap = 0.0;  // sphere–sphere overlap / smaller radius
  double max_wall_overlap = 0.0;                 // sphere–wall penetration / radius
  long steps = 0;
  double dt = 0.0;              // [s]
  double seconds = 0.0;         // wall-clock time [s]
  bool e0_met = false;          // |e − e0| ≤ e0_tolerance
  // With CompactionParams::opening_strain: the densified assembly's state before it was opened.
  double dense_e = 0.0, dense_coordination = 0.0;
  int mpi_ranks = 1;            // SpecimenParams::mpi: the ranks, and how often their domains were built anew
  long domain_rebuilds = 0;
};

// Runs the whole generation (validate() first). RuntimeFailure if e0 cannot be reached or
// max_steps is exceeded.
SpecimenResult generate(const SpecimenParams& p);

// Places the spheres (diameters) without overlap uniformly at random in `box`, largest first
// (random sequential addition on a cell grid); RuntimeFailure if one finds no room in 10 000 tries.
// `planar`: every centre on the box's mid-plane in z (a 2D layer).
Vec3Array place_randomly(const Eigen::VectorXd& radii, const Box& box, std::uint64_t seed, bool planar = false);

// e = (V_box − V_s)/V_s, V_s = Σ 4/3·π·R³ (2D: (A − Σ π·R²)/Σ π·R²), V_box from the packing's box
// (InputError without one).
double void_ratio(const Packing& p);

// ParaView file pair `xdmf` + the .h5 next to it (io/xdmf.hpp): one point per sphere with the
// point array `radius` [m] (ParaView: Glyph → Sphere, scale by radius, factor 2).
void write_paraview(const std::filesystem::path& xdmf, const Packing& p);

}  // namespace gh::specimen

// The two loops that cost most of a step, over structure-of-arrays data and several beads or
// contacts at once (simd.h): the first half of the step with the plate contacts, bead by bead, and
// every pair of the half list. Each result is bitwise what the scalar code gives, whatever the
// instruction set.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/dem/material.h"

namespace siloflow::dem {

// What the contact loops read of a bead, for itself and as a neighbour: one or two cache lines
// instead of nine arrays. Positions at t + dt and the predicted velocities there.
struct MotionState {
  double x, y, z, vx, vy, vz, wx, wy, wz;
};

// What a pair put on its owner in the last step, as two four-wide rows (the fourth lanes are
// zero): a bead's sum over its pairs then takes two loads per pair. The partner takes −force and
// the same torque (equal spheres).
struct alignas(64) PairLoad {
  double force[4];
  double torque[4];
};

// The half list's pairs (owner < partner in the sort order), structure of arrays: each pair's
// tangential spring; and the slots of the pairs' last loads, which the engine lays out (a slot
// may serve several pairs in turn), the last one always zero, for the padding of the incidence
// table.
struct PairArrays {
  std::vector<std::uint32_t> owner, partner;
  std::array<std::vector<double>, 3> spring;
  std::vector<PairLoad> load;
  std::size_t size() const { return partner.size(); }
  void resize(std::size_t pairs);
  std::size_t bytes() const;
};

// Each bead's pairs, `width` entries per bead: 2s for a pair it owns whose load is in slot s,
// 2s + 1 for one it is the partner of, padded with the zero slot. Fixed-width rows keep the loop
// that sums them free of data-dependent exits.
struct IncidenceTable {
  std::vector<std::uint32_t> entry;
  std::size_t width = 0;
  // slot: where each pair's load is in PairArrays::load; zero_slot: a record that stays zero.
  void build(const PairArrays& pairs, std::size_t beads, const std::vector<std::uint32_t>& slot,
             std::uint32_t zero_slot);
  std::size_t bytes() const { return entry.capacity() * sizeof(std::uint32_t); }
};

// Pairs [first, last): springs updated in `pairs`, loads written to load[0, last − first).
// Returns the largest overlap (cm).
double pair_forces(const ContactConstants& c, double dt, const MotionState* motion,
                   PairArrays& pairs, std::size_t first, std::size_t last, PairLoad* load);

// The beads, structure of arrays, as the first half of a step reads and writes them.
struct BeadArrays {
  double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz;
  // In: the last step's force and torque (for the kick); out: the plates' at t + dt.
  double *fx, *fy, *fz, *tx, *ty, *tz;
  double *plate_sx, *plate_sy, *plate_sz;  // the spring of the plate contact
  const double *x0, *z0;                   // positions at the last rebuild
  const std::uint8_t* crossed;             // already counted at the exit line
  MotionState* motion;                     // out
};

// The domain a bead must stay in (|x| <= x_limit, 0 <= y <= gap, z <= top), and the half-kicks
// (dt/2m, dt/2I).
struct Domain {
  double x_limit_cm, gap_cm, top_cm;
  double kick_per_force, kick_per_torque;
};

// A bead whose centre went from z > 0 to z <= 0 in this step (not counted before), with what the
// crossing's interpolation needs of the start of the step.
struct CrossingCandidate {
  std::uint32_t index;
  double x_old, z_old, vx_old, vz_old;
};

struct DriftOutcome {
  double max_displacement2 = 0.0;            // since the last rebuild, cm²
  double max_overlap = 0.0;                  // with the plates, cm
  std::optional<std::size_t> first_outside;  // the first bead out of the domain or not finite
  std::array<double, 3> plate_load{};        // force on the plates, dyn
};

// Beads [first, last): the first half-kick and the drift, the motion the contact loops read, and
// the plate contacts at t + dt (a bead touches at most one plate, the gap being wider than a bead),
// whose force and torque replace the last step's in f, t. Crossings are appended.
DriftOutcome drift_and_plates(const ContactConstants& c, double dt, const Domain& domain,
                              const BeadArrays& beads, std::size_t first, std::size_t last,
                              std::vector<CrossingCandidate>& crossings);

// What completing an exit-line crossing needs of the end of the step: vx, vz (cm/s), z (cm).
struct StepEnd {
  double vx, vz, z;
};

// Beads [first, last): each bead's pair loads summed in its incidence order, added to its plate and
// wall loads (in f, t, which then hold the step's total) and its weight (dyn), and the second
// half-kick (domain's dt/2m, dt/2I). The end of the step of the `watch` beads (sorted, in
// [first, last)) goes to `watched`.
void second_half_kick(const Domain& domain, const BeadArrays& beads, const PairArrays& pairs,
                      const IncidenceTable& incidences, double weight_dyn, std::size_t first,
                      std::size_t last, const std::uint32_t* watch, std::size_t watch_count,
                      StepEnd* watched);

// second_half_kick of one step fused with drift_and_plates of the next, bead by bead (the kick's
// force and velocities stay in registers), with the same results as the two in turn.
DriftOutcome kick_and_drift(const ContactConstants& c, double dt, const Domain& domain,
                            const BeadArrays& beads, const PairArrays& pairs,
                            const IncidenceTable& incidences, double weight_dyn, std::size_t first,
                            std::size_t last, const std::uint32_t* watch, std::size_t watch_count,
                            StepEnd* watched, std::vector<CrossingCandidate>& crossings);

}  // namespace siloflow::dem

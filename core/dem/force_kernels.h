// The two loops that cost most of a step, over structure-of-arrays data and several beads or
// contacts at once (simd.h): the beads' own contacts (plates), kicks and drift, bead by bead, and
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
// instead of nine arrays. Positions at t + dt and the predicted velocities there. It is the only
// home of the positions: the drift reads them from here, so the sweep streams no second copy.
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

// Each bead's pairs, `width` entries per bead: for a pair whose load is in slot s, the index of
// the slot's first double (8s: the kick reads the loads as doubles, so no shift decodes it), with
// bit 31 set where the bead is the pair's partner (kPartner: broadcast to 32-bit lanes, it is
// the sign bit of each double, which the kick flips with it); padded with the zero slot.
// Fixed-width rows keep the loop that sums them free of data-dependent exits. A row's order is
// the order of its bead's sum: the owned pairs in pair order, then the partnered ones in pair
// order (the engine lays the rows out, Simulation::Impl::fill_incidences).
struct IncidenceTable {
  static constexpr std::uint32_t kPartner = 1u << 31;
  static constexpr std::size_t kDoublesPerSlot = sizeof(PairLoad) / sizeof(double);
  // 2^28 slots: some 270 million pairs, where the largest bed the service accepts, 10^7 beads,
  // lists some 35 million.
  static constexpr std::size_t kMaxSlots = kPartner / kDoublesPerSlot;
  static std::uint32_t owned(std::size_t slot) {
    return static_cast<std::uint32_t>(slot * kDoublesPerSlot);
  }
  static std::uint32_t partnered(std::size_t slot) { return owned(slot) | kPartner; }

  std::vector<std::uint32_t> entry;
  std::size_t width = 0;
  std::size_t bytes() const { return entry.capacity() * sizeof(std::uint32_t); }
};

// Pairs [first, last): springs updated in `pairs`, loads written to load[0, last − first).
// Returns the largest overlap (cm). Blocks of eight pairs where the CPU has AVX-512 (x86-64-v4),
// of four elsewhere; the two forms give bitwise the same results and can be called as such.
double pair_forces(const ContactConstants& c, double dt, const MotionState* motion,
                   PairArrays& pairs, std::size_t first, std::size_t last, PairLoad* load);
double pair_forces_four_lanes(const ContactConstants& c, double dt, const MotionState* motion,
                              PairArrays& pairs, std::size_t first, std::size_t last,
                              PairLoad* load);
// The engine's form where pair_kernel_has_eight_lanes() (the CPU has AVX-512); compiled for every
// instruction set (kernel_isa.h), it runs anywhere.
double pair_forces_eight_lanes(const ContactConstants& c, double dt, const MotionState* motion,
                               PairArrays& pairs, std::size_t first, std::size_t last,
                               PairLoad* load);
bool pair_kernel_has_eight_lanes();

// The beads, structure of arrays, as the kernels read and write them. A bead's position lives only
// in its motion record: the contact loops read it there, and so does the drift.
struct BeadArrays {
  double *vx, *vy, *vz, *wx, *wy, *wz;  // after the first half-kick: v, ω at t + dt/2
  // The step's force and torque, stored only where a call to advance ends (the next one's first
  // half-kick reads them); a sweep keeps them in registers.
  double *fx, *fy, *fz, *tx, *ty, *tz;
  double *plate_sx, *plate_sy, *plate_sz;  // the spring of the plate contact
  const double *x0, *z0;                   // positions at the last rebuild
  const std::uint8_t* crossed;             // already counted at the exit line
  MotionState* motion;                     // positions at t + dt, predicted velocities there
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

// Appends to a kernel's list of crossings. Out of line, in a file compiled once: the vector's
// growth, left out of line in a kernel's object, would be a weak symbol of each instruction set's
// (kernel_isa.h). Crossings are rare, so the call costs nothing that shows.
void append_crossing(std::vector<CrossingCandidate>& crossings, const CrossingCandidate& crossing);

// What the drift found: the largest displacement since the last rebuild, the largest speed it
// moved a bead at, and the first bead out of the domain; and what the plate contacts found.
struct DriftOutcome {
  double max_displacement2 = 0.0;            // since the last rebuild, cm²
  double max_speed2 = 0.0;                   // in the x–z plane, cm²/s²
  double max_overlap = 0.0;                  // with the plates, cm
  std::optional<std::size_t> first_outside;  // the first bead out of the domain or not finite
  std::array<double, 3> plate_load{};        // force on the plates, dyn
};

// Beads [first, last): the first half-kick with the force and torque in f, t, the drift and the
// motion the contact loops read. Crossings are appended.
DriftOutcome drift(double dt, const Domain& domain, const BeadArrays& beads, std::size_t first,
                   std::size_t last, std::vector<CrossingCandidate>& crossings);

// What completing an exit-line crossing needs of the end of the step: vx, vz (cm/s), z (cm).
struct StepEnd {
  double vx, vz, z;
};

constexpr int kWallSlots = 3;  // segments a bead can be near at once (a corner has two)

// The wall contacts of one bead in this step, in segment order: each touching segment's force on
// the bead and torque, for the kick to add one by one after the plate's.
struct WallLoad {
  int count = 0;
  double force[kWallSlots][3], torque[kWallSlots][3];
};

// What the second half-kick adds besides the beads and the pairs: the walls' loads of the beads
// near one (`wall_count` of them, sorted, in [first, last)), and the weight (dyn).
struct KickExtras {
  const std::uint32_t* wall_bead;
  const WallLoad* wall_load;
  std::size_t wall_count;
  double weight_dyn;
};

// The beads a kick reports the end of the step of: `count` of them, sorted, in [first, last).
struct Watch {
  const std::uint32_t* bead;
  std::size_t count;
  StepEnd* out;
};

// Beads [first, last): each bead's force and torque at t + dt: its plate contact (from its motion
// record), its walls' loads, its pair loads summed in its incidence order and its weight; and the
// second half-kick (domain's dt/2m, dt/2I), whose force, torque and velocities are stored. Returns
// the plates' part of the outcome.
DriftOutcome second_half_kick(const ContactConstants& c, double dt, const Domain& domain,
                              const BeadArrays& beads, const PairArrays& pairs,
                              const IncidenceTable& incidences, const KickExtras& extras,
                              std::size_t first, std::size_t last, const Watch& watch);

// second_half_kick of one step fused with the drift of the next, bead by bead (the kick's force
// and velocities stay in registers and are not stored), with the same results as the two in turn.
DriftOutcome kick_and_drift(const ContactConstants& c, double dt, const Domain& domain,
                            const BeadArrays& beads, const PairArrays& pairs,
                            const IncidenceTable& incidences, const KickExtras& extras,
                            std::size_t first, std::size_t last, const Watch& watch,
                            std::vector<CrossingCandidate>& crossings);

}  // namespace siloflow::dem

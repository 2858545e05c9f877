// The two contact loops that cost most of a step, over structure-of-arrays data and several
// contacts at once (simd.h): every pair of the half list, and every bead against the plates. Each
// contact's result is bitwise what the scalar contact law gives, whatever the instruction set.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "worker/dem/material.h"

namespace siloflow::dem {

// What the contact loops read of a bead, for itself and as a neighbour: one or two cache lines
// instead of nine arrays. Positions at t + dt and the predicted velocities there.
struct MotionState {
  double x, y, z, vx, vy, vz, wx, wy, wz;
};

// The half list's pairs (owner < partner in the sort order), structure of arrays: each pair's
// tangential spring, and the force and torque it put on its owner in the last step (the partner
// takes −force and the same torque).
struct PairArrays {
  std::vector<std::uint32_t> owner, partner;
  std::array<std::vector<double>, 3> spring, force, torque;
  std::size_t size() const { return partner.size(); }
  void resize(std::size_t pairs);
  std::size_t bytes() const;
};

// Per bead (structure of arrays): the spring of its plate contact (a bead touches at most one
// plate, the gap being wider than a bead) and the force and torque the plates put on it.
struct PlateArrays {
  std::array<double*, 3> spring, force, torque;
};

// Pairs [first, last): forces, torques and springs written to `pairs`. Returns the largest
// overlap (cm).
double pair_forces(const ContactConstants& c, double dt, const MotionState* motion,
                   PairArrays& pairs, std::size_t first, std::size_t last);

// Beads [first, last) against the plates y = 0 and y = gap_cm: each bead's plate force and torque
// written (0 without contact), its spring updated. Adds the force on the plates to `load` and
// returns the largest overlap (cm).
double plate_forces(const ContactConstants& c, double dt, double gap_cm, const MotionState* motion,
                    const PlateArrays& plates, std::size_t first, std::size_t last,
                    std::array<double, 3>& load);

}  // namespace siloflow::dem

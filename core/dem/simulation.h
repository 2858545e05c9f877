// The DEM engine: beads between two plates in a silo of wall segments, advanced by velocity Verlet.
//
// Data layout: structure of arrays, beads re-sorted by cell at every neighbour-list rebuild. The
// neighbour list is a half list (each pair once, owned by its lower index); a pair's force is
// written to its slot, then every bead sums its own slots in a fixed order. So the result is
// bitwise the same whatever the thread count, and each pair is evaluated once.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/dem/bead_state.h"
#include "core/dem/material.h"
#include "core/dem/silo_geometry.h"
#include "core/dem/simulation_config.h"

namespace siloflow::dem {

// A run that cannot go on: NaN, a bead out of the domain, an overlap beyond the bound.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StateWriter;
class StateReader;

class Simulation {
 public:
  Simulation(const SimulationConfig& config, const std::vector<BeadState>& beads, int threads);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Closing or opening the orifice swaps the bottom walls; contacts with the old walls are
  // forgotten.
  void set_orifice_open(bool open);
  bool orifice_open() const;

  // Advances `steps` time steps. Throws SimulationError when the run's numerical health fails.
  void advance(std::int64_t steps);

  std::int64_t step_count() const;
  double time_s() const;
  double time_step_s() const;
  std::size_t bead_count() const;
  int threads() const;

  // Exit-line crossings since the last call, in time order (a bead counts once, the first time its
  // centre crosses z = 0 downward).
  std::vector<ExitCrossing> take_crossings();

  double kinetic_energy_erg() const;
  double max_bead_speed_cm_s() const;  // the fastest bead's translational speed
  double max_overlap_over_d() const;   // largest overlap seen in the last advance()
  std::int64_t neighbour_rebuilds() const;
  std::size_t neighbour_pairs() const;    // pairs in the current half list
  std::int64_t beads_removed() const;     // fell below the removal depth and left
  std::int64_t beads_reinjected() const;  // fell below the removal depth and were put back on top

  // Total force the beads exert on walls of one kind, and on the plates, in the last step (dyn).
  // Summed per thread and then over the threads: its last bits depend on their ranges.
  std::array<double, 3> wall_force_dyn(WallKind kind) const;
  std::array<double, 3> plate_force_dyn() const;

  std::vector<BeadState> beads() const;  // sorted by id
  // Centres (x, z) of the beads with |z| < half_height_cm, for exit-line frames; no sorting, O(N).
  std::vector<std::array<double, 2>> centres_near_exit(double half_height_cm) const;
  const ContactConstants& constants() const;
  const SimulationConfig& config() const;
  const std::vector<WallSegment>& walls() const;

  // The whole dynamic state between two advance() calls: the beads in their internal order, the
  // last step's forces, the contact history, the neighbour list, the counters and the random
  // stream. A Simulation made from the same config and restored from it continues bitwise the
  // same trajectory, whatever its thread count. restore_state throws CheckpointError for a state
  // that is truncated or was saved by a run with another configuration.
  void save_state(StateWriter& out) const;
  void restore_state(StateReader& in);

  // Bytes held by the engine's arrays (beads, neighbour lists, grid), for memory accounting.
  std::size_t memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace siloflow::dem

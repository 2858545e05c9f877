// Snapshots OVITO opens directly: one LAMMPS text dump per frame (id, type, radius, position,
// velocity, angular velocity; CGS), and the walls once, as a VTK surface (extruded between the
// plates) and as a CSV of segments.
#pragma once

#include <string>
#include <vector>

#include "core/dem/bead_state.h"
#include "core/dem/silo_geometry.h"

namespace siloflow::measure {

struct SnapshotFrame {
  std::int64_t step;
  double time_s;
  double bead_radius_cm;
  double gap_cm;
  double width_cm;
  const std::vector<dem::BeadState>* beads;
};

// Writes the frame to `path`; throws std::runtime_error when the file cannot be written.
void write_lammps_dump(const std::string& path, const SnapshotFrame& frame);

// walls.vtk (legacy VTK polydata, one quad per segment from y = 0 to y = gap) and walls.csv.
void write_walls(const std::string& directory, const std::vector<dem::WallSegment>& walls,
                 double gap_cm);

}  // namespace siloflow::measure

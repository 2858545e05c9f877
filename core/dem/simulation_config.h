// Everything the engine needs to know besides the beads themselves.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dem/material.h"
#include "core/dem/silo_geometry.h"

namespace siloflow::dem {

struct Numerics {
  double time_step_s = 0.0;            // 0 means t_c / 50
  double skin_over_d = 0.35;           // Verlet skin of the neighbour lists (docs/model.md)
  double max_overlap_over_d = 0.1;     // an overlap beyond this is a numerical failure
  double removal_depth_over_d = 20.0;  // beads below z = −depth·d leave the silo
  bool reinject = false;               // put removed beads back on top instead
};

struct SimulationConfig {
  BeadMaterial material;
  SiloGeometry silo;
  Numerics numerics;
  std::uint64_t seed = 1;  // drives reinjection positions; the fill has its own
};

// dt actually used: numerics.time_step_s, or t_c/50 when that is 0.
double resolved_time_step_s(const SimulationConfig& config);

// One violated rule: which field, what it may be, what it was.
struct ParameterError {
  std::string field;    // canonical field name, with its unit (e.g. "orifice_radius_cm")
  std::string allowed;  // e.g. "(0, 5) cm (0 < R < W/2)"
  double given;
  std::string message() const;
};

// A number as the errors write it: 6 significant digits (1e+300, 0.05).
std::string format_number(double v);

// Every rule of docs/model.md the engine relies on. Empty when the configuration is valid.
std::vector<ParameterError> validate(const SimulationConfig& config);

}  // namespace siloflow::dem

// The physical and protocol options shared by `run` (and later `submit` and `sweep`): registered
// on a CLI11 command as text, parsed with units, resolved into a DischargeSpec.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "core/protocol/discharge_spec.h"

namespace siloflow::cli {

struct RunOptions {
  // Text as given; empty means the default.
  std::string width, radius, beta, gap, wall_friction, friction, diameter, density, stiffness,
      restitution, stiffness_ratio, damping_ratio, fill_height, dt, skin, removal_depth,
      max_overlap, settle_energy, settle_speed, settle_time, max_time, clog_time, frame_interval,
      snapshot_every, snapshot_dir;
  int profile_bins = 20;
  std::int64_t beads = 120000;
  std::uint64_t seed = 1;
  bool reinject = false;
  int blocks = 64;
  int block_size = 80;
  int skip_blocks = 5;

  void add_to(CLI::App& command);

  // Throws UsageError naming the option, the allowed range and the value given.
  protocol::DischargeSpec resolve() const;
};

}  // namespace siloflow::cli

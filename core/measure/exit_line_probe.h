// What the cameras see at the exit line z = 0, over the measurement window (docs/model.md):
// - v_z(x), v_x(x): each bead's velocity at the instant its centre crosses the line (interpolated
//   within the step by the engine), binned in x over |x| <= R; the raw crossings are kept.
// - φ(x): the line |x| <= R in 2048 bins; each bin holds the fraction of it that the beads'
//   cross-sections cover (the disk of radius sqrt((d/2)² − z_c²) around each bead's x), averaged
//   over frames sampled during the window.
#pragma once

#include <array>
#include <vector>

#include "core/dem/bead_state.h"
#include "core/dem/state_codec.h"

namespace siloflow::measure {

struct ProfileSettings {
  int velocity_bins = 20;            // bins of v_z(x), v_x(x) across |x| <= R
  int occupancy_bins = 2048;         // bins of φ(x)
  double frame_interval_s = 1.0e-3;  // time between φ frames
};

struct ExitProfiles {
  // Velocity bins (centres), with φ averaged into the same bins.
  std::vector<double> x_over_r, x_cm, phi, vz_cm_s, vx_cm_s;
  std::vector<int> counts;
  // φ at full resolution.
  std::vector<double> occupancy_x_cm, occupancy_phi;
  int frames = 0;
  std::vector<dem::ExitCrossing> crossings;  // those inside the window
};

class ExitLineProbe {
 public:
  ExitLineProbe(ProfileSettings settings, double orifice_radius_cm, double bead_diameter_cm);

  void add_crossings(const std::vector<dem::ExitCrossing>& crossings);
  // One frame: centres (x, z) of the beads whose cross-section reaches the line (|z| < d/2).
  void add_frame(const std::vector<std::array<double, 2>>& centres_xz);
  // The fraction of each occupancy bin that one frame covers (exposed for tests).
  std::vector<double> covered_fraction(const std::vector<std::array<double, 2>>& centres_xz) const;

  ExitProfiles result() const;
  const ProfileSettings& settings() const { return settings_; }

  // The crossings and frames so far, for a checkpoint.
  void save(dem::StateWriter& out) const;
  void restore(dem::StateReader& in);

 private:
  ProfileSettings settings_;
  double radius_, bead_radius_;
  std::vector<dem::ExitCrossing> crossings_;
  std::vector<double> occupancy_sum_;
  int frames_ = 0;
};

}  // namespace siloflow::measure

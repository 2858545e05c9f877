#include "core/measure/exit_line_probe.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace siloflow::measure {

ExitLineProbe::ExitLineProbe(ProfileSettings settings, double orifice_radius_cm,
                             double bead_diameter_cm)
    : settings_(settings),
      radius_(orifice_radius_cm),
      bead_radius_(0.5 * bead_diameter_cm),
      occupancy_sum_(static_cast<std::size_t>(std::max(1, settings.occupancy_bins)), 0.0) {
  if (settings.velocity_bins < 1 || settings.occupancy_bins < 1 ||
      !(settings.frame_interval_s > 0.0)) {
    throw std::invalid_argument(
        "profiles need velocity_bins >= 1, occupancy_bins >= 1, frame_interval_s > 0");
  }
}

void ExitLineProbe::add_crossings(const std::vector<dem::ExitCrossing>& crossings) {
  crossings_.insert(crossings_.end(), crossings.begin(), crossings.end());
}

std::vector<double> ExitLineProbe::covered_fraction(
    const std::vector<std::array<double, 2>>& centres) const {
  // The union of the chords on [−R, R], then each bin's covered length over its width.
  std::vector<std::array<double, 2>> chords;
  for (const auto& c : centres) {
    const double h2 = bead_radius_ * bead_radius_ - c[1] * c[1];
    if (h2 <= 0.0) continue;
    const double h = std::sqrt(h2);
    const double lo = std::max(c[0] - h, -radius_), hi = std::min(c[0] + h, radius_);
    if (hi > lo) chords.push_back({lo, hi});
  }
  std::sort(chords.begin(), chords.end());
  std::vector<std::array<double, 2>> merged;
  for (const auto& ch : chords) {
    if (!merged.empty() && ch[0] <= merged.back()[1]) {
      merged.back()[1] = std::max(merged.back()[1], ch[1]);
    } else {
      merged.push_back(ch);
    }
  }
  const std::size_t bins = occupancy_sum_.size();
  const double width = 2.0 * radius_ / static_cast<double>(bins);
  std::vector<double> fraction(bins, 0.0);
  for (const auto& m : merged) {
    const auto first = static_cast<std::size_t>(
        std::clamp((m[0] + radius_) / width, 0.0, static_cast<double>(bins - 1)));
    for (std::size_t k = first; k < bins; ++k) {
      const double b0 = -radius_ + static_cast<double>(k) * width, b1 = b0 + width;
      if (b0 >= m[1]) break;
      fraction[k] += (std::min(b1, m[1]) - std::max(b0, m[0])) / width;
    }
  }
  return fraction;
}

void ExitLineProbe::add_frame(const std::vector<std::array<double, 2>>& centres) {
  const auto f = covered_fraction(centres);
  for (std::size_t k = 0; k < f.size(); ++k) occupancy_sum_[k] += f[k];
  ++frames_;
}

void ExitLineProbe::save(dem::StateWriter& out) const {
  out.put_vector(crossings_);
  out.put_vector(occupancy_sum_);
  out.put(frames_);
}

void ExitLineProbe::restore(dem::StateReader& in) {
  crossings_ = in.get_vector<dem::ExitCrossing>();
  auto occupancy = in.get_vector<double>();
  if (occupancy.size() != occupancy_sum_.size()) {
    dem::StateReader::fail("the exit-line probe had another number of bins");
  }
  occupancy_sum_ = std::move(occupancy);
  frames_ = in.get<int>();
}

ExitProfiles ExitLineProbe::result() const {
  ExitProfiles p;
  const auto nb = static_cast<std::size_t>(settings_.velocity_bins);
  const double width = 2.0 * radius_ / static_cast<double>(nb);
  std::vector<double> sum_vz(nb, 0.0), sum_vx(nb, 0.0), sum_phi(nb, 0.0);
  std::vector<int> counts(nb, 0), phi_bins(nb, 0);
  for (const auto& c : crossings_) {
    if (std::fabs(c.x_cm) > radius_) continue;
    const auto k = std::min(nb - 1, static_cast<std::size_t>((c.x_cm + radius_) / width));
    sum_vz[k] += c.vz_cm_s;
    sum_vx[k] += c.vx_cm_s;
    ++counts[k];
  }
  const std::size_t no = occupancy_sum_.size();
  const double owidth = 2.0 * radius_ / static_cast<double>(no);
  for (std::size_t k = 0; k < no; ++k) {
    const double x = -radius_ + (static_cast<double>(k) + 0.5) * owidth;
    const double phi = frames_ > 0 ? occupancy_sum_[k] / frames_ : 0.0;
    p.occupancy_x_cm.push_back(x);
    p.occupancy_phi.push_back(phi);
    const auto kb = std::min(nb - 1, static_cast<std::size_t>((x + radius_) / width));
    sum_phi[kb] += phi;
    ++phi_bins[kb];
  }
  for (std::size_t k = 0; k < nb; ++k) {
    const double x = -radius_ + (static_cast<double>(k) + 0.5) * width;
    p.x_cm.push_back(x);
    p.x_over_r.push_back(x / radius_);
    p.counts.push_back(counts[k]);
    p.vz_cm_s.push_back(counts[k] ? sum_vz[k] / counts[k] : 0.0);
    p.vx_cm_s.push_back(counts[k] ? sum_vx[k] / counts[k] : 0.0);
    p.phi.push_back(phi_bins[k] ? sum_phi[k] / phi_bins[k] : 0.0);
  }
  p.frames = frames_;
  p.crossings = crossings_;
  return p;
}

}  // namespace siloflow::measure

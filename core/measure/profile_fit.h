// The per-run profile fits of docs/model.md: φ(x) = φ_c (1 − (x/R)²)^b and v_z(x) = v_c (1 −
// (x/R)²)^a.
#pragma once

#include <vector>

#include "core/measure/least_squares.h"

namespace siloflow::measure {

struct ProfileFit {
  FitValue centre;    // φ_c, or v_c (cm/s, the downward speed)
  FitValue exponent;  // b, or a
  double residual_rms;
  int points;
};

// y(x) = centre · (1 − (x/R)²)^exponent over |x| < R; points at or beyond the edges are left out.
// Throws FitError when fewer than three usable points remain or all of them are zero.
ProfileFit fit_power_profile(const char* what, const std::vector<double>& x_cm,
                             const std::vector<double>& y, double orifice_radius_cm);

// J_c = φ_c v_c, its error propagated from the two (independent) fits.
FitValue centre_flux(const ProfileFit& solid_fraction, const ProfileFit& velocity);

}  // namespace siloflow::measure

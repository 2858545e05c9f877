#include "core/dem/material.h"

#include <cmath>
#include <numbers>

namespace siloflow::dem {
namespace {

double bead_mass_g(const BeadMaterial& m) {
  return m.density_g_cm3 * std::numbers::pi * m.diameter_cm * m.diameter_cm * m.diameter_cm / 6.0;
}

// γ_n from e_n for two beads (m_eff = m/2): γ_n = sqrt(2 m k_n / (1 + (π / ln e_n)²)).
// e_n = 1 means no dashpot.
double normal_damping_g_s(const BeadMaterial& m) {
  if (m.restitution >= 1.0) return 0.0;
  const double q = std::numbers::pi / std::log(m.restitution);
  return std::sqrt(2.0 * bead_mass_g(m) * m.normal_stiffness_g_s2 / (1.0 + q * q));
}

double damped_half_period_s(double k, double gamma, double m_eff) {
  const double b = gamma / (2.0 * m_eff);
  return std::numbers::pi / std::sqrt(k / m_eff - b * b);
}

}  // namespace

ContactConstants derive_contact_constants(const BeadMaterial& m) {
  ContactConstants c{};
  c.diameter_cm = m.diameter_cm;
  c.radius_cm = 0.5 * m.diameter_cm;
  c.mass_g = bead_mass_g(m);
  c.inertia_g_cm2 = c.mass_g * m.diameter_cm * m.diameter_cm / 10.0;
  c.kn_g_s2 = m.normal_stiffness_g_s2;
  c.kt_g_s2 = m.normal_stiffness_g_s2 * m.tangential_stiffness_ratio;
  c.gamma_n_g_s = normal_damping_g_s(m);
  c.gamma_t_g_s = c.gamma_n_g_s / m.damping_ratio;
  c.friction = m.friction;
  c.plate_friction = m.plate_friction;
  c.collision_time_s = collision_time_s(m);
  return c;
}

double collision_time_s(const BeadMaterial& m) {
  return damped_half_period_s(m.normal_stiffness_g_s2, normal_damping_g_s(m), 0.5 * bead_mass_g(m));
}

double wall_restitution(const BeadMaterial& m) {
  const double mass = bead_mass_g(m);
  const double gamma = normal_damping_g_s(m);
  const double t = damped_half_period_s(m.normal_stiffness_g_s2, gamma, mass);
  return std::exp(-gamma / (2.0 * mass) * t);
}

}  // namespace siloflow::dem

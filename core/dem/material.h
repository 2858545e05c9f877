// The beads and the contact law's constants (docs/model.md, "Particles" and "Contact law"). CGS
// units.
#pragma once

namespace siloflow::dem {

inline constexpr double kGravity_cm_s2 = 981.0;

// What a user sets. Defaults are the paper's steel beads between glass plates.
struct BeadMaterial {
  double diameter_cm = 0.1;
  double density_g_cm3 = 7.52;
  double normal_stiffness_g_s2 = 1.94e6;          // k_n
  double restitution = 0.9;                       // e_n of a bead–bead collision
  double friction = 0.25;                         // μ: bead–bead, floor, hopper and side walls
  double tangential_stiffness_ratio = 2.0 / 7.0;  // k_s / k_n
  double damping_ratio = 3.0;                     // γ_n / γ_s
  double plate_friction = 0.23;                   // μ_w: front and back plates
};

// What the kernels use, derived once. The dashpots are absolute (g/s) and the same for every
// contact, so a bead–wall collision (effective mass m instead of m/2) is a little more elastic (≈
// 0.928).
struct ContactConstants {
  double diameter_cm;
  double radius_cm;
  double mass_g;
  double inertia_g_cm2;     // I = m d² / 10
  double kn_g_s2;           // k_n
  double kt_g_s2;           // k_s
  double gamma_n_g_s;       // normal dashpot
  double gamma_t_g_s;       // tangential dashpot
  double friction;          // μ
  double plate_friction;    // μ_w
  double collision_time_s;  // t_c of a bead–bead collision
};

ContactConstants derive_contact_constants(const BeadMaterial& material);

// t_c = π / sqrt(k_n/m_eff − (γ_n/2m_eff)²), m_eff = m/2 (bead–bead).
double collision_time_s(const BeadMaterial& material);

// The restitution of a bead hitting a rigid wall with the same absolute dashpot (m_eff = m).
double wall_restitution(const BeadMaterial& material);

}  // namespace siloflow::dem

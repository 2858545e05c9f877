// The contact law of model.md, one function for bead–bead and bead–wall contacts alike:
// linear spring–dashpot normal force (never attractive) and a Cundall–Strack tangential spring
// with history and a Coulomb limit that includes both dashpots, as LAMMPS gran/hooke/history does.
#pragma once

#include <algorithm>
#include <cmath>

#include "worker/dem/material.h"
#include "worker/dem/vec3.h"

namespace siloflow::dem {

struct ContactForce {
  Vec3 force;       // on bead i (normal + tangential)
  Vec3 tangential;  // its tangential part, for the torque
};

// n: unit normal pointing towards bead i; overlap > 0; v: velocity of i's contact point relative to
// the other body; xi: the tangential spring of this contact, updated in place; mu: Coulomb
// friction.
//
// Written without branches (selects instead): whether a contact slides is close to random, and a
// mispredicted branch costs more than the arithmetic it would skip.
inline ContactForce contact_force(const ContactConstants& c, Vec3 n, double overlap, Vec3 v,
                                  Vec3& xi, double mu, double dt) {
  const double vn = dot(v, n);
  const Vec3 vt = v - vn * n;
  const double fn = std::max(c.kn_g_s2 * overlap - c.gamma_n_g_s * vn, 0.0);

  // Accumulate the tangential displacement and keep it in the current tangent plane.
  Vec3 s = xi + dt * vt;
  s = s - dot(s, n) * n;
  const Vec3 ft = -c.kt_g_s2 * s - c.gamma_t_g_s * vt;
  const double ft2 = dot(ft, ft);
  const double limit = mu * fn;
  // Sliding: scale the force to the Coulomb limit and the spring to match it.
  const bool sliding = ft2 > limit * limit;
  const double scale = sliding ? limit / std::sqrt(ft2) : 1.0;
  const double g = c.gamma_t_g_s / c.kt_g_s2;
  const Vec3 slid = scale * (s + g * vt) - g * vt;
  xi = {sliding ? slid.x : s.x, sliding ? slid.y : s.y, sliding ? slid.z : s.z};
  const Vec3 f_t = scale * ft;
  return {fn * n + f_t, f_t};
}

}  // namespace siloflow::dem

// The contact law of docs/model.md, one function for bead–bead and bead–wall contacts alike:
// linear spring–dashpot normal force (never attractive) and a Cundall–Strack tangential spring
// with history and a Coulomb limit that includes both dashpots, as LAMMPS gran/hooke/history does.
// T is double (one contact) or simd::Lanes (several at once, lane by lane the same arithmetic).
#pragma once

#include "core/dem/material.h"
#include "core/dem/simd.h"
#include "core/dem/vec3.h"

namespace siloflow::dem {

template <typename T>
struct ContactForceT {
  Vec3T<T> force;       // on bead i (normal + tangential)
  Vec3T<T> tangential;  // its tangential part, for the torque
};
using ContactForce = ContactForceT<double>;

// n: unit normal pointing towards bead i (Vec3T<T>, or AlongY<T> for a plate); overlap > 0; v:
// velocity of i's contact point relative to the other body; xi: the tangential spring of this
// contact, updated in place; mu: Coulomb friction.
//
// Written without branches (selects instead): whether a contact slides is close to random, and a
// mispredicted branch costs more than the arithmetic it would skip; lanes need selects anyway.
template <typename T, typename Normal>
[[gnu::always_inline]] inline ContactForceT<T> contact_force(const ContactConstants& c, Normal n,
                                                             T overlap, Vec3T<T> v, Vec3T<T>& xi,
                                                             double mu, double dt) {
  const T zero{}, one = zero + 1.0;
  const T vn = dot(v, n);
  const Vec3T<T> vt = v - vn * n;
  const T fn = max_of(c.kn_g_s2 * overlap - c.gamma_n_g_s * vn, zero);

  // Accumulate the tangential displacement and keep it in the current tangent plane.
  Vec3T<T> s = xi + dt * vt;
  s = s - dot(s, n) * n;
  const Vec3T<T> damping = c.gamma_t_g_s * vt;
  const Vec3T<T> ft = -c.kt_g_s2 * s - damping;
  const T ft2 = dot(ft, ft);
  const T limit = mu * fn;
  // Sliding: scale the force to the Coulomb limit and set the spring to what gives that force,
  // −k_s ξ − γ_s v_t = F_t.
  const auto sliding = ft2 > limit * limit;
  const T scale = select(sliding, limit / sqrt_of(ft2), one);
  const Vec3T<T> f_t = scale * ft;
  const Vec3T<T> slid = (-1.0 / c.kt_g_s2) * (f_t + damping);
  xi = {select(sliding, slid.x, s.x), select(sliding, slid.y, s.y), select(sliding, slid.z, s.z)};
  return {fn * n + f_t, f_t};
}

}  // namespace siloflow::dem

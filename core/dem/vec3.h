// A 3-vector for the contact kernels, of doubles or of SIMD lanes of doubles (simd.h): the same
// arithmetic, written once, serves one contact at a time and several in parallel, and gives each
// contact bitwise the same result either way.
#pragma once

#include <cmath>

namespace siloflow::dem {

template <typename T>
struct Vec3T {
  T x{}, y{}, z{};
};
using Vec3 = Vec3T<double>;

template <typename T>
[[gnu::always_inline]] inline Vec3T<T> operator+(Vec3T<T> a, Vec3T<T> b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename T>
[[gnu::always_inline]] inline Vec3T<T> operator-(Vec3T<T> a, Vec3T<T> b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename T>
[[gnu::always_inline]] inline Vec3T<T> operator-(Vec3T<T> a) {
  return {-a.x, -a.y, -a.z};
}
template <typename S, typename T>
[[gnu::always_inline]] inline Vec3T<T> operator*(S s, Vec3T<T> a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <typename T>
[[gnu::always_inline]] inline T dot(Vec3T<T> a, Vec3T<T> b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
[[gnu::always_inline]] inline Vec3T<T> cross(Vec3T<T> a, Vec3T<T> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// The vector (0, y, 0): a plate's normal and its multiples. A contact law written for any normal
// then skips the products with its zero components, which change no result but the sign of a
// zero (x − 0 = x, 0 + x = x).
template <typename T>
struct AlongY {
  T y{};
};
template <typename T>
[[gnu::always_inline]] inline T dot(Vec3T<T> a, AlongY<T> b) {
  return a.y * b.y;
}
template <typename S, typename T>
[[gnu::always_inline]] inline AlongY<T> operator*(S s, AlongY<T> a) {
  return {s * a.y};
}
template <typename T>
[[gnu::always_inline]] inline Vec3T<T> operator-(Vec3T<T> a, AlongY<T> b) {
  return {a.x, a.y - b.y, a.z};
}
template <typename T>
[[gnu::always_inline]] inline Vec3T<T> operator+(AlongY<T> a, Vec3T<T> b) {
  return {b.x, a.y + b.y, b.z};
}
template <typename T>
[[gnu::always_inline]] inline Vec3T<T> cross(Vec3T<T> a, AlongY<T> b) {
  return {-(a.z * b.y), T{}, a.x * b.y};
}

inline double norm(Vec3 a) {
  return std::sqrt(dot(a, a));
}

// The scalar forms of the lane-wise operations in simd.h.
inline double select(bool condition, double a, double b) {
  return condition ? a : b;
}
inline double max_of(double a, double b) {
  return a < b ? b : a;
}
inline double sqrt_of(double a) {
  return std::sqrt(a);
}

}  // namespace siloflow::dem

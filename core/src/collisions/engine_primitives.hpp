// engine_primitives.hpp - the arithmetic every pair loop of the collision engine shares
// (docs/engine.md). Private to the engine.
//
// Owns the few things on which the engine's results depend bit for bit: the gap bound that
// decides which pairs are worth a square root, the branch-free minimum image, and the two-wide
// vector type whose operations run in the same order as the scalar code. They live in one place
// so that the list build, the sweep and every prediction test a pair the same way: a pair one of
// them kept and another rejected would be a missed collision.
#pragma once

#include <cstdint>
#include <limits>

#if defined(__AVX2__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace hsdpm::detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Relative overlap tolerated by the invariant checker: 1e-9 of the sum of radii (docs/engine.md,
// "Guards and the invariant checker").
constexpr double kOverlapTolerance = 1e-9;

constexpr int32_t kNoPartner = std::numeric_limits<int32_t>::min();

// The gap test of the sweep and of every prediction. Along straight lines the distance |r + v s|
// is convex in s, so it never falls faster than its initial rate r.v / |r|; a pair at distance
// |r| >= sigma can therefore reach sigma within the horizon h only if
//   r^2 - sigma^2 <= -(r.v) h (|r| + sigma) / |r| <= -2 (r.v) h.
// The factor is slightly above 2 so that round-off never rejects a pair the root would keep
// (the root itself decides; this only skips pairs that cannot meet). Overlapping approaching
// pairs (r^2 < sigma^2) always pass. The test gap <= -kGapBound h (r.v) alone also rejects every
// receding pair that does not overlap, so the hot loops need one well-predicted branch per pair
// instead of an unpredictable sign test.
constexpr double kGapBound = 2.0 * (1.0 + 1e-9);

// The minimum image in the hot loops, without branches: box length and half of it per direction
// (0 and +inf in a wall-bounded direction, where nothing changes). Positions are wrapped into the
// box at the end of every step and move less than the neighbour range within one, so a separation
// is never off by more than one box length.
struct Image {
  double box[2] = {0.0, 0.0};
  double half[2] = {kInf, kInf};
  inline void wrap(double* dr) const {
    for (int k = 0; k < 2; ++k) dr[k] += (dr[k] < -half[k] ? box[k] : 0.0) - (dr[k] > half[k] ? box[k] : 0.0);
  }
};

// Two doubles (x and y) in one SSE2 register where there is one (every x86-64), so that the pair
// loops do both components in one instruction; the same operations in the same order as the
// scalar code, hence the same results bit for bit.
#if defined(__SSE2__)
struct V2 {
  __m128d v;
  static V2 load(const double* p) { return {_mm_loadu_pd(p)}; }
  static V2 make(double x, double y) { return {_mm_set_pd(y, x)}; }
  static V2 splat(double a) { return {_mm_set1_pd(a)}; }
  friend V2 operator+(V2 a, V2 b) { return {_mm_add_pd(a.v, b.v)}; }
  friend V2 operator-(V2 a, V2 b) { return {_mm_sub_pd(a.v, b.v)}; }
  friend V2 operator*(V2 a, V2 b) { return {_mm_mul_pd(a.v, b.v)}; }
  // x + y
  double sum() const { return _mm_cvtsd_f64(_mm_add_sd(v, _mm_unpackhi_pd(v, v))); }
  // Image::wrap on both components.
  V2 wrapped(V2 half, V2 neg_half, V2 box) const {
    const __m128d up = _mm_and_pd(_mm_cmplt_pd(v, neg_half.v), box.v);
    const __m128d down = _mm_and_pd(_mm_cmpgt_pd(v, half.v), box.v);
    return {_mm_add_pd(v, _mm_sub_pd(up, down))};
  }
};
#else
struct V2 {
  double x, y;
  static V2 load(const double* p) { return {p[0], p[1]}; }
  static V2 make(double x, double y) { return {x, y}; }
  static V2 splat(double a) { return {a, a}; }
  friend V2 operator+(V2 a, V2 b) { return {a.x + b.x, a.y + b.y}; }
  friend V2 operator-(V2 a, V2 b) { return {a.x - b.x, a.y - b.y}; }
  friend V2 operator*(V2 a, V2 b) { return {a.x * b.x, a.y * b.y}; }
  double sum() const { return x + y; }
  V2 wrapped(V2 half, V2 neg_half, V2 box) const {
    return {x + ((x < neg_half.x ? box.x : 0.0) - (x > half.x ? box.x : 0.0)),
            y + ((y < neg_half.y ? box.y : 0.0) - (y > half.y ? box.y : 0.0))};
  }
};
#endif

}  // namespace hsdpm::detail

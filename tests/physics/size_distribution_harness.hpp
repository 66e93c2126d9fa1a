// tests/physics/size_distribution_harness.hpp - test helpers for size distributions called through
// their C ABI (sample, moments, support, pdf/cdf), and the statistics the tests compare with:
// the standard error of a sample moment, the Kolmogorov-Smirnov distance and Simpson quadrature.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "hsdpm/abi/hsdpm_size_distribution.h"
#include "model_handle.hpp"

namespace hsdpm::test {

inline const hsdpm_size_distribution_ops& psd_ops(const ModelHandle& h) {
  return h.ops<hsdpm_size_distribution_ops>();
}

inline std::vector<double> sample(const ModelHandle& h, uint64_t seed, uint64_t stream,
                                  uint64_t first, size_t n) {
  std::vector<double> d(n, -1.0);
  char buf[256] = {};
  hsdpm_error err = {buf, sizeof buf, 0};
  EXPECT_EQ(psd_ops(h).sample(h.get(), seed, stream, first, n, d.data(), &err), HSDPM_OK) << buf;
  return d;
}

inline std::vector<double> moments(const ModelHandle& h, uint32_t k_max) {
  std::vector<double> m(k_max + 1, -1.0);
  char buf[256] = {};
  hsdpm_error err = {buf, sizeof buf, 0};
  EXPECT_EQ(psd_ops(h).moments(h.get(), k_max, m.data(), &err), HSDPM_OK) << buf;
  return m;
}

inline std::pair<double, double> support(const ModelHandle& h) {
  double lo = -1.0, hi = -1.0;
  char buf[256] = {};
  hsdpm_error err = {buf, sizeof buf, 0};
  EXPECT_EQ(psd_ops(h).support(h.get(), &lo, &hi, &err), HSDPM_OK) << buf;
  return {lo, hi};
}

inline std::vector<double> density(const ModelHandle& h, bool cumulative,
                                   const std::vector<double>& d) {
  std::vector<double> out(d.size(), -1.0);
  char buf[256] = {};
  hsdpm_error err = {buf, sizeof buf, 0};
  const auto fn = cumulative ? psd_ops(h).cdf : psd_ops(h).pdf;
  EXPECT_NE(fn, nullptr);
  if (fn != nullptr) {
    EXPECT_EQ(fn(h.get(), d.size(), d.data(), out.data(), &err), HSDPM_OK) << buf;
  }
  return out;
}

inline double pdf_at(const ModelHandle& h, double d) { return density(h, false, {d})[0]; }
inline double cdf_at(const ModelHandle& h, double d) { return density(h, true, {d})[0]; }

// Mean of d^k over a sample.
inline double sample_moment(const std::vector<double>& d, int k) {
  double sum = 0.0;
  for (double x : d) sum += std::pow(x, k);
  return sum / static_cast<double>(d.size());
}

// Standard error of the sample mean of d^k for n draws, from the exact moments m (m.size() > 2k):
// sqrt((E[d^2k] - E[d^k]^2) / n).
inline double standard_error(const std::vector<double>& m, int k, size_t n) {
  return std::sqrt(std::max(m[2 * k] - m[k] * m[k], 0.0) / static_cast<double>(n));
}

// Kolmogorov-Smirnov distance sup |F_n(x) - F(x)| between a sample and a reference cdf.
inline double ks_distance(std::vector<double> d, const std::function<double(double)>& cdf) {
  std::sort(d.begin(), d.end());
  const double n = static_cast<double>(d.size());
  double dist = 0.0;
  for (size_t i = 0; i < d.size(); ++i) {
    const double f = cdf(d[i]);
    dist = std::max({dist, (i + 1.0) / n - f, f - i / n});
  }
  return dist;
}

// Asymptotic critical value of the one-sample KS distance at significance alpha:
// sqrt(-ln(alpha / 2) / 2) / sqrt(n) (Kolmogorov's limit; within 1 % of the exact value for n >= 1e3).
inline double ks_critical(double alpha, size_t n) {
  return std::sqrt(-0.5 * std::log(0.5 * alpha)) / std::sqrt(static_cast<double>(n));
}

// Composite Simpson rule of f over [a, b] with n (even) intervals.
inline double simpson(const std::function<double(double)>& f, double a, double b, size_t n) {
  const double h = (b - a) / static_cast<double>(n);
  double sum = f(a) + f(b);
  for (size_t i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f(a + h * static_cast<double>(i));
  return sum * h / 3.0;
}

}  // namespace hsdpm::test

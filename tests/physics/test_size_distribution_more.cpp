// Checks the size distributions normal, rosin_rammler, table and mixture (issue 5, item 5) through
// their C ABI descriptors, against formulas written here independently of the plugins:
// - closed-form moments (truncated normal mean and variance, Weibull Gamma(1 + k/n)) and, for the
//   truncated cases, moments by quadrature of the analytic density;
// - sample moments within kSe standard errors of the mean for the sample size (SE from the exact
//   moments: sqrt((E[d^2k] - E[d^k]^2) / N));
// - a Kolmogorov-Smirnov test of the samples against the analytic cdf at significance kAlpha;
// - the window respected (and approached), the pdf integrating to 1 (Simpson, 1e-6), the cdf equal
//   to the integral of the pdf;
// - the same seed giving the same diameters whatever the batching;
// - table: the mass-to-number conversion on a case computed by hand; mixture: the number fractions
//   of a binary bed by number and by mass;
// - bad parameters refused with the JSON pointer of the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "model_handle.hpp"
#include "size_distribution/basic/mixture.hpp"
#include "size_distribution/basic/normal.hpp"
#include "size_distribution/basic/rosin_rammler.hpp"
#include "size_distribution/basic/table.hpp"
#include "size_distribution_harness.hpp"

namespace {

using hsdpm::size_distribution_basic::Mixture;
using hsdpm::size_distribution_basic::Normal;
using hsdpm::size_distribution_basic::RosinRammler;
using hsdpm::size_distribution_basic::Table;
using hsdpm::test::cdf_at;
using hsdpm::test::density;
using hsdpm::test::ks_critical;
using hsdpm::test::ks_distance;
using hsdpm::test::ModelHandle;
using hsdpm::test::moments;
using hsdpm::test::pdf_at;
using hsdpm::test::sample;
using hsdpm::test::sample_moment;
using hsdpm::test::simpson;
using hsdpm::test::standard_error;
using hsdpm::test::support;

constexpr size_t kN = 100000;  // samples per statistical check
// Sample moments must lie within 5 standard errors of the exact value: a correct sampler fails
// this with probability 5.7e-7 per check. For the widths used (std/mean 0.05-1.5) one SE of the
// mean at N = 1e5 is 0.02-0.5 % of the mean, so a bias of a few tenths of a percent is caught.
constexpr double kSe = 5.0;
// KS significance: the critical distance at alpha = 1e-3 is 1.95 / sqrt(N) = 0.0062 for N = 1e5.
constexpr double kAlpha = 1e-3;
constexpr double kPi = 3.14159265358979323846;
const double kInf = std::numeric_limits<double>::infinity();
// Box-Muller on the SDK's uniforms (u1 >= 2^-54) cannot return |z| > sqrt(2 * 54 ln 2) = 8.652;
// distributions built on it describe the distribution as sampled, cut there.
const double kZGen = std::sqrt(2.0 * 54.0 * std::log(2.0));

double phi(double z) { return std::isinf(z) ? 0.0 : std::exp(-0.5 * z * z) / std::sqrt(2.0 * kPi); }
double big_phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

ModelHandle make(const hsdpm_model* model, const std::string& params) {
  return ModelHandle(model, params);
}

// The sample statistics every continuous case must pass: all draws inside [lo, hi], mean, E[d^2]
// and E[d^3] within kSe SE of the exact moments m (m.size() >= 7), and KS against `cdf`.
void check_sample(const ModelHandle& h, const std::vector<double>& m, double lo, double hi,
                  const std::function<double(double)>& cdf, uint64_t seed) {
  const std::vector<double> d = sample(h, seed, 0, 0, kN);
  for (double x : d) {
    ASSERT_GE(x, lo);
    ASSERT_LE(x, hi);
    ASSERT_GT(x, 0.0);
  }
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NEAR(sample_moment(d, k), m[k], kSe * standard_error(m, k, kN)) << "k " << k;
  }
  EXPECT_LT(ks_distance(d, cdf), ks_critical(kAlpha, kN));
}

// Simpson over [lo, hi] split at the breakpoints (where the density may jump), n intervals each.
double piecewise_simpson(const std::function<double(double)>& f, double lo, double hi,
                         std::vector<double> breaks, size_t n) {
  breaks.insert(breaks.begin(), lo);
  breaks.push_back(hi);
  double sum = 0.0;
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double a = std::max(lo, breaks[i]), b = std::min(hi, breaks[i + 1]);
    if (b > a) sum += simpson(f, a, b, n);
  }
  return sum;
}

// pdf integrates to 1 over the support (Simpson; 1e-6), the cdf at a few points equals the integral
// of the pdf up to there, the cdf is 0 and 1 at the ends, and the raw moments k <= 6 equal the
// integral of d^k pdf (1e-6 relative). Simpson's error on these smooth pieces, (h^4 / 180) max |f^(4)|
// (b - a), is below 1e-10 for the interval counts used.
void check_density(const ModelHandle& h, size_t intervals, const std::vector<double>& breaks = {}) {
  const auto [lo, hi] = support(h);
  const auto f = [&h](double d) { return pdf_at(h, d); };
  EXPECT_NEAR(piecewise_simpson(f, lo, hi, breaks, intervals), 1.0, 1e-6);
  for (double t : {0.1, 0.37, 0.5, 0.81}) {
    const double x = lo + t * (hi - lo);
    EXPECT_NEAR(piecewise_simpson(f, lo, x, breaks, intervals), cdf_at(h, x), 1e-6) << "x " << x;
  }
  EXPECT_NEAR(cdf_at(h, lo), 0.0, 1e-14);
  EXPECT_NEAR(cdf_at(h, hi), 1.0, 1e-14);
  const std::vector<double> m = moments(h, 6);
  for (int k = 0; k <= 6; ++k) {
    const double q = piecewise_simpson([&](double d) { return std::pow(d, k) * f(d); }, lo, hi,
                                       breaks, intervals);
    EXPECT_NEAR(q, m[k], 1e-6 * m[k]) << "k " << k;
  }
  EXPECT_EQ(pdf_at(h, hi * (1.0 + 1e-9)), 0.0);
  if (lo > 0.0) {
    EXPECT_EQ(pdf_at(h, lo * (1.0 - 1e-9)), 0.0);
  }
}

// ---- normal ---------------------------------------------------------------------------------

struct NormalCase {
  double mu, s, lo, hi;  // hi = inf: no upper cut-off
  std::string params;
};

std::vector<NormalCase> normal_cases() {
  return {
      {4e-3, 0.5e-3, 3e-3, 5e-3, R"({"mean": 0.004, "std": 0.0005, "d_min": 0.003, "d_max": 0.005})"},
      {4e-3, 0.5e-3, 0.0, kInf, R"({"mean": 0.004, "std": 0.0005})"},
      // mean = std: the default cut at d = 0 removes Phi(-1) = 16 % of the untruncated normal.
      {1e-3, 1e-3, 0.0, kInf, R"({"mean": 0.001, "std": 0.001, "d_min": 0})"},
      {0.85e-3, 0.05e-3, 0.8e-3, 1.0e-3, R"({"mean": 0.00085, "std": 0.00005, "d_min": 0.0008, "d_max": 0.001})"},
  };
}

double normal_cdf_ref(const NormalCase& c, double d) {
  const double a = (c.lo - c.mu) / c.s, b = (c.hi - c.mu) / c.s;
  if (d <= c.lo) return 0.0;
  if (d >= c.hi) return 1.0;
  return (big_phi((d - c.mu) / c.s) - big_phi(a)) / (big_phi(b) - big_phi(a));
}

TEST(NormalSizeDistribution, MomentsAreTheTruncatedNormalOnes) {
  for (const NormalCase& c : normal_cases()) {
    SCOPED_TRACE(c.params);
    const ModelHandle h = make(hsdpm::sdk::model_descriptor<Normal>(), c.params);
    ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
    // Textbook truncated-normal mean and variance (Johnson, Kotz and Balakrishnan 13.134-135):
    //   E = mu + s (phi(a) - phi(b)) / P,  Var = s^2 [1 + (a phi(a) - b phi(b)) / P - ((phi(a) -
    //   phi(b)) / P)^2]. The plugin also cuts at the generator's |z| <= 8.652 (5e-18 of the mass):
    //   1e-12 relative.
    const double a = (c.lo - c.mu) / c.s, b = (c.hi - c.mu) / c.s;
    const double p = big_phi(b) - big_phi(a);
    const double r = (phi(a) - phi(b)) / p;
    const double b_phi_b = std::isinf(b) ? 0.0 : b * phi(b);
    const double mean = c.mu + c.s * r;
    const double var = c.s * c.s * (1.0 + (a * phi(a) - b_phi_b) / p - r * r);
    const std::vector<double> m = moments(h, 6);
    EXPECT_DOUBLE_EQ(m[0], 1.0);
    EXPECT_NEAR(m[1], mean, 1e-12 * mean);
    EXPECT_NEAR(m[2] - m[1] * m[1], var, 1e-9 * var);  // the difference loses ~ mean^2 / var digits
    // Higher moments against quadrature of the analytic density written here (Simpson on 2e4
    // intervals: error ~ 1e-14 relative for these smooth densities; 1e-9 allows the sum's round-off).
    const double lo = std::max(c.lo, c.mu - kZGen * c.s), hi = std::min(c.hi, c.mu + kZGen * c.s);
    for (int k = 0; k <= 6; ++k) {
      const double q = hsdpm::test::simpson(
          [&](double d) { return std::pow(d, k) * phi((d - c.mu) / c.s) / (c.s * p); }, lo, hi, 20000);
      EXPECT_NEAR(m[k], q, 1e-9 * q) << "k " << k;
    }
    const auto [s_lo, s_hi] = support(h);
    EXPECT_NEAR(s_lo, lo, 1e-12 * c.mu);
    EXPECT_NEAR(s_hi, hi, 1e-12 * c.mu);
  }
}

TEST(NormalSizeDistribution, SamplesFollowTheDistributionInsideTheWindow) {
  uint64_t seed = 11;
  for (const NormalCase& c : normal_cases()) {
    SCOPED_TRACE(c.params);
    const ModelHandle h = make(hsdpm::sdk::model_descriptor<Normal>(), c.params);
    ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
    const auto [lo, hi] = support(h);
    check_sample(h, moments(h, 6), lo, hi, [&c](double d) { return normal_cdf_ref(c, d); }, ++seed);
    // The plugin's cdf is the same function (1e-13: erfc differences).
    for (double t : {0.05, 0.3, 0.5, 0.9}) {
      const double x = lo + t * (hi - lo);
      EXPECT_NEAR(cdf_at(h, x), normal_cdf_ref(c, x), 1e-13);
    }
  }
  // A finite window is reached at both ends: the density at 3 and 5 mm is e^-2 = 0.14 of the peak,
  // so 1e5 draws come within 1e-3 of the width of each edge (expected gap 4e-5 of the width; a gap
  // of 1e-3 has probability e^-22).
  const ModelHandle h = make(hsdpm::sdk::model_descriptor<Normal>(), normal_cases()[0].params);
  const std::vector<double> d = sample(h, 3, 1, 0, kN);
  const auto [d_lo, d_hi] = std::minmax_element(d.begin(), d.end());
  EXPECT_LT(*d_lo - 3e-3, 1e-3 * 2e-3);
  EXPECT_LT(5e-3 - *d_hi, 1e-3 * 2e-3);
}

TEST(NormalSizeDistribution, KsTestRejectsAShiftedReference) {
  // The KS check has power: against a reference shifted by 0.05 std (a 0.6 % error of the mean
  // diameter) the distance is ~ 0.02, three times the critical value at alpha = 1e-3.
  const NormalCase c = normal_cases()[1];
  const ModelHandle h = make(hsdpm::sdk::model_descriptor<Normal>(), c.params);
  const std::vector<double> d = sample(h, 77, 0, 0, kN);
  NormalCase shifted = c;
  shifted.mu += 0.05 * c.s;
  EXPECT_GT(ks_distance(d, [&](double x) { return normal_cdf_ref(shifted, x); }),
            2.0 * ks_critical(kAlpha, kN));
}

TEST(NormalSizeDistribution, PdfIntegratesToOneAndMatchesCdfAndMoments) {
  for (const NormalCase& c : normal_cases()) {
    SCOPED_TRACE(c.params);
    const ModelHandle h = make(hsdpm::sdk::model_descriptor<Normal>(), c.params);
    ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
    check_density(h, 20000);
  }
}

// ---- rosin_rammler --------------------------------------------------------------------------

struct RrCase {
  double d63, n, lo, hi;
  std::string params;
};

std::vector<RrCase> rr_cases() {
  return {
      {4e-3, 8.0, 0.0, kInf, R"({"d63": 0.004, "spread": 8})"},
      {1e-3, 1.0, 0.0, kInf, R"({"d63": 0.001, "spread": 1, "d_min": 0})"},
      {1e-3, 2.5, 0.5e-3, 2e-3, R"({"d63": 0.001, "spread": 2.5, "d_min": 0.0005, "d_max": 0.002})"},
      {1e-3, 0.7, 0.1e-3, 20e-3, R"({"d63": 0.001, "spread": 0.7, "d_min": 0.0001, "d_max": 0.02})"},
  };
}

double rr_cdf_ref(const RrCase& c, double d) {
  auto survival = [&c](double x) { return std::isinf(x) ? 0.0 : std::exp(-std::pow(x / c.d63, c.n)); };
  if (d <= c.lo) return 0.0;
  if (d >= c.hi) return 1.0;
  return (survival(c.lo) - survival(d)) / (survival(c.lo) - survival(c.hi));
}

TEST(RosinRammlerSizeDistribution, IncompleteGammaMatchesClosedForms) {
  using hsdpm::size_distribution_basic::incomplete_gamma;
  // P(1, x) = 1 - e^-x, P(1/2, x) = erf(sqrt x), P(2, x) = 1 - (1 + x) e^-x; both branches (series
  // for x < a + 1, continued fraction above). 1e-14 absolute: a few ulp of the summed series.
  for (double x : {1e-6, 0.1, 0.9, 1.5, 3.0, 10.0, 40.0}) {
    SCOPED_TRACE(x);
    EXPECT_NEAR(incomplete_gamma(1.0, x).p, -std::expm1(-x), 1e-14);
    EXPECT_NEAR(incomplete_gamma(1.0, x).q, std::exp(-x), 1e-14 * std::exp(-x) + 1e-300);
    EXPECT_NEAR(incomplete_gamma(0.5, x).p, std::erf(std::sqrt(x)), 1e-14);
    EXPECT_NEAR(incomplete_gamma(0.5, x).q, std::erfc(std::sqrt(x)), 1e-13 * std::erfc(std::sqrt(x)));
    EXPECT_NEAR(incomplete_gamma(2.0, x).q, (1.0 + x) * std::exp(-x), 1e-13 * (1.0 + x) * std::exp(-x));
  }
}

TEST(RosinRammlerSizeDistribution, MomentsAreWeibullOnes) {
  for (const RrCase& c : rr_cases()) {
    SCOPED_TRACE(c.params);
    const ModelHandle h = make(hsdpm::sdk::model_descriptor<RosinRammler>(), c.params);
    ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
    const std::vector<double> m = moments(h, 6);
    EXPECT_DOUBLE_EQ(m[0], 1.0);
    if (std::isinf(c.hi) && c.lo == 0.0) {
      // Untruncated: E[d^k] = d63^k Gamma(1 + k/n), less what the sampler's cap at x = (d/d63)^n =
      // x_c = 53 ln 2 removes: the tail Q(1 + k/n, x_c) of the moment, e^-x_c x_c^(k/n) ~ 1e-16
      // x_c^(k/n). For n = 8 that is < 1e-14 and ignored; for n = 1 it reaches 4e-10 at k = 6 and is
      // taken exactly: Q(k + 1, x) = e^-x sum_{j <= k} x^j / j!. 1e-12 relative.
      const double x_c = 53.0 * std::log(2.0);
      for (int k = 1; k <= 6; ++k) {
        double kept = 1.0;
        if (c.n == 1.0) {
          double term = 1.0, tail = 0.0;
          for (int j = 0; j <= k; ++j) {
            tail += term;
            term *= x_c / (j + 1);
          }
          kept -= std::exp(-x_c) * tail;
        }
        const double expected = std::pow(c.d63, k) * std::tgamma(1.0 + k / c.n) * kept;
        EXPECT_NEAR(m[k], expected, 1e-12 * expected) << "k " << k;
      }
    } else {
      // Truncated: quadrature of the analytic Weibull density written here (Simpson, 2e5
      // intervals; the n = 0.7 density has a steep d^-0.3 factor near d_min, hence the fine grid).
      const double p = std::exp(-std::pow(c.lo / c.d63, c.n)) - std::exp(-std::pow(c.hi / c.d63, c.n));
      for (int k = 1; k <= 6; ++k) {
        const double q = simpson(
            [&](double d) {
              const double r = d / c.d63;
              return std::pow(d, k) * c.n / c.d63 * std::pow(r, c.n - 1.0) * std::exp(-std::pow(r, c.n)) / p;
            },
            c.lo, c.hi, 200000);
        EXPECT_NEAR(m[k], q, 1e-8 * q) << "k " << k;
      }
      const auto [lo, hi] = support(h);
      EXPECT_EQ(lo, c.lo);
      EXPECT_EQ(hi, c.hi);
    }
  }
}

TEST(RosinRammlerSizeDistribution, SamplesFollowTheDistributionInsideTheWindow) {
  uint64_t seed = 101;
  for (const RrCase& c : rr_cases()) {
    SCOPED_TRACE(c.params);
    const ModelHandle h = make(hsdpm::sdk::model_descriptor<RosinRammler>(), c.params);
    ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
    const auto [lo, hi] = support(h);
    check_sample(h, moments(h, 6), lo, hi, [&c](double d) { return rr_cdf_ref(c, d); }, ++seed);
    for (double t : {0.01, 0.2, 0.5, 0.7}) {
      const double x = lo + t * (std::min(hi, 5.0 * c.d63) - lo);
      EXPECT_NEAR(cdf_at(h, x), rr_cdf_ref(c, x), 1e-13);
    }
  }
  // 63.2 % of the untruncated number distribution lies below d63 (1 - e^-1), within 5 SE of the
  // sample fraction (SE = sqrt(p (1 - p) / N) = 0.0015).
  const ModelHandle h = make(hsdpm::sdk::model_descriptor<RosinRammler>(), rr_cases()[0].params);
  const std::vector<double> d = sample(h, 5, 0, 0, kN);
  const double below = std::count_if(d.begin(), d.end(), [](double x) { return x < 4e-3; }) /
                       static_cast<double>(kN);
  const double p = 1.0 - std::exp(-1.0);
  EXPECT_NEAR(below, p, kSe * std::sqrt(p * (1 - p) / kN));
}

TEST(RosinRammlerSizeDistribution, PdfIntegratesToOneAndMatchesCdfAndMoments) {
  // The spread 0.7 case, with its integrable d^-0.3 factor, is integrated on a fine grid.
  for (const RrCase& c : rr_cases()) {
    SCOPED_TRACE(c.params);
    const ModelHandle h = make(hsdpm::sdk::model_descriptor<RosinRammler>(), c.params);
    ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
    if (c.n < 1.0) {
      const auto f = [&h](double d) { return pdf_at(h, d); };
      EXPECT_NEAR(simpson(f, c.lo, c.hi, 400000), 1.0, 1e-6);
      EXPECT_NEAR(simpson(f, c.lo, 2e-3, 400000), cdf_at(h, 2e-3), 1e-6);
    } else {
      check_density(h, 20000);
    }
  }
}

// ---- table ----------------------------------------------------------------------------------

TEST(TableSizeDistribution, MassBasisIsConvertedExactlyOnAHandCase) {
  // Two classes [1, 2] and [2, 3] mm, half the mass in each. With d uniform within a class,
  // E_1[d^3] = (1 + 2 + 4 + 8) / 4 = 15/4 mm^3 and E_2[d^3] = (8 + 12 + 18 + 27) / 4 = 65/4 mm^3, so
  // the number fractions are (4/15) : (4/65) = 13 : 3, i.e. 13/16 = 0.8125 and 3/16 = 0.1875.
  const ModelHandle h = make(hsdpm::sdk::model_descriptor<Table>(),
                             R"({"bounds": [0.001, 0.002, 0.003], "fractions": [0.5, 0.5], "basis": "mass"})");
  ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
  EXPECT_NEAR(cdf_at(h, 0.002), 13.0 / 16.0, 1e-15);
  const std::vector<double> m = moments(h, 6);
  // E[d] = 13/16 * 1.5 + 3/16 * 2.5 = 27/16 mm; E[d^3] = 13/16 * 15/4 + 3/16 * 65/4 = 390/64 mm^3,
  // half of it from each class: the mass fractions come back. 1e-14: a handful of roundings.
  EXPECT_NEAR(m[1], 27.0 / 16.0 * 1e-3, 1e-14 * 1e-3);
  EXPECT_NEAR(m[3], 390.0 / 64.0 * 1e-9, 1e-14 * 1e-9);
  EXPECT_NEAR(13.0 / 16.0 * 15.0 / 4.0 * 1e-9 / m[3], 0.5, 1e-14);
  // Density: 13/16 per mm in the first class, 3/16 per mm in the second.
  EXPECT_NEAR(pdf_at(h, 0.0015), 13.0 / 16.0 * 1e3, 1e-10);
  EXPECT_NEAR(pdf_at(h, 0.0025), 3.0 / 16.0 * 1e3, 1e-10);
  // Samples: the fraction below 2 mm within 5 SE of 13/16; the mass fraction of that class within
  // 5 SE of 1/2 (SE of a ratio of means by the delta method, below 0.0025 here; 0.0125 allowed);
  // KS against the piecewise-linear cdf.
  const std::vector<double> d = sample(h, 2024, 0, 0, kN);
  double small = 0.0, mass_small = 0.0, mass = 0.0;
  for (double x : d) {
    ASSERT_GE(x, 0.001);
    ASSERT_LE(x, 0.003);
    small += x < 0.002;
    mass_small += x < 0.002 ? x * x * x : 0.0;
    mass += x * x * x;
  }
  const double p = 13.0 / 16.0;
  EXPECT_NEAR(small / kN, p, kSe * std::sqrt(p * (1 - p) / kN));
  EXPECT_NEAR(mass_small / mass, 0.5, 0.0125);
  const auto cdf = [](double x) {
    const double mm = x * 1e3;
    if (mm <= 1.0) return 0.0;
    if (mm <= 2.0) return 13.0 / 16.0 * (mm - 1.0);
    if (mm <= 3.0) return 13.0 / 16.0 + 3.0 / 16.0 * (mm - 2.0);
    return 1.0;
  };
  EXPECT_LT(ks_distance(d, cdf), ks_critical(kAlpha, kN));
  for (int k = 1; k <= 3; ++k) EXPECT_NEAR(sample_moment(d, k), m[k], kSe * standard_error(m, k, kN));
}

TEST(TableSizeDistribution, NumberBasisSamplesTheClassesAndSkipsEmptyOnes) {
  // A sieve analysis by number with an empty class and leading/trailing empty classes: those are
  // never sampled, and the support is that of the classes that hold particles.
  const std::vector<double> b = {0.4e-3, 0.5e-3, 0.6e-3, 0.71e-3, 0.85e-3, 1.0e-3, 1.2e-3};
  const std::vector<double> n = {0.0, 0.2, 0.0, 0.5, 0.3, 0.0};
  const ModelHandle h = make(
      hsdpm::sdk::model_descriptor<Table>(),
      R"({"bounds": [0.0004, 0.0005, 0.0006, 0.00071, 0.00085, 0.001, 0.0012], "fractions": [0, 0.2, 0, 0.5, 0.3, 0], "basis": "number"})");
  ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
  EXPECT_EQ(support(h), std::make_pair(0.5e-3, 1.0e-3));
  const std::vector<double> d = sample(h, 8, 2, 0, kN);
  std::vector<double> count(n.size(), 0.0);
  for (double x : d) {
    ASSERT_GE(x, 0.5e-3);
    ASSERT_LE(x, 1.0e-3);
    for (size_t i = 0; i < n.size(); ++i)
      if (x >= b[i] && x < b[i + 1]) count[i] += 1.0;
  }
  for (size_t i = 0; i < n.size(); ++i) {
    EXPECT_NEAR(count[i] / kN, n[i], kSe * std::sqrt(n[i] * (1 - n[i]) / kN)) << "class " << i;
  }
  // Exact moments written here: E[d^k] = sum n_i (b1^(k+1) - b0^(k+1)) / ((k+1)(b1 - b0)).
  const std::vector<double> m = moments(h, 6);
  for (int k = 0; k <= 6; ++k) {
    double expected = 0.0;
    for (size_t i = 0; i < n.size(); ++i)
      expected += n[i] * (std::pow(b[i + 1], k + 1) - std::pow(b[i], k + 1)) / ((k + 1) * (b[i + 1] - b[i]));
    EXPECT_NEAR(m[k], expected, 1e-12 * expected) << "k " << k;
  }
  for (int k = 1; k <= 3; ++k) EXPECT_NEAR(sample_moment(d, k), m[k], kSe * standard_error(m, k, kN));
  const auto cdf = [&](double x) {
    double c = 0.0;
    for (size_t i = 0; i < n.size(); ++i)
      c += n[i] * std::clamp((x - b[i]) / (b[i + 1] - b[i]), 0.0, 1.0);
    return c;
  };
  EXPECT_LT(ks_distance(d, cdf), ks_critical(kAlpha, kN));
  // pdf: piecewise constant, so Simpson inside each class (1e-9 of its width away from the bounds,
  // where the density jumps) is exact up to the 2e-9 left out.
  double integral = 0.0;
  for (size_t i = 0; i + 1 < b.size(); ++i)
    integral += simpson([&h](double x) { return pdf_at(h, x); }, b[i] + 1e-9 * (b[i + 1] - b[i]),
                        b[i + 1] - 1e-9 * (b[i + 1] - b[i]), 100);
  EXPECT_NEAR(integral, 1.0, 1e-6);
  EXPECT_NEAR(cdf_at(h, 0.71e-3), 0.2, 1e-14);
  EXPECT_EQ(pdf_at(h, 0.55e-3 + 0.1e-3), 0.0);  // inside the empty class [0.6, 0.71] mm
}

// ---- mixture --------------------------------------------------------------------------------

TEST(MixtureSizeDistribution, BinaryBedByNumberHasTheStatedNumberFractions) {
  const ModelHandle h = make(hsdpm::sdk::model_descriptor<Mixture>(), R"({"basis": "number", "components": [
      {"weight": 0.3, "plugin": "uniform", "params": {"diameter": 0.0015}},
      {"weight": 0.7, "plugin": "uniform", "params": {"diameter": 0.0025}}]})");
  ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
  const std::vector<double> d = sample(h, 31, 0, 0, kN);
  double small = 0.0;
  for (double x : d) {
    ASSERT_TRUE(x == 0.0015 || x == 0.0025) << x;
    small += x == 0.0015;
  }
  EXPECT_NEAR(small / kN, 0.3, kSe * std::sqrt(0.3 * 0.7 / kN));
  const std::vector<double> m = moments(h, 3);
  for (int k = 0; k <= 3; ++k) {
    const double expected = 0.3 * std::pow(0.0015, k) + 0.7 * std::pow(0.0025, k);
    EXPECT_NEAR(m[k], expected, 1e-15 * expected) << "k " << k;
  }
  EXPECT_EQ(support(h), std::make_pair(0.0015, 0.0025));
  // Two atoms: the cdf steps by the number fractions, the pdf (continuous part) is 0.
  EXPECT_EQ(density(h, true, {0.001, 0.0015, 0.002, 0.0025}), (std::vector<double>{0.0, 0.3, 0.3, 1.0}));
  EXPECT_EQ(density(h, false, {0.0015, 0.002}), (std::vector<double>{0.0, 0.0}));
}

TEST(MixtureSizeDistribution, BinaryBedByMassIsConvertedToNumberFractions) {
  // Equal masses of 1 mm and 2 mm spheres: a 2 mm sphere weighs 8 of the 1 mm ones, so the number
  // fractions are 8/9 and 1/9.
  const ModelHandle h = make(hsdpm::sdk::model_descriptor<Mixture>(), R"({"basis": "mass", "components": [
      {"weight": 1, "plugin": "uniform", "params": {"diameter": 0.001}},
      {"weight": 1, "plugin": "uniform", "params": {"diameter": 0.002}}]})");
  ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
  EXPECT_NEAR(cdf_at(h, 0.0015), 8.0 / 9.0, 1e-15);
  const std::vector<double> m = moments(h, 3);
  EXPECT_NEAR(m[1], (8.0 * 1e-3 + 2e-3) / 9.0, 1e-15 * m[1]);
  const std::vector<double> d = sample(h, 32, 0, 0, kN);
  double small = 0.0;
  for (double x : d) small += x == 0.001;
  const double p = 8.0 / 9.0;
  EXPECT_NEAR(small / kN, p, kSe * std::sqrt(p * (1 - p) / kN));
}

TEST(MixtureSizeDistribution, ContinuousMixtureFollowsTheWeightedCdf) {
  // 60 % (by number) normal(4 mm, 0.3 mm) on [3, 5] mm and 40 % Rosin-Rammler(2 mm, 4): the
  // reference cdf is 0.6 F_normal + 0.4 F_RR from the formulas above; the pdf integrates to 1.
  const ModelHandle h = make(hsdpm::sdk::model_descriptor<Mixture>(), R"({"basis": "number", "components": [
      {"weight": 0.6, "plugin": "normal", "params": {"mean": 0.004, "std": 0.0003, "d_min": 0.003, "d_max": 0.005}},
      {"weight": 0.4, "plugin": "rosin_rammler", "params": {"d63": 0.002, "spread": 4}}]})");
  ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
  const NormalCase nc{4e-3, 0.3e-3, 3e-3, 5e-3, ""};
  const RrCase rc{2e-3, 4.0, 0.0, kInf, ""};
  const auto cdf = [&](double x) { return 0.6 * normal_cdf_ref(nc, x) + 0.4 * rr_cdf_ref(rc, x); };
  const auto [lo, hi] = support(h);
  EXPECT_EQ(lo, 0.0);   // the untruncated Rosin-Rammler reaches down to 0
  EXPECT_EQ(hi, 5e-3);  // the normal's window is above the Rosin-Rammler's cap (4.92 mm)
  const std::vector<double> m = moments(h, 6);
  // E[d] of the components from their closed forms above (truncated normal; Gamma(1 + 1/4)).
  const double a = -1.0 / 0.3, b = 1.0 / 0.3;
  const double mean_normal = 4e-3 + 0.3e-3 * (phi(a) - phi(b)) / (big_phi(b) - big_phi(a));
  const double mean = 0.6 * mean_normal + 0.4 * 2e-3 * std::tgamma(1.25);
  EXPECT_NEAR(m[1], mean, 1e-12 * mean);
  check_sample(h, m, lo, hi, cdf, 33);
  check_density(h, 20000, {3e-3, 5e-3});  // the normal part jumps at its window
}

TEST(MixtureSizeDistribution, ComponentDefaultsApply) {
  // uniform's default diameter (4 mm) and normal's default d_min (0) are filled in by the mixture.
  const ModelHandle h = make(hsdpm::sdk::model_descriptor<Mixture>(), R"({"basis": "number", "components": [
      {"weight": 1, "plugin": "uniform"},
      {"weight": 0, "plugin": "normal", "params": {"mean": 0.001, "std": 0.0001}}]})");
  ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
  EXPECT_EQ(support(h), std::make_pair(0.004, 0.004));  // a zero weight adds nothing
  for (double x : sample(h, 1, 0, 0, 100)) EXPECT_EQ(x, 0.004);
}

// ---- all four -------------------------------------------------------------------------------

struct Named {
  const hsdpm_model* model;
  std::string params;
};

std::vector<Named> one_of_each() {
  return {
      {hsdpm::sdk::model_descriptor<Normal>(), normal_cases()[0].params},
      {hsdpm::sdk::model_descriptor<RosinRammler>(), rr_cases()[2].params},
      {hsdpm::sdk::model_descriptor<Table>(),
       R"({"bounds": [0.001, 0.002, 0.003], "fractions": [0.5, 0.5], "basis": "mass"})"},
      {hsdpm::sdk::model_descriptor<Mixture>(), R"({"basis": "mass", "components": [
          {"weight": 0.5, "plugin": "lognormal", "params": {"count_median_diameter": 0.004, "sigma": 0.0005}},
          {"weight": 0.5, "plugin": "table", "params": {"bounds": [0.001, 0.002], "fractions": [1], "basis": "number"}}]})"},
  };
}

TEST(MoreSizeDistributions, SamplingIsAPureFunctionOfSeedStreamAndIndex) {
  for (const Named& c : one_of_each()) {
    SCOPED_TRACE(c.params);
    const ModelHandle h(c.model, c.params);
    ASSERT_EQ(h.status(), HSDPM_OK) << h.message();
    const std::vector<double> all = sample(h, 42, 1, 0, 1000);
    const ModelHandle again(c.model, c.params);  // a fresh instance: no hidden state
    EXPECT_EQ(sample(again, 42, 1, 0, 1000), all);
    std::vector<double> batched;
    for (const auto& [first, n] : std::vector<std::pair<uint64_t, size_t>>{{0, 1}, {1, 499}, {500, 0}, {500, 500}}) {
      const std::vector<double> part = sample(h, 42, 1, first, n);
      batched.insert(batched.end(), part.begin(), part.end());
    }
    EXPECT_EQ(batched, all);
    // Another seed or stream: a different bed (two equal 53-bit draws are improbable: >= 99 %
    // of the entries differ).
    for (const std::vector<double>& other : {sample(h, 43, 1, 0, 1000), sample(h, 42, 2, 0, 1000)}) {
      size_t differ = 0;
      for (size_t i = 0; i < all.size(); ++i) differ += other[i] != all[i];
      EXPECT_GE(differ, 990u);
    }
  }
}

TEST(MoreSizeDistributions, BadParamsAreRefusedWithAJsonPointer) {
  struct Case {
    const hsdpm_model* model;
    const char* params;
    const char* pointer;
  };
  const hsdpm_model* normal = hsdpm::sdk::model_descriptor<Normal>();
  const hsdpm_model* rr = hsdpm::sdk::model_descriptor<RosinRammler>();
  const hsdpm_model* table = hsdpm::sdk::model_descriptor<Table>();
  const hsdpm_model* mix = hsdpm::sdk::model_descriptor<Mixture>();
  const Case cases[] = {
      {normal, R"({"std": 0.001})", "/mean"},
      {normal, R"({"mean": -0.004, "std": 0.001})", "/mean"},
      {normal, R"({"mean": 0.004, "std": 0})", "/std"},
      {normal, R"({"mean": 0.004})", "/std"},
      {normal, R"({"mean": 0.004, "std": 0.001, "d_min": -0.001})", "/d_min"},
      {normal, R"({"mean": 0.004, "std": 0.001, "d_min": 0.005, "d_max": 0.004})", "/d_max"},
      {normal, R"({"mean": 0.004, "std": 0.001, "d_max": "big"})", "/d_max"},
      // ~ zero probability: 11 std above the mean (P ~ 2e-28), refused rather than looping.
      {normal, R"({"mean": 0.004, "std": 0.0001, "d_min": 0.0051})", "/d_min"},
      {normal, R"({"mean": 0.004, "std": 0.0001, "d_max": 0.0029})", "/d_max"},
      {rr, R"({"spread": 2})", "/d63"},
      {rr, R"({"d63": 0, "spread": 2})", "/d63"},
      {rr, R"({"d63": 0.001, "spread": 0.2})", "/spread"},
      {rr, R"({"d63": 0.001})", "/spread"},
      {rr, R"({"d63": 0.001, "spread": 3, "d_min": 0.002, "d_max": 0.001})", "/d_max"},
      {rr, R"({"d63": 0.001, "spread": 3, "d_min": 0.003})", "/d_min"},  // e^-27 of the mass
      {table, R"({"bounds": [0.001, 0.002, 0.003], "fractions": [0.5, 0.48], "basis": "number"})", "/fractions"},
      {table, R"({"bounds": [0.001, 0.002, 0.003], "fractions": [1.0], "basis": "number"})", "/fractions"},
      {table, R"({"bounds": [0.001, 0.002, 0.003], "fractions": [1.2, -0.2], "basis": "number"})", "/fractions/0"},
      {table, R"({"bounds": [0.001, 0.002, 0.003], "fractions": [0.5, "x"], "basis": "number"})", "/fractions/1"},
      {table, R"({"bounds": [0.001, 0.003, 0.002], "fractions": [0.5, 0.5], "basis": "number"})", "/bounds/2"},
      {table, R"({"bounds": [0, 0.002], "fractions": [1], "basis": "number"})", "/bounds/0"},
      {table, R"({"bounds": [0.002], "fractions": [], "basis": "number"})", "/bounds"},
      {table, R"({"bounds": 0.002, "fractions": [1], "basis": "number"})", "/bounds"},
      {table, R"({"bounds": [0.001, 0.002], "fractions": [1]})", "/basis"},
      {table, R"({"bounds": [0.001, 0.002], "fractions": [1], "basis": "volume"})", "/basis"},
      {mix, R"({"components": [{"weight": 1, "plugin": "uniform"}]})", "/basis"},
      {mix, R"({"basis": "number", "components": []})", "/components"},
      {mix, R"({"basis": "number", "components": [{"weight": 0, "plugin": "uniform"}]})", "/components"},
      {mix, R"({"basis": "number", "components": [{"weight": -1, "plugin": "uniform"}]})", "/components/0/weight"},
      {mix, R"({"basis": "number", "components": [{"plugin": "uniform"}]})", "/components/0/weight"},
      {mix, R"({"basis": "number", "components": [{"weight": 1, "plugin": "gidaspow"}]})", "/components/0/plugin"},
      {mix, R"({"basis": "number", "components": [{"weight": 1, "plugin": "mixture", "params": {}}]})", "/components/0/plugin"},
      {mix, R"({"basis": "number", "components": [{"weight": 1, "plugin": "uniform"}, {"weight": 1, "plugin": "uniform", "params": {"diameter": -1}}]})", "/components/1/params/diameter"},
      {mix, R"({"basis": "number", "components": [{"weight": 1, "plugin": "uniform", "params": {"diamter": 0.001}}]})", "/components/0/params/diamter"},
      {mix, R"({"basis": "number", "components": [{"weight": 1, "plugin": "table", "params": {"bounds": [0.001, 0.002], "fractions": [0.9], "basis": "number"}}]})", "/components/0/params/fractions"},
      {mix, R"({"basis": "number", "components": [{"weight": 1, "plugin": "uniform", "colour": "red"}]})", "/components/0/colour"},
  };
  for (const Case& c : cases) {
    const ModelHandle h(c.model, c.params);
    EXPECT_EQ(h.status(), HSDPM_E_BAD_PARAMS) << c.params << " -> " << h.message();
    EXPECT_TRUE(h.out_cleared()) << c.params;
    EXPECT_EQ(h.message().rfind(std::string(c.pointer) + ": ", 0), 0u)
        << c.params << " -> " << h.message();
  }
}

}  // namespace

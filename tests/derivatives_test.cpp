// The schemes' line kernels against formulas written out independently here and against their
// own point kernels, exact reproduction of the polynomials each scheme must reproduce, and the
// boundary policy's extrapolation.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/boundary.hpp"
#include "hjzones/detail/whole_vectors.hpp"
#include "hjzones/schemes.hpp"

namespace hjzones {
namespace {

// Runs the line kernel on u (with 3 values of margin at each end) and returns dm, dp at the
// interior points i = 3 .. n-4.
template <class S>
std::pair<std::vector<double>, std::vector<double>> kernel(const std::vector<double>& u, double h) {
  constexpr int g = S::ghost_width;
  const int n = int(u.size()) - 6;
  const double* lines[2 * g + 1];
  for (int j = 0; j <= 2 * g; ++j) lines[j] = u.data() + 3 + j - g;
  std::vector<double> dm(n), dp(n);
  S::derivatives_on_line(lines, n, 1.0 / h, dm.data(), dp.data());
  return {dm, dp};
}

// WENO5 in the textbook form: three ENO candidates from stencil coefficient tables, smoothness
// indicators as sums of squared undivided differences, ideal weights (1, 6, 3) / 10.
double weno5_reference(const std::array<double, 5>& v) {
  const double c[3][3] = {
      {1.0 / 3, -7.0 / 6, 11.0 / 6}, {-1.0 / 6, 5.0 / 6, 1.0 / 3}, {1.0 / 3, 5.0 / 6, -1.0 / 6}};
  const double ideal[3] = {0.1, 0.6, 0.3};
  double num = 0, den = 0, vmax = 0;
  for (double x : v) vmax = std::max(vmax, x * x);
  for (int k = 0; k < 3; ++k) {
    const double a = v[k], b = v[k + 1], d = v[k + 2];
    const double p = c[k][0] * a + c[k][1] * b + c[k][2] * d;
    const double second = a - 2 * b + d;
    const double first = k == 0 ? a - 4 * b + 3 * d : k == 1 ? a - d : 3 * a - 4 * b + d;
    const double s = 13.0 / 12 * second * second + 0.25 * first * first;
    const double eps = 1e-6 * vmax + 1e-15;
    const double alpha = ideal[k] / ((s + eps) * (s + eps));
    num += alpha * p;
    den += alpha;
  }
  return num / den;
}

std::vector<double> random_line(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<double> u(n);
  for (double& x : u) x = d(rng);
  return u;
}

TEST(Derivatives, Upwind1MatchesDifferenceQuotients) {
  const auto u = random_line(40, 1);
  const double h = 0.1;
  const auto [dm, dp] = kernel<schemes::Upwind1>(u, h);
  for (std::size_t i = 0; i < dm.size(); ++i) {
    EXPECT_DOUBLE_EQ(dm[i], (u[i + 3] - u[i + 2]) / h);
    EXPECT_DOUBLE_EQ(dp[i], (u[i + 4] - u[i + 3]) / h);
  }
}

TEST(Derivatives, Eno2MatchesNewtonDividedDifferences) {
  const auto u = random_line(40, 2);
  const double h = 0.25;
  const auto [dm, dp] = kernel<schemes::ENO2>(u, h);
  for (std::size_t i = 0; i < dm.size(); ++i) {
    const std::size_t c = i + 3;
    // Second divided differences D2_j = (u_{j+1} - 2u_j + u_{j-1}) / (2 h^2); ENO picks the
    // smaller in magnitude and adds h * D2 (Osher & Fedkiw eq. 3.27).
    auto d2 = [&](std::size_t j) { return (u[j + 1] - 2 * u[j] + u[j - 1]) / (2 * h * h); };
    const double lm = std::abs(d2(c - 1)) < std::abs(d2(c)) ? d2(c - 1) : d2(c);
    const double lp = std::abs(d2(c)) < std::abs(d2(c + 1)) ? d2(c) : d2(c + 1);
    EXPECT_NEAR(dm[i], (u[c] - u[c - 1]) / h + lm * h, 1e-12);
    EXPECT_NEAR(dp[i], (u[c + 1] - u[c]) / h - lp * h, 1e-12);
  }
}

TEST(Derivatives, Weno5MatchesTextbookForm) {
  const auto u = random_line(60, 3);
  const double h = 0.05;
  const auto [dm, dp] = kernel<schemes::WENO5>(u, h);
  for (std::size_t i = 0; i < dm.size(); ++i) {
    const std::size_t c = i + 3;
    auto d = [&](std::size_t j) { return (u[j] - u[j - 1]) / h; };  // difference ending at j
    const double m = weno5_reference({d(c - 2), d(c - 1), d(c), d(c + 1), d(c + 2)});
    const double p = weno5_reference({d(c + 3), d(c + 2), d(c + 1), d(c), d(c - 1)});
    EXPECT_NEAR(dm[i], m, 1e-9 * (1 + std::abs(m)));
    EXPECT_NEAR(dp[i], p, 1e-9 * (1 + std::abs(p)));
  }
}

// Exactness: first order on linear functions, ENO2 and WENO5 on quadratics (every candidate
// stencil interpolates a quadratic exactly, so any convex combination does too).
template <class S>
double max_error_on_polynomial(const std::array<double, 3>& coeff) {
  const double h = 0.1, x0 = -1.3;
  std::vector<double> u(30);
  for (std::size_t j = 0; j < u.size(); ++j) {
    const double x = x0 + double(j) * h;
    u[j] = coeff[0] + coeff[1] * x + coeff[2] * x * x;
  }
  const auto [dm, dp] = kernel<S>(u, h);
  double err = 0;
  for (std::size_t i = 0; i < dm.size(); ++i) {
    const double x = x0 + double(i + 3) * h;
    const double exact = coeff[1] + 2 * coeff[2] * x;
    err = std::max({err, std::abs(dm[i] - exact), std::abs(dp[i] - exact)});
  }
  return err;
}

TEST(Derivatives, ReproducePolynomialsOfTheirOrder) {
  EXPECT_LT(max_error_on_polynomial<schemes::Upwind1>({0.7, -2.0, 0.0}), 1e-12);
  EXPECT_LT(max_error_on_polynomial<schemes::ENO2>({0.7, -2.0, 3.0}), 1e-11);
  EXPECT_LT(max_error_on_polynomial<schemes::WENO5>({0.7, -2.0, 3.0}), 1e-11);
  // and not one order more: first order misses the curvature of a quadratic by ~h * u''/2.
  EXPECT_NEAR(max_error_on_polynomial<schemes::Upwind1>({0.7, -2.0, 3.0}), 0.3, 1e-9);
}

TEST(Derivatives, Weno5IsFifthOrderOnSmoothData) {
  // Error at a fixed point for sin(x), halving h: ratio ~ 2^5 in the smooth region.
  auto err = [](double h) {
    std::vector<double> u(13);
    for (int j = 0; j < 13; ++j) u[j] = std::sin(0.3 + (j - 6) * h);
    const double* lines[7];
    for (int j = 0; j < 7; ++j) lines[j] = u.data() + 3 + j;
    double dm, dp;
    schemes::WENO5::derivatives_on_line(lines, 1, 1.0 / h, &dm, &dp);
    return std::abs(dm - std::cos(0.3));
  };
  const double order = std::log2(err(0.04) / err(0.02));
  EXPECT_GT(order, 4.5);
}

// Each scheme's line kernel (the solver's) equals its point kernel (the reference solver's) on
// random data, in float and double: the two differ only in multiplying by 1/h where the point
// formula divides by h, so they agree to a few units in the last place of the derivative scale.
template <class T>
void expect_line_kernels_match_point_kernels(T tol) {
  Schemes::for_each([tol]<class S>() {
    constexpr int g = S::ghost_width;
    const auto d = random_line(64 + 2 * g, 7 + g);
    const std::vector<T> u(d.begin(), d.end());
    const int n = int(u.size()) - 2 * g;
    const T h = T(0.05);
    const T* lines[2 * g + 1];
    for (int j = 0; j <= 2 * g; ++j) lines[j] = u.data() + j;
    std::vector<T> dm(n), dp(n);
    S::derivatives_on_line(lines, n, T(1) / h, dm.data(), dp.data());
    for (int i = 0; i < n; ++i) {
      std::array<T, 2 * g + 1> v;
      std::copy_n(u.begin() + i, 2 * g + 1, v.begin());
      const auto [pm, pp] = S::derivatives_at_point(v, h);
      EXPECT_NEAR(dm[i], pm, tol / h) << S::name << " " << i;
      EXPECT_NEAR(dp[i], pp, tol / h) << S::name << " " << i;
    }
  });
}

TEST(Derivatives, LineKernelsMatchPointKernels) {
  expect_line_kernels_match_point_kernels<double>(1e-13);
  expect_line_kernels_match_point_kernels<float>(2e-5f);
}

// The line kernels run in whole vectors, the last block moved back over the one before it
// (detail/whole_vectors.hpp): on every line length, from shorter than one block to several
// blocks and a remainder, each point gets its point kernel's value, and from one block on the
// very bits it gets on a longer line (a point's value does not depend on where its line ends).
TEST(Derivatives, LineKernelsCoverEveryPointOfEveryLineLength) {
  Schemes::for_each([]<class S>() {
    constexpr int g = S::ghost_width;
    const auto d = random_line(80 + 2 * g, 11 + g);
    const std::vector<float> u(d.begin(), d.end());
    const float h = 0.05f;
    const auto line_kernel = [&](int first, int n) {
      const float* lines[2 * g + 1];
      for (int j = 0; j <= 2 * g; ++j) lines[j] = u.data() + first + j;
      std::vector<float> dm(n, NAN), dp(n, NAN);
      S::derivatives_on_line(lines, n, 1 / h, dm.data(), dp.data());
      return std::pair{dm, dp};
    };
    const auto [all_m, all_p] = line_kernel(0, 80);
    for (int n = 1; n <= 40; ++n) {
      const int first = 40 - n / 2;  // the line's nodes first .. first + n - 1 of the long one
      const auto [dm, dp] = line_kernel(first, n);
      for (int i = 0; i < n; ++i) {
        std::array<float, 2 * g + 1> v;
        std::copy_n(u.begin() + first + i, 2 * g + 1, v.begin());
        const auto [pm, pp] = S::derivatives_at_point(v, h);
        EXPECT_NEAR(dm[i], pm, 2e-5f / h) << S::name << " n = " << n << ", point " << i;
        EXPECT_NEAR(dp[i], pp, 2e-5f / h) << S::name << " n = " << n << ", point " << i;
        if (n >= detail::whole_vector_block) {
          EXPECT_EQ(dm[i], all_m[first + i]) << S::name << " n = " << n << ", point " << i;
          EXPECT_EQ(dp[i], all_p[first + i]) << S::name << " n = " << n << ", point " << i;
        }
      }
    }
  });
}

TEST(Derivatives, GhostExtrapolationGrowsAwayFromZero) {
  EXPECT_DOUBLE_EQ(extrapolate_away_from_zero(2.0, 1.5, 1), 2.5);
  EXPECT_DOUBLE_EQ(extrapolate_away_from_zero(2.0, 2.5, 2), 3.0);     // positive: grows
  EXPECT_DOUBLE_EQ(extrapolate_away_from_zero(-1.0, -0.5, 3), -2.5);  // negative: falls
}

}  // namespace
}  // namespace hjzones

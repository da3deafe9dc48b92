// The statistics module (experiments/statistics.hpp) against closed forms and published table
// values: Student's t and F quantiles and tails, the t tests on hand-computed samples, a t whose
// squares underflow, Levene's test on a published example, and Holm's adjustment.
#include <cmath>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include "experiments/statistics.hpp"

using namespace experiments;

TEST_CASE("Student t critical values equal the printed table", "[statistics]") {
  // One-sided 5% (t_0.95) and 2.5% (t_0.975) values, as printed to four digits in any table.
  const std::pair<int, double> t95[] = {{1, 6.3138}, {2, 2.9200}, {5, 2.0150}, {9, 1.8331},
                                        {10, 1.8125}, {30, 1.6973}, {120, 1.6577}};
  for (const auto& [df, want] : t95) {
    CAPTURE(df);
    CHECK(std::abs(t_critical(df, 0.95) - want) < 6e-5);
    CHECK(t_critical_95(df) == t_critical(df, 0.95));
  }
  CHECK(std::abs(t_critical(10, 0.975) - 2.2281) < 6e-5);
  CHECK(std::abs(t_critical(4, 0.975) - 2.7764) < 6e-5);
  CHECK(t_critical_95(0) == std::numeric_limits<double>::infinity());
}

TEST_CASE("Student t tails equal their closed forms at 1 and 2 degrees of freedom", "[statistics]") {
  const double pi = std::acos(-1.0);
  for (double t : {-3.0, -0.5, 0.0, 0.7, 2.0, 12.0}) {
    CAPTURE(t);
    CHECK(t_upper_p(t, 1) == Approx(0.5 - std::atan(t) / pi).epsilon(1e-12).margin(1e-15));              // Cauchy
    CHECK(t_upper_p(t, 2) == Approx(0.5 - t / (2.0 * std::sqrt(2.0 + t * t))).epsilon(1e-12).margin(1e-15));
  }
  CHECK(t_upper_p(std::numeric_limits<double>::infinity(), 5) == 0.0);
  CHECK(t_upper_p(-std::numeric_limits<double>::infinity(), 5) == 1.0);
  CHECK(std::isnan(t_upper_p(1.0, 0)));
}

TEST_CASE("paired and Welch t on hand-computed samples", "[statistics]") {
  // d = 1, 2, 3, 4: mean 2.5, sd sqrt(5/3), t = 2.5 / (sd / 2) = sqrt(15).
  const TTest p = paired_t({1, 2, 3, 4});
  CHECK(p.t == Approx(std::sqrt(15.0)).epsilon(1e-14));
  CHECK(p.df == 3);
  CHECK(p.p == Approx(t_upper_p(std::sqrt(15.0), 3)).epsilon(1e-12));
  // a = 1, 2, 3 (mean 2, var 1); b = 2, 4, 6, 8 (mean 5, var 20/3): t = 3 / sqrt(1/3 + 5/3) =
  // 3 / sqrt(2); df = 2^2 / ((1/3)^2 / 2 + (5/3)^2 / 3) = 4 / (1/18 + 25/27) = 216 / 53.
  const TTest w = welch_t(std::vector<double>{1, 2, 3}, std::vector<double>{2, 4, 6, 8});
  CHECK(w.t == Approx(3.0 / std::sqrt(2.0)).epsilon(1e-14));
  CHECK(w.df == Approx(216.0 / 53.0).epsilon(1e-14));
  const TTest ws = welch_t(summarize({1, 2, 3}), summarize({2, 4, 6, 8}));
  CHECK(ws.t == Approx(w.t).epsilon(1e-14));
  // No spread: +-inf when the means differ, 0 when not.
  CHECK(paired_t({2, 2, 2}).t == std::numeric_limits<double>::infinity());
  CHECK(paired_t({-1, -1}).t == -std::numeric_limits<double>::infinity());
  CHECK(paired_t({0, 0, 0}).t == 0.0);
  CHECK(std::isnan(paired_t({1}).p));
}

TEST_CASE("a t whose squares underflow is its true value, not inf", "[statistics]") {
  // One nonzero difference x among n: mean x/n, sd x / sqrt(n), so t = 1 exactly, whatever x.
  for (double x : {1.0, 1e-200, 2e-219, 5e-310}) {
    CAPTURE(x);
    const std::vector<double> d{x, 0, 0, 0, 0};
    CHECK(paired_t(d).t == Approx(1.0).epsilon(1e-14));
    CHECK(welch_t(std::vector<double>{0, 0, 0, 0, 0}, d).t == Approx(1.0).epsilon(1e-14));
  }
  // The unscaled computation is what failed: the squares of 1e-200 are 0.
  const Statistic naive = summarize({1e-200, 0, 0, 0, 0});
  CHECK(naive.se == 0.0);
  CHECK(naive.mean > 0.0);
}

TEST_CASE("the F test's tail equals the closed form of F(2, d2), and F(5, 10)'s table value", "[statistics]") {
  // P(F(2, d2) >= f) = (1 + 2 f / d2)^(-d2 / 2). a has n = 3 (df 2), b has n = 5 (df 4).
  const std::vector<double> a{0, 2, 7}, b{1, 1.5, 2, 2.2, 3};
  const double va = summarize(a).sd * summarize(a).sd, vb = summarize(b).sd * summarize(b).sd;
  const VarianceTest f = f_test_greater(a, b);
  CHECK(f.statistic == Approx(va / vb).epsilon(1e-13));
  CHECK(f.df1 == 2);
  CHECK(f.df2 == 4);
  CHECK(f.p == Approx(std::pow(1.0 + 2.0 * f.statistic / 4.0, -2.0)).epsilon(1e-12));
  // F(2, 2): p = 1 / (1 + f).
  CHECK(f_test_greater({0, 1, 2}, {0, 0.5, 1}).p == Approx(1.0 / 5.0).epsilon(1e-12));
  // A location shift changes nothing; values of 1e-200 give the same F (no underflow).
  const VarianceTest g = f_test_greater(std::vector<double>{a[0] * 1e-200, a[1] * 1e-200, a[2] * 1e-200},
                                        std::vector<double>{b[0] * 1e-200, b[1] * 1e-200, b[2] * 1e-200,
                                                            b[3] * 1e-200, b[4] * 1e-200});
  CHECK(g.statistic == Approx(f.statistic).epsilon(1e-12));
  const VarianceTest none = f_test_greater({1, 1, 1}, {2, 2, 2});
  CHECK(none.p == 1.0);
  CHECK(f_test_greater({1, 2, 3}, {2, 2, 2}).p == 0.0);
}

TEST_CASE("the F(5, 10) upper 5% point", "[statistics]") {
  // Two samples whose variance ratio is exactly 3.3258 (the table's F_0.95(5, 10)): p = 0.05.
  std::vector<double> a{-1, 1, -1, 1, -1, 1}, b{-1, 1, -1, 1, -1, 1, -1, 1, -1, 1, 0};
  // var(a) = 6/5; var(b) = 10/10 = 1: ratio 1.2; scale a by sqrt(3.3258 / 1.2).
  for (double& x : a) x *= std::sqrt(3.3258 / 1.2);
  const VarianceTest f = f_test_greater(a, b);
  CHECK(f.statistic == Approx(3.3258).epsilon(1e-12));
  CHECK(std::abs(f.p - 0.05) < 2e-5);
}

TEST_CASE("Levene's test (Brown-Forsythe) on the published three-group example", "[statistics]") {
  // SciPy's documented example of scipy.stats.levene (center = median):
  // W = 7.584952754501659, p = 0.002431505967249681.
  const std::vector<double> a{8.88, 9.12, 9.04, 8.98, 9.00, 9.08, 9.01, 8.85, 9.06, 8.99},
      b{8.88, 8.95, 9.29, 9.44, 9.15, 9.58, 8.36, 9.18, 8.67, 9.05},
      c{8.95, 9.12, 8.95, 8.85, 9.03, 8.84, 9.07, 8.98, 8.86, 8.98};
  const VarianceTest l = levene_test({a, b, c});
  CHECK(l.statistic == Approx(7.584952754501659).epsilon(1e-9));
  CHECK(l.p == Approx(0.002431505967249681).epsilon(1e-7));
  CHECK(l.df1 == 2);
  CHECK(l.df2 == 27);
  // Two groups: W is the square of the pooled two-sample t of the absolute deviations from
  // each median (the 2-group ANOVA identity). Medians: 2 and 25; deviations 1 0 1 / 15 5 5 5.
  const VarianceTest two = levene_test({{1, 2, 3}, {10, 20, 30, 30}});
  // z1 = 1, 0, 1 (mean 2/3, SS 2/3), z2 = 15, 5, 5, 5 (mean 7.5, SS 75); pooled variance
  // ((2/3) + 75) / 5 = 15.1333...; t = (7.5 - 2/3) / sqrt(s2 (1/3 + 1/4)).
  const double s2 = (2.0 / 3.0 + 75.0) / 5.0, t = (7.5 - 2.0 / 3.0) / std::sqrt(s2 * (1.0 / 3.0 + 0.25));
  CHECK(two.statistic == Approx(t * t).epsilon(1e-12));
}

TEST_CASE("Holm's adjustment equals the step-down formula (R's p.adjust example)", "[statistics]") {
  // p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm") = 0.03 0.06 0.06 0.02.
  const auto h = holm_adjust({0.01, 0.04, 0.03, 0.005});
  REQUIRE(h.size() == 4);
  CHECK(h[0] == Approx(0.03).epsilon(1e-14));
  CHECK(h[1] == Approx(0.06).epsilon(1e-14));
  CHECK(h[2] == Approx(0.06).epsilon(1e-14));
  CHECK(h[3] == Approx(0.02).epsilon(1e-14));
  // Capped at 1; NaN left out of the family (m = 2 here).
  const auto g = holm_adjust({0.6, std::numeric_limits<double>::quiet_NaN(), 0.3});
  CHECK(g[0] == 0.6);
  CHECK(std::isnan(g[1]));
  CHECK(g[2] == 0.6);
  CHECK(holm_adjust({0.7, 0.9})[1] == 1.0);
  CHECK(holm_adjust({}).empty());
}

TEST_CASE("medians", "[statistics]") {
  CHECK(median({3, 1, 2}) == 2);
  CHECK(median({4, 1, 3, 2}) == 2.5);
  CHECK(std::isnan(median({})));
}

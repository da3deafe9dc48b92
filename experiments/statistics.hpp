#pragma once
// The statistics of the sweeps' reports and claims, in one place (docs/estimators.md, "The
// claims' effect-size rule"): sample summaries, medians, t tests (paired and Welch) with their
// one-sided p-values and critical values, the F and Levene (Brown-Forsythe) tests of variances,
// and Holm's adjustment for the many comparisons a sweep makes. Distributions are Boost.Math's.
//
// Underflow. A sample whose values are all tiny (differences of 1e-219, say) has squares that
// underflow, and a standard error computed from them is 0 where it is not: the t tests divide
// the values by their largest magnitude first (t is invariant to that scale), so t is finite
// whenever the sample has any spread.
#include <vector>

#include <nlohmann/json.hpp>

namespace experiments {

struct Statistic {
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation (n - 1); 0 when n = 1
  double se = 0.0;  // sd / sqrt(n)
  int n = 0;
};

Statistic summarize(const std::vector<double>& values);

nlohmann::json to_json(const Statistic& s);  // {"mean", "sd", "se", "n"}

// The median (the mean of the two middle values for even n); NaN when empty.
double median(std::vector<double> values);

// A t statistic, its degrees of freedom and the one-sided p-value P(T_df >= t) of "greater".
// t is +-inf when the sample has no spread but a nonzero mean, and 0 with p = 0.5 when it has
// neither; df < 1 (too few values) gives t = 0, p = NaN.
struct TTest {
  double t = 0.0;
  double df = 0.0;
  double p = 0.5;
};

// P(T_df >= t) for Student's t with df > 0 degrees of freedom (t may be +-inf).
double t_upper_p(double t, double df);
// The quantile t_level(df): P(T_df <= t) = level (0.95: the one-sided 5% critical value);
// +inf when df <= 0.
double t_critical(double df, double level = 0.95);
// The one-sided 5% critical value at integer df (+inf when df < 1).
double t_critical_95(int df);

// Paired t of the mean of `differences` (b - a per pair) against 0, df = n - 1.
TTest paired_t(const std::vector<double>& differences);
// Welch's t of mean(b) - mean(a) from summaries, with the Welch-Satterthwaite df (not
// floored); t is +-inf when both standard errors are 0 and the means differ.
TTest welch_t(const Statistic& a, const Statistic& b);
// The same from the samples, rescaled first (see "Underflow" above).
TTest welch_t(const std::vector<double>& a, const std::vector<double>& b);

// A test of variances: the statistic, its F degrees of freedom and a p-value.
struct VarianceTest {
  double statistic = 0.0;
  double df1 = 0.0, df2 = 0.0;
  double p = 1.0;
};

// The F test that var(a) > var(b): F = s_a^2 / s_b^2 ~ F(n_a - 1, n_b - 1) under equal
// variances, p = P(F >= f) (one-sided). F is +inf when s_b = 0 < s_a (p = 0), and p = 1 when
// both are 0. Needs n >= 2 in each sample (else p = NaN).
VarianceTest f_test_greater(const std::vector<double>& a, const std::vector<double>& b);

// Levene's test of equal variances over k >= 2 groups, in the Brown-Forsythe form (absolute
// deviations from each group's median): W = the one-way ANOVA F of those deviations,
// ~ F(k - 1, N - k); p = P(F >= W) (two-sided in the variances by nature).
VarianceTest levene_test(const std::vector<std::vector<double>>& groups);

// Holm's step-down adjustment (Holm 1979), in the order given: with the p-values sorted
// ascending p_(1) <= ... <= p_(m), adjusted p_(i) = max_{j <= i} min(1, (m - j + 1) p_(j)).
// Rejecting where the adjusted p < alpha controls the family-wise error rate at alpha. NaN
// p-values are left out of the family and stay NaN.
std::vector<double> holm_adjust(const std::vector<double>& p);

}  // namespace experiments

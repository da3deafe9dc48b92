#include "experiments/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>

namespace experiments {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The values divided by their largest magnitude (1 when all are 0): t and F do not change,
// and no square of a tiny value underflows.
std::vector<double> rescaled(const std::vector<double>& v, double scale) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] / scale;
  return out;
}

// The largest |x| (0 for an empty or all-zero sample).
double largest_magnitude(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// The scale to divide by: the largest magnitude, or 1 when it is 0 or not finite.
double scale_of(double m) { return m > 0.0 && std::isfinite(m) ? m : 1.0; }

double sample_variance(const std::vector<double>& v) {
  const Statistic s = summarize(v);
  return s.sd * s.sd;
}

// P(F(d1, d2) >= f).
double f_upper_p(double f, double d1, double d2) {
  if (std::isnan(f)) return kNaN;
  if (f == kInf) return 0.0;
  if (f <= 0.0) return 1.0;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f_distribution<double>(d1, d2), f));
}

}  // namespace

Statistic summarize(const std::vector<double>& values) {
  Statistic s;
  s.n = static_cast<int>(values.size());
  if (s.n == 0) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / s.n;
  if (s.n > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / (s.n - 1));
    s.se = s.sd / std::sqrt(static_cast<double>(s.n));
  }
  return s;
}

nlohmann::json to_json(const Statistic& s) { return {{"mean", s.mean}, {"sd", s.sd}, {"se", s.se}, {"n", s.n}}; }

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double t_upper_p(double t, double df) {
  if (std::isnan(t) || !(df > 0.0)) return kNaN;
  if (t == kInf) return 0.0;
  if (t == -kInf) return 1.0;
  return boost::math::cdf(boost::math::complement(boost::math::students_t_distribution<double>(df), t));
}

double t_critical(double df, double level) {
  if (!(df > 0.0)) return kInf;
  return boost::math::quantile(boost::math::students_t_distribution<double>(df), level);
}

double t_critical_95(int df) { return df < 1 ? kInf : t_critical(df, 0.95); }

TTest paired_t(const std::vector<double>& differences) {
  TTest r;
  r.df = static_cast<double>(differences.size()) - 1.0;
  if (differences.size() < 2) {
    r.p = kNaN;
    return r;
  }
  const Statistic s = summarize(rescaled(differences, scale_of(largest_magnitude(differences))));
  r.t = s.se > 0.0 ? s.mean / s.se : s.mean > 0.0 ? kInf : s.mean < 0.0 ? -kInf : 0.0;
  r.p = t_upper_p(r.t, r.df);
  return r;
}

TTest welch_t(const Statistic& a, const Statistic& b) {
  TTest r;
  if (a.n < 2 || b.n < 2) {
    r.df = 0.0;
    r.p = kNaN;
    return r;
  }
  const double va = a.se * a.se, vb = b.se * b.se, diff = b.mean - a.mean;
  if (va + vb == 0.0) {
    r.t = diff > 0 ? kInf : diff < 0 ? -kInf : 0.0;
    r.df = a.n + b.n - 2.0;
  } else {
    r.t = diff / std::sqrt(va + vb);
    r.df = (va + vb) * (va + vb) / (va * va / (a.n - 1) + vb * vb / (b.n - 1));
  }
  r.p = t_upper_p(r.t, r.df);
  return r;
}

TTest welch_t(const std::vector<double>& a, const std::vector<double>& b) {
  const double scale = scale_of(std::max(largest_magnitude(a), largest_magnitude(b)));
  return welch_t(summarize(rescaled(a, scale)), summarize(rescaled(b, scale)));
}

VarianceTest f_test_greater(const std::vector<double>& a, const std::vector<double>& b) {
  VarianceTest r;
  r.df1 = static_cast<double>(a.size()) - 1.0;
  r.df2 = static_cast<double>(b.size()) - 1.0;
  if (a.size() < 2 || b.size() < 2) {
    r.statistic = kNaN;
    r.p = kNaN;
    return r;
  }
  // Centred first: the spread, not the location, decides the scale.
  const double ma = summarize(a).mean, mb = summarize(b).mean;
  std::vector<double> ca(a), cb(b);
  for (double& x : ca) x -= ma;
  for (double& x : cb) x -= mb;
  const double scale = scale_of(std::max(largest_magnitude(ca), largest_magnitude(cb)));
  const double va = sample_variance(rescaled(ca, scale)), vb = sample_variance(rescaled(cb, scale));
  r.statistic = vb > 0.0 ? va / vb : va > 0.0 ? kInf : kNaN;
  r.p = std::isnan(r.statistic) ? 1.0 : f_upper_p(r.statistic, r.df1, r.df2);
  return r;
}

VarianceTest levene_test(const std::vector<std::vector<double>>& groups) {
  VarianceTest r;
  const std::size_t k = groups.size();
  std::size_t N = 0;
  for (const auto& g : groups) N += g.size();
  r.df1 = static_cast<double>(k) - 1.0;
  r.df2 = static_cast<double>(N) - static_cast<double>(k);
  bool empty = false;
  for (const auto& g : groups) empty = empty || g.empty();
  if (k < 2 || !(r.df2 > 0.0) || empty) {
    r.statistic = kNaN;
    r.p = kNaN;
    return r;
  }
  // z_ij = |x_ij - median_i|, rescaled together.
  std::vector<std::vector<double>> z(k);
  double scale = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const double m = median(groups[i]);
    for (double x : groups[i]) z[i].push_back(std::abs(x - m));
    scale = std::max(scale, largest_magnitude(z[i]));
  }
  scale = scale_of(scale);
  double grand = 0.0;
  std::vector<double> means(k);
  for (std::size_t i = 0; i < k; ++i) {
    for (double& x : z[i]) x /= scale;
    means[i] = summarize(z[i]).mean;
    grand += means[i] * static_cast<double>(z[i].size());
  }
  grand /= static_cast<double>(N);
  double between = 0.0, within = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    between += static_cast<double>(z[i].size()) * (means[i] - grand) * (means[i] - grand);
    for (double x : z[i]) within += (x - means[i]) * (x - means[i]);
  }
  r.statistic = within > 0.0 ? (between / r.df1) / (within / r.df2) : between > 0.0 ? kInf : kNaN;
  r.p = std::isnan(r.statistic) ? 1.0 : f_upper_p(r.statistic, r.df1, r.df2);
  return r;
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isnan(p[i])) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> out(p.size(), kNaN);
  const auto m = static_cast<double>(order.size());
  double running = 0.0;
  for (std::size_t j = 0; j < order.size(); ++j) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(j)) * p[order[j]]));
    out[order[j]] = running;
  }
  return out;
}

}  // namespace experiments

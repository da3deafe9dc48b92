#include "experiments/sweep/claims.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

namespace experiments {

namespace {

// The paper's learner and the baseline, the two references of the claims.
Algorithm poem_algorithm() { return algorithm_named("poem"); }
Algorithm frequency_algorithm() { return algorithm_named("frequency"); }


using Records = std::map<CellKey, CellRecord>;
using Getter = double (*)(const CellMetrics&);

std::string fmt(double x, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << x;
  return s.str();
}

std::string stat_text(const Statistic& s) { return fmt(s.mean) + " +- " + fmt(s.sd, 3) + " (n=" + std::to_string(s.n) + ")"; }

Getter getter_of(const std::string& metric) {
  for (const auto& m : summary_metrics())
    if (metric == m.name) return m.get;
  throw std::invalid_argument("claims: unknown metric \"" + metric + "\"");
}

// The values of a group by repetition (undefined values left out).
std::map<int, double> by_repetition(const Records& records, const GroupKey& g, Getter get) {
  std::map<int, double> out;
  for (const auto& [key, r] : records)
    if (group_of(key) == g)
      if (const double v = get(r.metrics); !std::isnan(v)) out[key.repetition] = v;
  return out;
}

std::vector<double> values_of(const std::map<int, double>& v) {
  std::vector<double> x;
  for (const auto& [rep, value] : v) x.push_back(value);
  return x;
}

Statistic stat_of(const std::map<int, double>& v) { return summarize(values_of(v)); }

// The differences b - a over the repetitions both have.
std::vector<double> paired_differences(const std::map<int, double>& a, const std::map<int, double>& b) {
  std::vector<double> d;
  for (const auto& [rep, vb] : b)
    if (auto it = a.find(rep); it != a.end()) d.push_back(vb - it->second);
  return d;
}

enum class Outcome { better, worse, no_difference, inconclusive };
const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::better: return "better";
    case Outcome::worse: return "worse";
    case Outcome::no_difference: return "no difference";
    case Outcome::inconclusive: return "inconclusive";
  }
  return "?";
}

// The effect-size rule of claims.hpp, for a difference `diff` with statistic t.
struct Judge {
  double expert = 0.0;  // |expert's on-policy value|, 0 when unknown
  ClaimRule rule;
  double threshold(double sd_a, double sd_b) const {
    return rule.effect_fraction * std::max(expert, std::sqrt(0.5 * (sd_a * sd_a + sd_b * sd_b)));
  }
  Outcome operator()(double diff, double t, double thr) const {
    if (std::abs(diff) < thr) return Outcome::no_difference;
    if (diff > 0 && t >= rule.t_threshold) return Outcome::better;
    if (diff < 0 && t <= -rule.t_threshold) return Outcome::worse;
    return Outcome::inconclusive;
  }
};

// A comparison b against a over the same repetitions (paired) or as independent samples, with
// its t and the one-sided p of "b is greater" (statistics.hpp).
struct Comparison {
  Statistic a, b, diff;  // diff: paired differences b - a (paired), else empty
  double mean_diff = 0.0, t = 0.0, p = std::numeric_limits<double>::quiet_NaN(), threshold = 0.0;
  Outcome outcome = Outcome::inconclusive;
  std::string text() const {
    return stat_text(a) + " -> " + stat_text(b) + ": difference " + fmt(mean_diff) + ", t=" + fmt(t, 3) +
           ", p=" + fmt(p, 3) + ", threshold " + fmt(threshold, 3) + ", " + outcome_name(outcome);
  }
};

// Paired t of b - a over the repetitions both have; t is computed on rescaled differences, so
// differences whose squares underflow give their true t, not inf.
Comparison paired(const std::map<int, double>& a, const std::map<int, double>& b, const Judge& judge) {
  Comparison c;
  c.a = stat_of(a);
  c.b = stat_of(b);
  const std::vector<double> d = paired_differences(a, b);
  c.diff = summarize(d);
  c.mean_diff = c.diff.mean;
  const TTest t = paired_t(d);
  c.t = t.t;
  c.p = t.p;
  c.threshold = judge.threshold(c.a.sd, c.b.sd);
  c.outcome = c.diff.n < 2 ? Outcome::inconclusive : judge(c.mean_diff, c.t, c.threshold);
  return c;
}

// Welch's t of mean(b) - mean(a): from the samples when they are at hand (rescaled), else from
// the summaries (a reference policy's row).
Comparison independent(const Statistic& a, const Statistic& b, const Judge& judge,
                       const std::vector<double>* va = nullptr, const std::vector<double>* vb = nullptr) {
  Comparison c;
  c.a = a;
  c.b = b;
  c.mean_diff = b.mean - a.mean;
  const TTest t = va && vb ? welch_t(*va, *vb) : welch_t(a, b);
  c.t = t.t;
  c.p = t.p;
  c.threshold = judge.threshold(a.sd, b.sd);
  c.outcome = a.n < 2 || b.n < 2 ? Outcome::inconclusive : judge(c.mean_diff, c.t, c.threshold);
  return c;
}

Comparison independent(const std::map<int, double>& a, const std::map<int, double>& b, const Judge& judge) {
  const std::vector<double> va = values_of(a), vb = values_of(b);
  return independent(summarize(va), summarize(vb), judge, &va, &vb);
}

// "b has the lower variance": the F test of var(a) > var(b) (one-sided, at ClaimRule::alpha),
// with the gap in standard deviations against the effect threshold; Levene's test (Brown-
// Forsythe, two-sided) is reported beside it.
struct VarianceComparison {
  Statistic a, b;
  VarianceTest f, levene;
  double threshold = 0.0;
  bool lower = false, no_difference = false;
  std::string text() const {
    return "sd " + fmt(a.sd, 3) + " -> " + fmt(b.sd, 3) + " (n=" + std::to_string(a.n) + ", " + std::to_string(b.n) +
           "): F=" + fmt(f.statistic, 3) + ", p=" + fmt(f.p, 3) + "; Levene W=" + fmt(levene.statistic, 3) +
           ", p=" + fmt(levene.p, 3) + "; threshold " + fmt(threshold, 3);
  }
};

VarianceComparison variance_lower(const std::map<int, double>& a, const std::map<int, double>& b, const Judge& judge) {
  VarianceComparison c;
  const std::vector<double> va = values_of(a), vb = values_of(b);
  c.a = summarize(va);
  c.b = summarize(vb);
  c.f = f_test_greater(va, vb);
  c.levene = levene_test({va, vb});
  c.threshold = judge.threshold(c.a.sd, c.b.sd);
  c.no_difference = std::abs(c.a.sd - c.b.sd) < c.threshold;
  c.lower = c.a.sd - c.b.sd >= c.threshold && c.f.p < judge.rule.alpha;
  return c;
}

// What a claim's functions share: the grid found in the records, the metric, the judge.
struct Context {
  const Records& records;
  Getter get;
  std::string metric;
  Judge judge;
  const ReferenceRow* expert = nullptr;
  std::set<double> rhos;
  std::set<int> Ks, Qs, Ms;
  std::set<Algorithm> algorithms;
  std::vector<Algorithm> isem_variants;
  std::vector<int> isem_Ms;  // M > 1 (M = 1 is PoEM by construction)
  // Every combination of the records' extra grid axes (grid_axes.hpp; one empty one without).
  std::vector<AxisValues> combinations{AxisValues{}};

  std::map<int, double> values(const GroupKey& g) const { return by_repetition(records, g, get); }
  // The group of `a` in the cell (rho, K, M, Q, axes): with the axes that apply to `a`.
  GroupKey group(Algorithm a, double rho, int K, int M, int Q, const AxisValues& axes) const {
    return {a, rho, K, M, Q, axes_for(a, axes)};
  }
  // The combinations of the axes that apply to `a` (each once).
  std::vector<AxisValues> combinations_of(Algorithm a) const { return combinations_for(a, combinations); }
  bool has(Algorithm a) const { return algorithms.count(a) != 0; }
};

// Every (iSEM variant, rho, K, Q, M > 1) cell of the records' grid, for the claims that compare
// one iSEM cell with PoEM's.
template <class F>
void for_each_isem_cell(const Context& x, F&& f) {
  for (Algorithm v : x.isem_variants)
    for (const AxisValues& axes : x.combinations_of(v))
      for (double rho : x.rhos)
        for (int K : x.Ks)
          for (int Q : x.Qs)
            for (int M : x.isem_Ms) f(v, rho, K, Q, M, axes);
}

std::string where(double rho, int K, int M, int Q, const AxisValues& axes = {}) {
  return "rho=" + fmt(rho) + " K=" + std::to_string(K) + " M=" + std::to_string(M) + " Q=" + std::to_string(Q) +
         axes_text(axes);
}

ClaimResult make_claim(std::string id, std::string statement, const std::string& metric, std::string rule) {
  ClaimResult c;
  c.id = std::move(id);
  c.statement = std::move(statement);
  c.metric = metric;
  c.rule = std::move(rule);
  return c;
}

Verdict verdict_of(int tested, int held, int no_difference) {
  if (tested == 0) return Verdict::not_tested;
  if (held == tested) return Verdict::held;
  if (no_difference == tested) return Verdict::no_difference;
  if (held == 0) return Verdict::not_held;
  return Verdict::partly;
}

// One comparison of claim c: whether it held by the raw rule, whether it is "no difference",
// its line, and its one-sided p (for Holm; see claims.hpp).
void count(ClaimResult& c, bool held, bool no_difference, const std::string& line, double p) {
  ++c.tested;
  c.held += held;
  c.no_difference += no_difference && !held;
  ClaimComparison k;
  k.detail = c.details.size();
  k.p = p;
  k.held = held;
  k.no_difference = no_difference && !held;
  c.comparisons.push_back(k);
  c.details.push_back(line + (held ? " [held]" : no_difference ? " [no difference]" : " [not held]"));
}

void count(ClaimResult& c, const Comparison& cmp, const std::string& label) {
  count(c, cmp.outcome == Outcome::better, cmp.outcome == Outcome::no_difference, label + ": " + cmp.text(), cmp.p);
}

// The Holm-adjusted verdicts over the claim's comparisons.
void adjust(ClaimResult& c, double alpha) {
  std::vector<double> p;
  for (const auto& k : c.comparisons) p.push_back(k.p);
  const std::vector<double> adjusted = holm_adjust(p);
  c.held_holm = 0;
  for (std::size_t i = 0; i < c.comparisons.size(); ++i) {
    ClaimComparison& k = c.comparisons[i];
    k.p_holm = adjusted[i];
    k.held_holm = k.held && k.p_holm < alpha;
    c.held_holm += k.held_holm;
    c.details[k.detail] += " (Holm p=" + fmt(k.p_holm, 3) + (k.held ? (k.held_holm ? ": held" : ": not held") : "") + ")";
  }
  c.verdict = verdict_of(c.tested, c.held, c.no_difference);
  c.verdict_holm = verdict_of(c.tested, c.held_holm, c.no_difference);
}

// C1: the value rises with K (largest K against smallest), per learner series.
ClaimResult claim_c1(const Context& x) {
  ClaimResult c = make_claim("C1", "the value rises with K, for PoEM and for iSEM", x.metric,
                             "per series (learner, rho, M, Q): the largest K against the smallest, Welch t");
  if (x.Ks.size() < 2) return c;
  const int lo = *x.Ks.begin(), hi = *x.Ks.rbegin();
  for (Algorithm a : x.algorithms) {
    if (!has_nodes(a)) continue;
    for (const AxisValues& axes : x.combinations_of(a))
      for (double rho : x.rhos)
        for (int Q : x.Qs)
          for (int M : (a == poem_algorithm() ? std::set<int>{1} : x.Ms)) {
            const auto v_lo = x.values(x.group(a, rho, lo, M, Q, axes)), v_hi = x.values(x.group(a, rho, hi, M, Q, axes));
            if (v_lo.empty() || v_hi.empty()) continue;
            count(c, independent(v_lo, v_hi, x.judge),
                  std::string(algorithm_name(a)) + " rho=" + fmt(rho) + " M=" + std::to_string(M) + " Q=" +
                      std::to_string(Q) + axes_text(axes) + " K " + std::to_string(lo) + " -> " + std::to_string(hi));
          }
  }
  return c;
}

// C2: iSEM beats PoEM at the same K (paired: same datasets and first sample).
ClaimResult claim_c2(const Context& x) {
  ClaimResult c = make_claim("C2", "at the same K, iSEM is better than PoEM", x.metric,
                             "per iSEM variant and cell (rho, K, Q, M > 1): paired difference iSEM - PoEM over "
                             "repetitions");
  if (!x.has(poem_algorithm())) return c;
  for_each_isem_cell(x, [&](Algorithm v, double rho, int K, int Q, int M, const AxisValues& axes) {
    const auto cmp = paired(x.values(x.group(poem_algorithm(), rho, K, 1, Q, axes)), x.values(x.group(v, rho, K, M, Q, axes)),
                            x.judge);
    if (cmp.diff.n > 0) count(c, cmp, std::string(algorithm_name(v)) + " " + where(rho, K, M, Q, axes));
  });
  return c;
}

// C3: as M grows, iSEM's mean rises and its spread shrinks.
ClaimResult claim_c3(const Context& x) {
  ClaimResult c = make_claim("C3", "as M grows, iSEM's mean rises and its spread shrinks", x.metric,
                             "per iSEM variant and (rho, K, Q): the largest M against the smallest, the mean rises "
                             "(Welch t) and the variance is lower (F test, one-sided, and the sd gap at least the "
                             "threshold); p = the larger of the two");
  if (x.Ms.size() < 2) return c;
  const int lo = *x.Ms.begin(), hi = *x.Ms.rbegin();
  for (Algorithm v : x.isem_variants)
    for (const AxisValues& axes : x.combinations_of(v))
      for (double rho : x.rhos)
        for (int K : x.Ks)
          for (int Q : x.Qs) {
            const auto v_lo = x.values(x.group(v, rho, K, lo, Q, axes)), v_hi = x.values(x.group(v, rho, K, hi, Q, axes));
            if (v_lo.empty() || v_hi.empty()) continue;
            const Comparison cmp = independent(v_lo, v_hi, x.judge);
            const VarianceComparison var = variance_lower(v_lo, v_hi, x.judge);
            count(c, cmp.outcome == Outcome::better && var.lower, cmp.outcome == Outcome::no_difference,
                  std::string(algorithm_name(v)) + " rho=" + fmt(rho) + " K=" + std::to_string(K) + " Q=" +
                      std::to_string(Q) + axes_text(axes) + " M " + std::to_string(lo) + " -> " + std::to_string(hi) +
                      ": " + cmp.text() + "; " + var.text() + (var.lower ? ", spread shrinks" : ", spread does not shrink"),
                  std::max(cmp.p, var.f.p));
          }
  return c;
}

// C4: iSEM beats PoEM at every |Q|, and the gap narrows as |Q| grows: the narrowing is the
// paired difference, over repetitions, of the gap at the smallest Q minus the gap at the largest.
ClaimResult claim_c4(const Context& x) {
  ClaimResult c = make_claim("C4", "at each |Q_n| iSEM is better than PoEM, and the gap narrows as |Q_n| grows",
                             x.metric,
                             "per iSEM variant and (rho, K, M > 1): iSEM - PoEM better (paired) at every Q, and the "
                             "gap narrows: gap(smallest Q) - gap(largest Q), paired over repetitions, better; p = the "
                             "largest of these tests' p");
  if (!x.has(poem_algorithm()) || x.Qs.size() < 2) return c;
  for (Algorithm v : x.isem_variants)
    for (const AxisValues& axes : x.combinations_of(v))
    for (double rho : x.rhos)
      for (int K : x.Ks)
        for (int M : x.isem_Ms) {
          bool all_better = true, all_same = true;
          double p = 0.0;
          std::vector<std::map<int, double>> gaps;  // per Q, by repetition
          for (int Q : x.Qs) {
            const auto po = x.values(x.group(poem_algorithm(), rho, K, 1, Q, axes)),
                       is = x.values(x.group(v, rho, K, M, Q, axes));
            const auto cmp = paired(po, is, x.judge);
            if (cmp.diff.n == 0) continue;
            all_better = all_better && cmp.outcome == Outcome::better;
            all_same = all_same && cmp.outcome == Outcome::no_difference;
            p = std::max(p, cmp.p);
            std::map<int, double> g;
            for (const auto& [rep, vi] : is)
              if (auto it = po.find(rep); it != po.end()) g[rep] = vi - it->second;
            gaps.push_back(std::move(g));
            c.details.push_back(std::string(algorithm_name(v)) + " " + where(rho, K, M, Q, axes) + ": " + cmp.text());
          }
          if (gaps.size() != x.Qs.size()) continue;
          // paired(a, b) tests b - a: here gap(lo) - gap(hi), "the gap at the largest Q is smaller".
          const Comparison narrowing = paired(gaps.back(), gaps.front(), x.judge);
          const bool narrows = narrowing.outcome == Outcome::better;
          p = std::max(p, narrowing.p);
          count(c, all_better && narrows, all_same,
                std::string(algorithm_name(v)) + " rho=" + fmt(rho) + " K=" + std::to_string(K) + " M=" +
                    std::to_string(M) + axes_text(axes) + ": gap " + fmt(narrowing.b.mean) + " at Q=" + std::to_string(*x.Qs.begin()) +
                    ", " + fmt(narrowing.a.mean) + " at Q=" + std::to_string(*x.Qs.rbegin()) + "; narrowing " +
                    fmt(narrowing.mean_diff) + ", paired t=" + fmt(narrowing.t, 3) + ", p=" + fmt(narrowing.p, 3) +
                    ", threshold " + fmt(narrowing.threshold, 3) + (narrows ? " (narrows)" : " (does not narrow)"),
                p);
        }
  return c;
}

// C5: iSEM's variance is lower than PoEM's: the F test of var(PoEM) > var(iSEM).
ClaimResult claim_c5(const Context& x) {
  ClaimResult c = make_claim("C5", "iSEM's variance is lower than PoEM's", x.metric,
                             "per iSEM variant and cell (rho, K, Q, M > 1): F test of var(PoEM) > var(iSEM) over "
                             "repetitions, one-sided at alpha, and iSEM's standard deviation below PoEM's by at least "
                             "the threshold (both within it: no difference); Levene's test (Brown-Forsythe) beside it");
  if (!x.has(poem_algorithm())) return c;
  for_each_isem_cell(x, [&](Algorithm v, double rho, int K, int Q, int M, const AxisValues& axes) {
    const auto is = x.values(x.group(v, rho, K, M, Q, axes)), po = x.values(x.group(poem_algorithm(), rho, K, 1, Q, axes));
    if (is.size() < 2 || po.size() < 2) return;
    const VarianceComparison var = variance_lower(po, is, x.judge);
    count(c, var.lower, var.no_difference,
          std::string(algorithm_name(v)) + " " + where(rho, K, M, Q, axes) + ": PoEM -> iSEM " + var.text(), var.f.p);
  });
  return c;
}

// Every learner against the frequency baseline learned from the same D_train (paired).
// With `only`, one learner's claim ("frequency/awr"), else every learner's together.
ClaimResult claim_frequency(const Context& x, std::optional<Algorithm> only = std::nullopt) {
  ClaimResult c = make_claim(only ? "frequency/" + std::string(algorithm_name(*only)) : std::string("frequency"),
                             (only ? learner_label(*only) : std::string("a learned controller")) +
                                 " beats the frequency baseline (most frequent macro-action per observation in D_train)",
                             x.metric, "per learner group: paired difference learner - frequency over repetitions");
  if (!x.has(frequency_algorithm())) return c;
  std::set<GroupKey> groups;
  for (const auto& [key, r] : x.records)
    if (key.algorithm != frequency_algorithm() && (!only || key.algorithm == *only)) groups.insert(group_of(key));
  for (const auto& g : groups) {
    const auto cmp = paired(x.values(x.group(frequency_algorithm(), g.rho, g.K, 1, 1, g.axes)), x.values(g), x.judge);
    if (cmp.diff.n == 0) continue;
    count(c, cmp, std::string(algorithm_name(g.algorithm)) + " " + where(g.rho, g.K, g.M, g.Q, g.axes));
  }
  return c;
}

// Every learner against the hand-coded expert; only on the on-policy value (the expert has no
// off-policy estimate: it is not in the data's support).
ClaimResult claim_expert(const Context& x, std::optional<Algorithm> only = std::nullopt) {
  ClaimResult c = make_claim(only ? "expert/" + std::string(algorithm_name(*only)) : std::string("expert"),
                             (only ? learner_label(*only) : std::string("a learned controller")) +
                                 " improves on the hand-coded expert (PoEM's paper)",
                             x.metric,
                             "per group: Welch t of the learner's mean over repetitions against the expert's "
                             "on-policy mean");
  if (!x.expert || x.metric != "onpolicy_value") return c;
  std::set<GroupKey> groups;
  for (const auto& [key, r] : x.records)
    if (!only || key.algorithm == *only) groups.insert(group_of(key));
  for (const auto& g : groups) {
    const Statistic s = stat_of(x.values(g));
    if (s.n == 0) continue;
    count(c, independent(x.expert->onpolicy_value, s, x.judge),
          std::string(algorithm_name(g.algorithm)) + " " + where(g.rho, g.K, g.M, g.Q, g.axes));
  }
  return c;
}

Context make_context(const Records& records, const std::vector<ReferenceRow>& references, const std::string& metric,
                     const ClaimRule& rule) {
  Context x{records, getter_of(metric), metric, Judge{0.0, rule}, nullptr, {}, {}, {}, {}, {}, {}, {}, {}};
  for (const auto& r : references)
    if (r.policy == "expert") x.expert = &r;
  if (x.expert) x.judge.expert = std::abs(x.expert->onpolicy_value.mean);
  for (const auto& [k, r] : records) {
    x.algorithms.insert(k.algorithm);
    if (!has_nodes(k.algorithm)) continue;
    x.rhos.insert(k.rho);
    x.Ks.insert(k.K);
    x.Qs.insert(k.Q);
    if (is_isem(k.algorithm)) x.Ms.insert(k.M);
  }
  for (Algorithm a : x.algorithms)
    if (is_isem(a)) x.isem_variants.push_back(a);
  for (int m : x.Ms)
    if (m > 1) x.isem_Ms.push_back(m);
  std::vector<AxisValues> present;
  for (const auto& [k, r] : records) present.push_back(k.axes);
  x.combinations = combinations_in(present);
  return x;
}

}  // namespace

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::held: return "held";
    case Verdict::partly: return "partly";
    case Verdict::no_difference: return "no difference";
    case Verdict::not_held: return "did not hold";
    case Verdict::not_tested: return "not tested";
  }
  return "?";
}

std::vector<ClaimResult> evaluate_claims(const Records& records, const std::vector<ReferenceRow>& references,
                                         const std::string& metric, const ClaimRule& rule) {
  const Context x = make_context(records, references, metric, rule);
  std::vector<ClaimResult> out;
  std::vector<std::function<ClaimResult(const Context&)>> claims{
      claim_c1, claim_c2, claim_c3, claim_c4, claim_c5, [](const Context& c) { return claim_frequency(c); },
      [](const Context& c) { return claim_expert(c); }};
  // "beats the frequency baseline" and "beats the expert" for every learner on its own.
  for (Algorithm a : x.algorithms) {
    if (a != frequency_algorithm()) claims.push_back([a](const Context& c) { return claim_frequency(c, a); });
    claims.push_back([a](const Context& c) { return claim_expert(c, a); });
  }
  for (const auto& claim : claims) {
    ClaimResult c = claim(x);
    c.rule += " (comparison: better when difference >= " + fmt(rule.effect_fraction, 2) +
              " x max(|expert value|, pooled sd) and t >= " + fmt(rule.t_threshold, 2) +
              "; no difference when below that threshold; Holm: a better comparison stays better when its "
              "Holm-adjusted one-sided p over this claim's " + std::to_string(c.tested) + " comparisons is below " +
              fmt(rule.alpha, 2) + ")";
    adjust(c, rule.alpha);
    out.push_back(std::move(c));
  }
  return out;
}

std::string head_to_head_markdown(const Records& records, const std::vector<ReferenceRow>& references,
                                  const std::string& metric, const ClaimRule& rule) {
  const Context x = make_context(records, references, metric, rule);
  std::ostringstream out;
  out << "| rho | K | M | Q | A | B | mean A | mean B | B - A (paired) | t | effect size d | threshold | verdict |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto name = [](const GroupKey& g) { return std::string(algorithm_name(g.algorithm)) + axes_text(g.axes); };
  for (double rho : x.rhos)
    for (int K : x.Ks)
      for (int Q : x.Qs)
        for (int M : x.Ms.empty() ? std::set<int>{1} : x.Ms) {
        // Within a cell (rho, K, Q, M), a pair of groups is shown once: a learner that does not
        // read an extra axis is the same group in each of its values.
        std::set<std::pair<GroupKey, GroupKey>> shown;
        std::set<GroupKey> shown_expert;
        for (const AxisValues& axes : x.combinations) {
          // The learners of this cell: PoEM (M = 1), the iSEM variants at M, and the baseline.
          std::vector<GroupKey> learners;
          for (Algorithm a : x.algorithms) {
            const GroupKey g = a == frequency_algorithm() ? x.group(a, rho, K, 1, 1, axes)
                               : a == poem_algorithm()    ? x.group(a, rho, K, 1, Q, axes)
                                                         : x.group(a, rho, K, M, Q, axes);
            if (!x.values(g).empty()) learners.push_back(g);
          }
          if (learners.size() < 2) continue;
          for (std::size_t i = 0; i < learners.size(); ++i)
            for (std::size_t j = i + 1; j < learners.size(); ++j) {
              if (!shown.insert({learners[i], learners[j]}).second) continue;
              const auto cmp = paired(x.values(learners[i]), x.values(learners[j]), x.judge);
              if (cmp.diff.n < 2) continue;
              const double d = cmp.diff.sd > 0 ? cmp.diff.mean / cmp.diff.sd : 0.0;
              out << "| " << fmt(rho) << " | " << K << " | " << M << " | " << Q << " | "
                  << name(learners[i]) << " | " << name(learners[j]) << " | "
                  << fmt(cmp.a.mean) << " | " << fmt(cmp.b.mean) << " | " << fmt(cmp.mean_diff) << " +- "
                  << fmt(cmp.diff.se, 3) << " | " << fmt(cmp.t, 3) << " | " << fmt(d, 3) << " | " << fmt(cmp.threshold, 3)
                  << " | B " << outcome_name(cmp.outcome) << " |\n";
            }
          if (x.expert && metric == "onpolicy_value")
            for (const auto& g : learners) {
              if (!shown_expert.insert(g).second) continue;
              const auto cmp = independent(x.expert->onpolicy_value, stat_of(x.values(g)), x.judge);
              out << "| " << fmt(rho) << " | " << K << " | " << M << " | " << Q << " | expert | "
                  << name(g) << " | " << fmt(cmp.a.mean) << " | " << fmt(cmp.b.mean) << " | "
                  << fmt(cmp.mean_diff) << " (Welch) | " << fmt(cmp.t, 3) << " | | " << fmt(cmp.threshold, 3) << " | B "
                  << outcome_name(cmp.outcome) << " |\n";
            }
        }
        }
  return out.str();
}

namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json comparisons_json(const ClaimResult& c) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& k : c.comparisons)
    out.push_back({{"detail", k.detail},
                   {"p", number_or_null(k.p)},
                   {"p_holm", number_or_null(k.p_holm)},
                   {"held", k.held},
                   {"held_holm", k.held_holm},
                   {"no_difference", k.no_difference}});
  return out;
}

}  // namespace

nlohmann::json claims_json(const std::vector<ClaimResult>& claims) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : claims)
    out.push_back({{"id", c.id},
                   {"statement", c.statement},
                   {"metric", c.metric},
                   {"rule", c.rule},
                   {"verdict", verdict_name(c.verdict)},
                   {"tested", c.tested},
                   {"held", c.held},
                   {"no_difference", c.no_difference},
                   {"verdict_holm", verdict_name(c.verdict_holm)},
                   {"held_holm", c.held_holm},
                   {"comparisons", comparisons_json(c)},
                   {"details", c.details}});
  return out;
}

std::string claims_markdown(const std::vector<ClaimResult>& claims) {
  // One row per claim, one column per metric, in the order they come.
  std::vector<std::string> metrics, ids;
  std::map<std::pair<std::string, std::string>, const ClaimResult*> at;
  std::map<std::string, std::string> statement;
  for (const auto& c : claims) {
    if (std::find(metrics.begin(), metrics.end(), c.metric) == metrics.end()) metrics.push_back(c.metric);
    if (std::find(ids.begin(), ids.end(), c.id) == ids.end()) ids.push_back(c.id);
    at[{c.id, c.metric}] = &c;
    statement[c.id] = c.statement;
  }
  std::ostringstream out;
  out << "| claim | statement |";
  for (const auto& m : metrics) out << " " << m << " |";
  out << "\n|---|---|";
  for (std::size_t i = 0; i < metrics.size(); ++i) out << "---|";
  out << "\n";
  for (const auto& id : ids) {
    out << "| " << id << " | " << statement[id] << " |";
    for (const auto& m : metrics) {
      const auto it = at.find({id, m});
      if (it == at.end()) {
        out << " |";
        continue;
      }
      const ClaimResult& c = *it->second;
      out << " " << verdict_name(c.verdict) << " (" << c.held << "/" << c.tested;
      if (c.no_difference) out << ", " << c.no_difference << " no difference";
      out << "; Holm: " << verdict_name(c.verdict_holm) << " " << c.held_holm << "/" << c.tested << ") |";
    }
    out << "\n";
  }
  out << "\n";
  for (const auto& c : claims) {
    out << "### " << c.id << " on " << c.metric << ": " << c.statement << "\n\nRule: " << c.rule << ".\n\n";
    for (const auto& d : c.details) out << "- " << d << "\n";
    out << "\n";
  }
  return out.str();
}

}  // namespace experiments

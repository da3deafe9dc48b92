#include "experiments/sweep/claims.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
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

Statistic stat_of(const std::map<int, double>& v) {
  std::vector<double> x;
  for (const auto& [rep, value] : v) x.push_back(value);
  return summarize(x);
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

// A comparison b against a over the same repetitions (paired) or as independent samples.
struct Comparison {
  Statistic a, b, diff;  // diff: paired differences b - a (paired), else empty
  double mean_diff = 0.0, t = 0.0, threshold = 0.0;
  Outcome outcome = Outcome::inconclusive;
  std::string text() const {
    return stat_text(a) + " -> " + stat_text(b) + ": difference " + fmt(mean_diff) + ", t=" + fmt(t, 3) +
           ", threshold " + fmt(threshold, 3) + ", " + outcome_name(outcome);
  }
};

Comparison paired(const std::map<int, double>& a, const std::map<int, double>& b, const Judge& judge) {
  Comparison c;
  c.a = stat_of(a);
  c.b = stat_of(b);
  std::vector<double> d;
  for (const auto& [rep, vb] : b)
    if (auto it = a.find(rep); it != a.end()) d.push_back(vb - it->second);
  c.diff = summarize(d);
  c.mean_diff = c.diff.mean;
  c.t = c.diff.n < 2 ? 0.0 : c.diff.se > 0.0 ? c.diff.mean / c.diff.se : c.diff.mean > 0 ? INFINITY : c.diff.mean < 0 ? -INFINITY : 0.0;
  c.threshold = judge.threshold(c.a.sd, c.b.sd);
  c.outcome = c.diff.n < 2 ? Outcome::inconclusive : judge(c.mean_diff, c.t, c.threshold);
  return c;
}

Comparison independent(const Statistic& a, const Statistic& b, const Judge& judge) {
  Comparison c;
  c.a = a;
  c.b = b;
  c.mean_diff = b.mean - a.mean;
  c.t = welch_t(a, b);
  c.threshold = judge.threshold(a.sd, b.sd);
  c.outcome = a.n < 2 || b.n < 2 ? Outcome::inconclusive : judge(c.mean_diff, c.t, c.threshold);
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

  std::map<int, double> values(const GroupKey& g) const { return by_repetition(records, g, get); }
  bool has(Algorithm a) const { return algorithms.count(a) != 0; }
};

// Every (iSEM variant, rho, K, Q, M > 1) cell of the records' grid, for the claims that compare
// one iSEM cell with PoEM's.
template <class F>
void for_each_isem_cell(const Context& x, F&& f) {
  for (Algorithm v : x.isem_variants)
    for (double rho : x.rhos)
      for (int K : x.Ks)
        for (int Q : x.Qs)
          for (int M : x.isem_Ms) f(v, rho, K, Q, M);
}

std::string where(double rho, int K, int M, int Q) {
  return "rho=" + fmt(rho) + " K=" + std::to_string(K) + " M=" + std::to_string(M) + " Q=" + std::to_string(Q);
}

Verdict verdict_of(const ClaimResult& c) {
  if (c.tested == 0) return Verdict::not_tested;
  if (c.held == c.tested) return Verdict::held;
  if (c.no_difference == c.tested) return Verdict::no_difference;
  if (c.held == 0) return Verdict::not_held;
  return Verdict::partly;
}

void count(ClaimResult& c, bool held, bool no_difference, const std::string& line) {
  ++c.tested;
  c.held += held;
  c.no_difference += no_difference && !held;
  c.details.push_back(line + (held ? " [held]" : no_difference ? " [no difference]" : " [not held]"));
}

void count(ClaimResult& c, const Comparison& cmp, const std::string& label) {
  count(c, cmp.outcome == Outcome::better, cmp.outcome == Outcome::no_difference, label + ": " + cmp.text());
}

// C1: the value rises with K (largest K against smallest), per learner series.
ClaimResult claim_c1(const Context& x) {
  ClaimResult c{"C1", "the value rises with K, for PoEM and for iSEM", x.metric,
                "per series (learner, rho, M, Q): the largest K against the smallest, Welch t", {}, 0, 0, 0, {}};
  if (x.Ks.size() < 2) return c;
  const int lo = *x.Ks.begin(), hi = *x.Ks.rbegin();
  for (Algorithm a : x.algorithms) {
    if (!has_nodes(a)) continue;
    for (double rho : x.rhos)
      for (int Q : x.Qs)
        for (int M : (a == poem_algorithm() ? std::set<int>{1} : x.Ms)) {
          const Statistic s_lo = stat_of(x.values({a, rho, lo, M, Q})), s_hi = stat_of(x.values({a, rho, hi, M, Q}));
          if (s_lo.n == 0 || s_hi.n == 0) continue;
          count(c, independent(s_lo, s_hi, x.judge),
                std::string(algorithm_name(a)) + " rho=" + fmt(rho) + " M=" + std::to_string(M) + " Q=" +
                    std::to_string(Q) + " K " + std::to_string(lo) + " -> " + std::to_string(hi));
        }
  }
  return c;
}

// C2: iSEM beats PoEM at the same K (paired: same datasets and first sample).
ClaimResult claim_c2(const Context& x) {
  ClaimResult c{"C2", "at the same K, iSEM is better than PoEM", x.metric,
                "per iSEM variant and cell (rho, K, Q, M > 1): paired difference iSEM - PoEM over repetitions", {},
                0, 0, 0, {}};
  if (!x.has(poem_algorithm())) return c;
  for_each_isem_cell(x, [&](Algorithm v, double rho, int K, int Q, int M) {
    const auto cmp = paired(x.values({poem_algorithm(), rho, K, 1, Q}), x.values({v, rho, K, M, Q}), x.judge);
    if (cmp.diff.n > 0) count(c, cmp, std::string(algorithm_name(v)) + " " + where(rho, K, M, Q));
  });
  return c;
}

// C3: as M grows, iSEM's mean rises and its spread shrinks.
ClaimResult claim_c3(const Context& x) {
  ClaimResult c{"C3", "as M grows, iSEM's mean rises and its spread shrinks", x.metric,
                "per iSEM variant and (rho, K, Q): the largest M against the smallest, the mean rises (Welch t) and "
                "the standard deviation is smaller",
                {}, 0, 0, 0, {}};
  if (x.Ms.size() < 2) return c;
  const int lo = *x.Ms.begin(), hi = *x.Ms.rbegin();
  for (Algorithm v : x.isem_variants)
    for (double rho : x.rhos)
      for (int K : x.Ks)
        for (int Q : x.Qs) {
          const Statistic s_lo = stat_of(x.values({v, rho, K, lo, Q})), s_hi = stat_of(x.values({v, rho, K, hi, Q}));
          if (s_lo.n == 0 || s_hi.n == 0) continue;
          const Comparison cmp = independent(s_lo, s_hi, x.judge);
          const bool shrinks = s_hi.sd < s_lo.sd;
          count(c, cmp.outcome == Outcome::better && shrinks, cmp.outcome == Outcome::no_difference,
                std::string(algorithm_name(v)) + " rho=" + fmt(rho) + " K=" + std::to_string(K) + " Q=" +
                    std::to_string(Q) + " M " + std::to_string(lo) + " -> " + std::to_string(hi) + ": " + cmp.text() +
                    (shrinks ? ", spread shrinks" : ", spread does not shrink"));
        }
  return c;
}

// C4: iSEM beats PoEM at every |Q|, and the gap narrows as |Q| grows.
ClaimResult claim_c4(const Context& x) {
  ClaimResult c{"C4", "at each |Q_n| iSEM is better than PoEM, and the gap narrows as |Q_n| grows", x.metric,
                "per iSEM variant and (rho, K, M > 1): iSEM - PoEM better (paired) at every Q, and the mean gap at "
                "the largest Q below that at the smallest",
                {}, 0, 0, 0, {}};
  if (!x.has(poem_algorithm()) || x.Qs.size() < 2) return c;
  for (Algorithm v : x.isem_variants)
    for (double rho : x.rhos)
      for (int K : x.Ks)
        for (int M : x.isem_Ms) {
          bool all_better = true, all_same = true;
          std::vector<double> gaps;
          for (int Q : x.Qs) {
            const auto cmp = paired(x.values({poem_algorithm(), rho, K, 1, Q}), x.values({v, rho, K, M, Q}), x.judge);
            if (cmp.diff.n == 0) continue;
            all_better = all_better && cmp.outcome == Outcome::better;
            all_same = all_same && cmp.outcome == Outcome::no_difference;
            gaps.push_back(cmp.mean_diff);
            c.details.push_back(std::string(algorithm_name(v)) + " " + where(rho, K, M, Q) + ": " + cmp.text());
          }
          if (gaps.size() != x.Qs.size()) continue;
          const bool narrows = gaps.back() < gaps.front();
          count(c, all_better && narrows, all_same,
                std::string(algorithm_name(v)) + " rho=" + fmt(rho) + " K=" + std::to_string(K) + " M=" +
                    std::to_string(M) + ": gap " + fmt(gaps.front()) + " at Q=" + std::to_string(*x.Qs.begin()) +
                    ", " + fmt(gaps.back()) + " at Q=" + std::to_string(*x.Qs.rbegin()) +
                    (narrows ? " (narrows)" : " (does not narrow)"));
        }
  return c;
}

// C5: iSEM's variance is lower than PoEM's (a point comparison of standard deviations).
ClaimResult claim_c5(const Context& x) {
  ClaimResult c{"C5", "iSEM's variance is lower than PoEM's", x.metric,
                "per iSEM variant and cell (rho, K, Q, M > 1): iSEM's standard deviation over repetitions is below "
                "PoEM's by at least the threshold (both below it: no difference)",
                {}, 0, 0, 0, {}};
  if (!x.has(poem_algorithm())) return c;
  for_each_isem_cell(x, [&](Algorithm v, double rho, int K, int Q, int M) {
    const Statistic is = stat_of(x.values({v, rho, K, M, Q})), po = stat_of(x.values({poem_algorithm(), rho, K, 1, Q}));
    if (is.n < 2 || po.n < 2) return;
    const double thr = x.judge.threshold(is.sd, po.sd);
    count(c, po.sd - is.sd >= thr, std::abs(po.sd - is.sd) < thr,
          std::string(algorithm_name(v)) + " " + where(rho, K, M, Q) + ": sd iSEM " + fmt(is.sd, 3) + " vs PoEM " +
              fmt(po.sd, 3) + ", threshold " + fmt(thr, 3));
  });
  return c;
}

// Every learner against the frequency baseline learned from the same D_train (paired).
ClaimResult claim_frequency(const Context& x) {
  ClaimResult c{"frequency", "a learned controller beats the frequency baseline (most frequent macro-action per "
                "observation in D_train)",
                x.metric, "per learner group: paired difference learner - frequency over repetitions", {}, 0, 0, 0, {}};
  if (!x.has(frequency_algorithm())) return c;
  std::set<GroupKey> groups;
  for (const auto& [key, r] : x.records)
    if (has_nodes(key.algorithm)) groups.insert(group_of(key));
  for (const auto& g : groups) {
    const auto cmp = paired(x.values({frequency_algorithm(), g.rho, g.K, 1, 1}), x.values(g), x.judge);
    if (cmp.diff.n == 0) continue;
    count(c, cmp, std::string(algorithm_name(g.algorithm)) + " " + where(g.rho, g.K, g.M, g.Q));
  }
  return c;
}

// Every learner against the hand-coded expert; only on the on-policy value (the expert has no
// off-policy estimate: it is not in the data's support).
ClaimResult claim_expert(const Context& x) {
  ClaimResult c{"expert", "a learned controller improves on the hand-coded expert (PoEM's paper)", x.metric,
                "per group: Welch t of the learner's mean over repetitions against the expert's on-policy mean", {},
                0, 0, 0, {}};
  if (!x.expert || x.metric != "onpolicy_value") return c;
  std::set<GroupKey> groups;
  for (const auto& [key, r] : x.records) groups.insert(group_of(key));
  for (const auto& g : groups) {
    const Statistic s = stat_of(x.values(g));
    if (s.n == 0) continue;
    count(c, independent(x.expert->onpolicy_value, s, x.judge),
          std::string(algorithm_name(g.algorithm)) + " " + where(g.rho, g.K, g.M, g.Q));
  }
  return c;
}

Context make_context(const Records& records, const std::vector<ReferenceRow>& references, const std::string& metric,
                     const ClaimRule& rule) {
  Context x{records, getter_of(metric), metric, Judge{0.0, rule}, nullptr, {}, {}, {}, {}, {}, {}, {}};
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

double welch_t(const Statistic& a, const Statistic& b) {
  const double se2 = a.se * a.se + b.se * b.se;
  const double diff = b.mean - a.mean;
  if (se2 == 0.0) return diff > 0 ? INFINITY : diff < 0 ? -INFINITY : 0.0;
  return diff / std::sqrt(se2);
}

std::vector<ClaimResult> evaluate_claims(const Records& records, const std::vector<ReferenceRow>& references,
                                         const std::string& metric, const ClaimRule& rule) {
  const Context x = make_context(records, references, metric, rule);
  std::vector<ClaimResult> out;
  for (auto claim : {claim_c1, claim_c2, claim_c3, claim_c4, claim_c5, claim_frequency, claim_expert}) {
    ClaimResult c = claim(x);
    c.rule += " (comparison: better when difference >= " + fmt(rule.effect_fraction, 2) +
              " x max(|expert value|, pooled sd) and t >= " + fmt(rule.t_threshold, 2) +
              "; no difference when below that threshold)";
    c.verdict = verdict_of(c);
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
  for (double rho : x.rhos)
    for (int K : x.Ks)
      for (int Q : x.Qs)
        for (int M : x.Ms.empty() ? std::set<int>{1} : x.Ms) {
          // The learners of this cell: PoEM (M = 1), the iSEM variants at M, and the baseline.
          std::vector<GroupKey> learners;
          for (Algorithm a : x.algorithms) {
            const GroupKey g = a == frequency_algorithm() ? GroupKey{a, rho, K, 1, 1}
                               : a == poem_algorithm()    ? GroupKey{a, rho, K, 1, Q}
                                                         : GroupKey{a, rho, K, M, Q};
            if (!x.values(g).empty()) learners.push_back(g);
          }
          if (learners.size() < 2) continue;
          for (std::size_t i = 0; i < learners.size(); ++i)
            for (std::size_t j = i + 1; j < learners.size(); ++j) {
              const auto cmp = paired(x.values(learners[i]), x.values(learners[j]), x.judge);
              if (cmp.diff.n < 2) continue;
              const double d = cmp.diff.sd > 0 ? cmp.diff.mean / cmp.diff.sd : 0.0;
              out << "| " << fmt(rho) << " | " << K << " | " << M << " | " << Q << " | "
                  << algorithm_name(learners[i].algorithm) << " | " << algorithm_name(learners[j].algorithm) << " | "
                  << fmt(cmp.a.mean) << " | " << fmt(cmp.b.mean) << " | " << fmt(cmp.mean_diff) << " +- "
                  << fmt(cmp.diff.se, 3) << " | " << fmt(cmp.t, 3) << " | " << fmt(d, 3) << " | " << fmt(cmp.threshold, 3)
                  << " | B " << outcome_name(cmp.outcome) << " |\n";
            }
          if (x.expert && metric == "onpolicy_value")
            for (const auto& g : learners) {
              const auto cmp = independent(x.expert->onpolicy_value, stat_of(x.values(g)), x.judge);
              out << "| " << fmt(rho) << " | " << K << " | " << M << " | " << Q << " | expert | "
                  << algorithm_name(g.algorithm) << " | " << fmt(cmp.a.mean) << " | " << fmt(cmp.b.mean) << " | "
                  << fmt(cmp.mean_diff) << " (Welch) | " << fmt(cmp.t, 3) << " | | " << fmt(cmp.threshold, 3) << " | B "
                  << outcome_name(cmp.outcome) << " |\n";
            }
        }
  return out.str();
}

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
      out << ") |";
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

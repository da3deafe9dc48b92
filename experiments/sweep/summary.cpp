#include "experiments/sweep/summary.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>
#include <tuple>

namespace experiments {

namespace {

// One-sided threshold on t statistics: about p < 0.05 for n >= 5 repetitions.
constexpr double kT = 2.0;

std::string fmt(double x, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << x;
  return s.str();
}

std::string stat_text(const Statistic& s) { return fmt(s.mean) + " +- " + fmt(s.sd, 3) + " (n=" + std::to_string(s.n) + ")"; }

Verdict verdict_of(int tested, int held) {
  if (tested == 0) return Verdict::not_tested;
  if (held == tested) return Verdict::held;
  if (held == 0) return Verdict::not_held;
  return Verdict::partly;
}

std::vector<double> values_of(const std::map<CellKey, CellRecord>& records, const GroupKey& g) {
  std::vector<double> v;
  for (const auto& [key, r] : records)
    if (group_of(key) == g) v.push_back(r.metrics.test_value);
  return v;
}

// Paired differences isem - poem over repetitions present in both.
std::vector<double> paired_differences(const std::map<CellKey, CellRecord>& records, const GroupKey& isem,
                                       const GroupKey& poem) {
  std::map<int, double> poem_by_rep;
  for (const auto& [key, r] : records)
    if (group_of(key) == poem) poem_by_rep[key.repetition] = r.metrics.test_value;
  std::vector<double> d;
  for (const auto& [key, r] : records)
    if (group_of(key) == isem && poem_by_rep.count(key.repetition))
      d.push_back(r.metrics.test_value - poem_by_rep[key.repetition]);
  return d;
}

bool significantly_positive(const Statistic& d) {
  if (d.n < 2) return false;
  if (d.se == 0.0) return d.mean > 0.0;
  return d.mean / d.se >= kT;
}

}  // namespace

bool operator<(const GroupKey& a, const GroupKey& b) {
  return std::tie(a.rho, a.K, a.Q, a.M, a.algorithm) < std::tie(b.rho, b.K, b.Q, b.M, b.algorithm);
}

GroupKey group_of(const CellKey& k) { return {k.algorithm, k.rho, k.K, k.M, k.Q}; }

std::vector<SummaryRow> summarize_records(const std::map<CellKey, CellRecord>& records) {
  std::map<GroupKey, std::vector<const CellMetrics*>> groups;
  for (const auto& [key, r] : records) groups[group_of(key)].push_back(&r.metrics);
  std::vector<SummaryRow> rows;
  for (const auto& [g, members] : groups) {
    SummaryRow row{g, {}};
    for (const auto& m : summary_metrics()) {
      std::vector<double> v;
      for (const CellMetrics* cm : members) v.push_back(m.get(*cm));
      row.metrics[m.name] = summarize(v);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string summary_csv(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "algorithm,rho,K,M,Q";
  for (const auto& m : summary_metrics()) out << "," << m.name << "_mean," << m.name << "_sd," << m.name << "_se," << m.name << "_n";
  out << "\n";
  for (const auto& r : rows) {
    out << algorithm_name(r.group.algorithm) << "," << r.group.rho << "," << r.group.K << "," << r.group.M << ","
        << r.group.Q;
    for (const auto& m : summary_metrics()) {
      const Statistic& s = r.metrics.at(m.name);
      out << "," << s.mean << "," << s.sd << "," << s.se << "," << s.n;
    }
    out << "\n";
  }
  // Reference rows: only the on-policy columns and victims are defined for them.
  for (const auto& ref : references) {
    out << ref.policy << "," << ref.rho << ",,,";
    for (const auto& m : summary_metrics()) {
      const std::string name = m.name;
      const Statistic* s = name == "onpolicy_value" ? &ref.onpolicy_value
                           : name == "victims_saved" ? &ref.victims_saved
                           : name == "victims_lost"  ? &ref.victims_lost
                                                     : nullptr;
      if (s)
        out << "," << s->mean << "," << s->sd << "," << s->se << "," << s->n;
      else
        out << ",,,,";
    }
    out << "\n";
  }
  return out.str();
}

nlohmann::json summary_json(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json metrics = nlohmann::json::object();
    for (const auto& [name, s] : r.metrics) metrics[name] = to_json(s);
    cells.push_back({{"algorithm", algorithm_name(r.group.algorithm)},
                     {"rho", r.group.rho},
                     {"K", r.group.K},
                     {"M", r.group.M},
                     {"Q", r.group.Q},
                     {"metrics", metrics}});
  }
  nlohmann::json refs = nlohmann::json::array();
  for (const auto& ref : references)
    refs.push_back({{"policy", ref.policy},
                    {"rho", ref.rho},
                    {"onpolicy_value", to_json(ref.onpolicy_value)},
                    {"victims_saved", to_json(ref.victims_saved)},
                    {"victims_lost", to_json(ref.victims_lost)}});
  return {{"cells", cells}, {"references", refs}};
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::held: return "held";
    case Verdict::partly: return "partly";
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

std::vector<ClaimResult> evaluate_claims(const std::map<CellKey, CellRecord>& records,
                                         const std::vector<ReferenceRow>& references) {
  std::set<double> rhos;
  std::set<int> Ks, Ms, Qs;
  std::set<Algorithm> algos;
  for (const auto& [k, r] : records) {
    rhos.insert(k.rho);
    Ks.insert(k.K);
    Qs.insert(k.Q);
    algos.insert(k.algorithm);
    if (k.algorithm == Algorithm::isem) Ms.insert(k.M);
  }
  auto stat = [&](const GroupKey& g) { return summarize(values_of(records, g)); };
  const bool both = algos.count(Algorithm::poem) && algos.count(Algorithm::isem);
  std::vector<int> isem_Ms;  // iSEM with M > 1 (M = 1 is PoEM by construction)
  for (int m : Ms)
    if (m > 1) isem_Ms.push_back(m);
  const std::string rule_tail = " (t >= " + fmt(kT, 2) + ", one-sided, about p < 0.05 at n >= 5)";

  std::vector<ClaimResult> out;

  // C1: the value rises with K, for PoEM and for iSEM.
  {
    ClaimResult c{"C1", "the test value rises with K, for PoEM and for iSEM",
                  "per series (algorithm, rho, M, Q): mean test value at the largest K exceeds that at the smallest K, "
                  "Welch t" + rule_tail, Verdict::not_tested, 0, 0, {}};
    if (Ks.size() >= 2) {
      const int k_lo = *Ks.begin(), k_hi = *Ks.rbegin();
      for (Algorithm a : algos)
        for (double rho : rhos)
          for (int Q : Qs)
            for (int M : (a == Algorithm::poem ? std::set<int>{1} : Ms)) {
              const Statistic lo = stat({a, rho, k_lo, M, Q}), hi = stat({a, rho, k_hi, M, Q});
              if (lo.n == 0 || hi.n == 0) continue;
              const double t = welch_t(lo, hi);
              const bool ok = t >= kT;
              ++c.tested;
              c.held += ok;
              c.details.push_back(std::string(algorithm_name(a)) + " rho=" + fmt(rho) + " M=" + std::to_string(M) +
                                  " Q=" + std::to_string(Q) + ": K=" + std::to_string(k_lo) + " " + stat_text(lo) +
                                  " -> K=" + std::to_string(k_hi) + " " + stat_text(hi) + ", t=" + fmt(t, 3) +
                                  (ok ? " held" : " not held"));
            }
    }
    c.verdict = verdict_of(c.tested, c.held);
    out.push_back(c);
  }

  // C2 and C4 share the paired comparison of iSEM (M > 1) against PoEM on the same data.
  auto paired = [&](double rho, int K, int Q, int M, std::string& text) {
    const auto d = summarize(paired_differences(records, {Algorithm::isem, rho, K, M, Q}, {Algorithm::poem, rho, K, 1, Q}));
    const bool ok = significantly_positive(d);
    text = "rho=" + fmt(rho) + " K=" + std::to_string(K) + " Q=" + std::to_string(Q) + " M=" + std::to_string(M) +
           ": iSEM - PoEM = " + fmt(d.mean) + " +- " + fmt(d.se, 3) + " (se, n=" + std::to_string(d.n) + ")" +
           (ok ? " held" : " not held");
    return std::pair{d, ok};
  };

  // C2: at the same K, iSEM is better than PoEM.
  {
    ClaimResult c{"C2", "at the same K, iSEM is better than PoEM",
                  "per cell (rho, K, Q, M > 1): paired difference iSEM - PoEM over repetitions (same datasets, same "
                  "first sample), paired t" + rule_tail, Verdict::not_tested, 0, 0, {}};
    if (both)
      for (double rho : rhos)
        for (int K : Ks)
          for (int Q : Qs)
            for (int M : isem_Ms) {
              std::string text;
              auto [d, ok] = paired(rho, K, Q, M, text);
              if (d.n == 0) continue;
              ++c.tested;
              c.held += ok;
              c.details.push_back(text);
            }
    c.verdict = verdict_of(c.tested, c.held);
    out.push_back(c);
  }

  // C3: as M grows, iSEM's mean rises and its spread shrinks.
  {
    ClaimResult c{"C3", "as M grows, iSEM's mean rises and its spread shrinks",
                  "per (rho, K, Q): at the largest M against the smallest M, the mean rises (Welch t" + rule_tail +
                      ") and the standard deviation is smaller",
                  Verdict::not_tested, 0, 0, {}};
    if (Ms.size() >= 2) {
      const int m_lo = *Ms.begin(), m_hi = *Ms.rbegin();
      for (double rho : rhos)
        for (int K : Ks)
          for (int Q : Qs) {
            const Statistic lo = stat({Algorithm::isem, rho, K, m_lo, Q}), hi = stat({Algorithm::isem, rho, K, m_hi, Q});
            if (lo.n == 0 || hi.n == 0) continue;
            const double t = welch_t(lo, hi);
            const bool ok = t >= kT && hi.sd < lo.sd;
            ++c.tested;
            c.held += ok;
            c.details.push_back("rho=" + fmt(rho) + " K=" + std::to_string(K) + " Q=" + std::to_string(Q) + ": M=" +
                                std::to_string(m_lo) + " " + stat_text(lo) + " -> M=" + std::to_string(m_hi) + " " +
                                stat_text(hi) + ", t=" + fmt(t, 3) + (ok ? " held" : " not held"));
          }
    }
    c.verdict = verdict_of(c.tested, c.held);
    out.push_back(c);
  }

  // C4: at each |Q| iSEM is better than PoEM; the gap narrows as |Q| grows.
  {
    ClaimResult c{"C4", "at each |Q_n| iSEM is better than PoEM, and the gap narrows as |Q_n| grows",
                  "per (rho, K, M > 1): iSEM beats PoEM at every Q (paired t" + rule_tail +
                      ") and the mean gap at the largest Q is below that at the smallest Q",
                  Verdict::not_tested, 0, 0, {}};
    if (both && Qs.size() >= 2)
      for (double rho : rhos)
        for (int K : Ks)
          for (int M : isem_Ms) {
            bool all_better = true, any = false;
            std::vector<double> gaps;
            for (int Q : Qs) {
              std::string text;
              auto [d, ok] = paired(rho, K, Q, M, text);
              if (d.n == 0) continue;
              any = true;
              all_better = all_better && ok;
              gaps.push_back(d.mean);
              c.details.push_back(text);
            }
            if (!any || gaps.size() != Qs.size()) continue;
            const bool narrows = gaps.back() < gaps.front();
            const bool ok = all_better && narrows;
            ++c.tested;
            c.held += ok;
            c.details.push_back("rho=" + fmt(rho) + " K=" + std::to_string(K) + " M=" + std::to_string(M) +
                                ": gap at Q=" + std::to_string(*Qs.begin()) + " " + fmt(gaps.front()) + ", at Q=" +
                                std::to_string(*Qs.rbegin()) + " " + fmt(gaps.back()) +
                                (narrows ? " (narrows)" : " (does not narrow)") + (ok ? " held" : " not held"));
          }
    c.verdict = verdict_of(c.tested, c.held);
    out.push_back(c);
  }

  // C5: iSEM's variance is lower than PoEM's.
  {
    ClaimResult c{"C5", "iSEM's variance is lower than PoEM's",
                  "per cell (rho, K, Q, M > 1): the standard deviation of iSEM's test value over repetitions is below "
                  "PoEM's (a point comparison; with 10 repetitions only large ratios are meaningful)",
                  Verdict::not_tested, 0, 0, {}};
    if (both)
      for (double rho : rhos)
        for (int K : Ks)
          for (int Q : Qs)
            for (int M : isem_Ms) {
              const Statistic is = stat({Algorithm::isem, rho, K, M, Q}), po = stat({Algorithm::poem, rho, K, 1, Q});
              if (is.n < 2 || po.n < 2) continue;
              const bool ok = is.sd < po.sd;
              ++c.tested;
              c.held += ok;
              c.details.push_back("rho=" + fmt(rho) + " K=" + std::to_string(K) + " Q=" + std::to_string(Q) + " M=" +
                                  std::to_string(M) + ": sd iSEM " + fmt(is.sd, 3) + " vs PoEM " + fmt(po.sd, 3) +
                                  (ok ? " held" : " not held"));
            }
    c.verdict = verdict_of(c.tested, c.held);
    out.push_back(c);
  }

  // The learned policy against the hand-coded expert, on-policy.
  {
    ClaimResult c{"expert", "a learned policy can improve on the hand-coded expert (PoEM's paper)",
                  "per group: the mean on-policy value over repetitions exceeds the expert's on-policy mean by more "
                  "than 2 combined standard errors",
                  Verdict::not_tested, 0, 0, {}};
    const ReferenceRow* expert = nullptr;
    for (const auto& r : references)
      if (r.policy == "expert") expert = &r;
    if (expert) {
      std::map<GroupKey, std::vector<double>> onpolicy;
      for (const auto& [k, r] : records) onpolicy[group_of(k)].push_back(r.metrics.onpolicy_value);
      for (const auto& [g, v] : onpolicy) {
        const Statistic s = summarize(v);
        const double t = welch_t(expert->onpolicy_value, s);
        const bool ok = t >= kT;
        ++c.tested;
        c.held += ok;
        c.details.push_back(std::string(algorithm_name(g.algorithm)) + " rho=" + fmt(g.rho) + " K=" +
                            std::to_string(g.K) + " M=" + std::to_string(g.M) + " Q=" + std::to_string(g.Q) +
                            ": on-policy " + stat_text(s) + " vs expert " + fmt(expert->onpolicy_value.mean) +
                            (ok ? " better" : " not better"));
      }
    }
    c.verdict = verdict_of(c.tested, c.held);
    out.push_back(c);
  }
  return out;
}

nlohmann::json claims_json(const std::vector<ClaimResult>& claims) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : claims)
    out.push_back({{"id", c.id},
                   {"statement", c.statement},
                   {"rule", c.rule},
                   {"verdict", verdict_name(c.verdict)},
                   {"tested", c.tested},
                   {"held", c.held},
                   {"details", c.details}});
  return out;
}

std::string claims_markdown(const std::vector<ClaimResult>& claims) {
  std::ostringstream out;
  out << "| claim | statement | verdict | held / tested |\n|---|---|---|---|\n";
  for (const auto& c : claims)
    out << "| " << c.id << " | " << c.statement << " | " << verdict_name(c.verdict) << " | " << c.held << " / "
        << c.tested << " |\n";
  out << "\n";
  for (const auto& c : claims) {
    out << "### " << c.id << ": " << c.statement << "\n\nRule: " << c.rule << ".\n\n";
    for (const auto& d : c.details) out << "- " << d << "\n";
    out << "\n";
  }
  return out.str();
}

}  // namespace experiments

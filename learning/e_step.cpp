#include "learning/e_step.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include "learning/forward.hpp"

namespace learning {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
// A chunk's provisional reference moves up only when a term exceeds it by this much (in log
// units), so chunk sums stay below exp(300) * (number of terms): far from overflow.
constexpr double kRescaleMargin = 300.0;

// Block scales (e_step.hpp): a value x with exponent e stands for x * 2^e. kNoExponent marks an
// empty block (or weight), which takes the exponent of its first contribution.
constexpr int kNoExponent = std::numeric_limits<int>::min();
static_assert((kNoExponent & 0x7fffffff) == 0, "the plain-pass test in run_chunk masks the sign bit");
// A term exp(d) with d >= this is taken as the double exp(d) at exponent 0, which is what a
// single scale computes; below, it is split into a mantissa in [1, 2) and an exponent.
constexpr double kDirectLog = -700.0;
// The backward pass's S is brought back near 1 when it falls below this (a power of two, so
// the rounding of everything computed from it is unchanged).
constexpr double kRenormalizeBelow = 0x1p-200;
constexpr double kLn2 = 0.693147180559945309417232121458176568;

// 2^k: in the normal range built from its bits (std::ldexp is a library call, and the exact
// pass asks for one per decision), else ldexp (subnormal, 0 below, inf above). The same value.
inline double pow2(int k) {
  if (k >= -1022 && k <= 1023) return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);
  return std::ldexp(1.0, k);
}

// std::frexp(x, e) for x > 0, from the bits when x is normal (a mantissa in [0.5, 1)).
inline double frexp_positive(double x, int& e) {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  if (biased == 0 || biased == 0x7ff) return std::frexp(x, &e);
  e = biased - 1022;
  return std::bit_cast<double>((bits & ~(std::uint64_t{0x7ff} << 52)) | (std::uint64_t{1022} << 52));
}

// exp(d), d <= 0, as a mantissa and a binary exponent: the double exp(d) at exponent 0 where
// that is a normal double (a single scale's factor, bit for bit), else computed from d.
std::pair<double, int> split_exp(double d) {
  if (d >= kDirectLog) return {std::exp(d), 0};
  const int e = static_cast<int>(std::floor(d / kLn2));
  return {std::exp(d - e * kLn2), e};
}

// x * 2^ex += y * 2^ey, at the larger of the two exponents.
void add_at(double& x, int& ex, double y, int ey) {
  if (!(y > 0.0)) return;
  if (!(x > 0.0)) {
    x = y;
    ex = ey;
  } else if (ey == ex) {
    x += y;
  } else if (ey > ex) {
    x = x * pow2(ex - ey) + y;
    ex = ey;
  } else {
    x += y * pow2(ey - ex);
  }
}

// Before a contribution at exponent e is added to a block at exponent `be`: the factor 2^(e - be)
// that the contribution takes. When e is the larger, the block moves up to e instead (its
// values times 2^(be - e), by `rescale`) and the factor is 1; an empty block takes e.
template <class Rescale>
double align(int& be, int e, Rescale&& rescale) {
  if (be == e) return 1.0;
  if (be == kNoExponent) {
    be = e;
    return 1.0;
  }
  if (e > be) {
    rescale(pow2(be - e));
    be = e;
    return 1.0;
  }
  return pow2(e - be);
}

void shape_counts(AgentCounts& c, const ControllerShape& s, std::size_t seen) {
  const auto rows = static_cast<Eigen::Index>(seen) * s.nodes;
  c.mu = Eigen::VectorXd::Zero(s.nodes);
  c.lambda0 = RowMatrix::Zero(s.nodes, s.actions);
  c.delta = RowMatrix::Zero(rows, s.nodes);
  c.lambda = RowMatrix::Zero(rows, s.actions);
  c.first_exponent = kNoExponent;
  c.block_exponent.assign(seen, kNoExponent);
}

void zero_counts(AgentCounts& c) {
  c.mu.setZero();
  c.lambda0.setZero();
  c.delta.setZero();
  c.lambda.setZero();
  c.first_exponent = kNoExponent;
  std::fill(c.block_exponent.begin(), c.block_exponent.end(), kNoExponent);
}

// Counts times f = m 2^e (split_exp): the values times m, the exponents plus e; the same bits
// as a multiplication by f wherever that stays normal.
void scale_counts(AgentCounts& c, std::pair<double, int> f) {
  if (c.first_exponent != kNoExponent) {
    c.mu *= f.first;
    c.lambda0 *= f.first;
    c.first_exponent += f.second;
  }
  for (std::size_t s = 0; s < c.block_exponent.size(); ++s) {
    int& be = c.block_exponent[s];
    if (be == kNoExponent) continue;
    c.delta_block(static_cast<int>(s)) *= f.first;
    c.lambda_block(static_cast<int>(s)) *= f.first;
    be += f.second;
  }
}

// Whether every block of `c` is empty or at exponent 0.
bool at_zero(const AgentCounts& c) {
  if (c.first_exponent != kNoExponent && c.first_exponent != 0) return false;
  for (int e : c.block_exponent)
    if (e != kNoExponent && e != 0) return false;
  return true;
}

// to += f * from, f = m 2^e, block by block at each block's scale.
void add_scaled(AgentCounts& to, const AgentCounts& from, std::pair<double, int> f) {
  if (f.second == 0 && at_zero(from) && at_zero(to)) {  // one scale (well-scaled data): whole matrices
    to.mu += f.first * from.mu;
    to.lambda0 += f.first * from.lambda0;
    to.delta += f.first * from.delta;
    to.lambda += f.first * from.lambda;
    if (from.first_exponent == 0) to.first_exponent = 0;
    for (std::size_t s = 0; s < from.block_exponent.size(); ++s)
      if (from.block_exponent[s] == 0) to.block_exponent[s] = 0;
    return;
  }
  if (from.first_exponent != kNoExponent) {
    const double g = f.first * align(to.first_exponent, from.first_exponent + f.second, [&](double r) {
      to.mu *= r;
      to.lambda0 *= r;
    });
    to.mu += g * from.mu;
    to.lambda0 += g * from.lambda0;
  }
  for (std::size_t s = 0; s < from.block_exponent.size(); ++s) {
    if (from.block_exponent[s] == kNoExponent) continue;
    const int si = static_cast<int>(s);
    const double g = f.first * align(to.block_exponent[s], from.block_exponent[s] + f.second, [&](double r) {
      to.delta_block(si) *= r;
      to.lambda_block(si) *= r;
    });
    to.delta_block(si) += g * from.delta_block(si);
    to.lambda_block(si) += g * from.lambda_block(si);
  }
}

// A block's values times 2^e, when every nonzero value stays comfortably normal (then exactly,
// and the exponent becomes 0); otherwise the block keeps its own exponent. Empty blocks get 0.
template <class A, class B>
void settle(int& e, A&& a, B&& b) {
  if (e == kNoExponent) {
    e = 0;
    return;
  }
  if (e == 0) return;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  const auto range = [&](const auto& m) {
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index k = 0; k < m.cols(); ++k) {
        const double x = std::abs(m(i, k));
        if (x == 0.0) continue;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
  };
  range(a);
  range(b);
  if (hi == 0.0) {
    e = 0;
    return;
  }
  if (std::ilogb(hi) + e > 1000 || std::ilogb(lo) + e < -1000) return;
  const double f = std::ldexp(1.0, e);
  a *= f;
  b *= f;
  e = 0;
}

void settle_counts(AgentCounts& c) {
  {
    Eigen::Map<RowMatrix> mu(c.mu.data(), 1, c.mu.size());
    settle(c.first_exponent, mu, c.lambda0);
  }
  for (std::size_t s = 0; s < c.block_exponent.size(); ++s) {
    auto d = c.delta_block(static_cast<int>(s));
    auto l = c.lambda_block(static_cast<int>(s));
    settle(c.block_exponent[s], d, l);
  }
}

// A chunk's scratch and partial sums (EStep::Chunk, which the header only declares).
struct ChunkScratch {
  std::size_t begin = 0, end = 0;  // episodes
  RowMatrix alpha;                 // (decisions in the episode) x (max nodes): alphahat_j, agent by agent
  std::vector<double> scale;       // s_j
  std::vector<double> log_l;       // log L(j)
  std::vector<double> weight;      // Ctilde_j, at the exponent weight_exp[j]
  std::vector<int> weight_exp;
  std::vector<double> log_w;       // per epoch of the episode: its term, at the exponent log_w_exp
  std::vector<int> log_w_exp;
  std::vector<std::size_t> pos;    // per agent: its first decision in the episode's rows
  std::vector<detail::AgentDecisions> decisions;  // per agent: its decisions in the episode
  std::vector<double> work;        // 4 x max nodes: the backward vectors when |Q| is not fixed at compile time
  std::vector<AgentCounts> counts;
  // Per agent: whether some block may be at an exponent other than 0 (set by an exact pass or a
  // rescale with an exponent; cleared with the counts). While clear, no block needs checking.
  std::vector<char> scaled_blocks;
  double ref = kNegInf;            // provisional reference
  double objective = 0.0;          // sum of exp(log w - ref)
};

// The backward pass's vectors v, w, u and a temporary g: locals when QN is fixed (kernels.hpp),
// maps onto the chunk's `work` otherwise.
template <int QN>
struct BackwardVectors {
  detail::Vec<QN> v, w, u, g;
  BackwardVectors(int, double*) {}
};
template <>
struct BackwardVectors<Eigen::Dynamic> {
  detail::VecMap<Eigen::Dynamic> v, w, u, g;
  BackwardVectors(int Q, double* work) : v(work, Q), w(work + Q, Q), u(work + 2 * Q, Q), g(work + 3 * Q, Q) {}
};

// The weights Ctilde_j of one agent's decisions, each at its binary exponent (block scales).
struct Weights {
  std::span<const double> value;
  std::span<const int> exponent;
};

// The combined backward message of one agent in one episode, from decision `jstart` down to 0,
// and the expected counts it gives (docs/learning.md, "Scaling: what the code actually carries").
// b_j(q) = betahat_j(q) L(j) / exp(ref) is carried as v_j (its direction, summing to 1) and S_j =
// sum_q alphahat_j(q) b_j(q), which is exactly the total weight of the sub-episodes ending at or
// after j: S_j = S_{j+1} + C_j. Nothing here can overflow or underflow whatever the episode
// length, and no logarithm is needed. `delta_t`: the agent's delta with every observation block
// transposed (block o holds delta(., o, .)^T); `C`: Ctilde_j at their exponents (block scales,
// e_step.hpp: S carries an exponent ES, and each count block is aligned to it); `alpha`: the rows
// alphahat_j. The pass runs from the last of `dec`'s decisions down to 0.
// Exact = false: the caller has checked that every weight is at exponent 0 and at least
// kRenormalizeBelow, and every block it reaches empty or at exponent 0; then ES stays 0, no
// factor is ever other than 1, and the pass is the same arithmetic without the exponent logic.
template <int QN, bool Exact>
void backward_n(const Controller& c, const RowMatrix& delta_t, const detail::AgentDecisions& dec,
                detail::ConstAlphaRows alpha, const Weights& weights, AgentCounts& cnt, std::span<double> work) {
  using namespace detail;
  const int Q = c.nodes();
  const std::span<const int> obs = dec.observation, act = dec.action, slot = dec.slot;
  // The counts are indexed by slot: data prepared without them (detail::decisions_of gives an
  // empty span) cannot run the backward pass.
  if (slot.size() != obs.size()) throw std::logic_error("backward_n: the decisions carry no observation slots");
  const std::span<const double> C = weights.value;
  const std::span<const int> Ce = weights.exponent;
  const std::size_t jstart = dec.size() - 1;
  const auto alpha_row = [&](std::size_t j) { return ConstVecMap<QN>(alpha.row(static_cast<Eigen::Index>(j)).data(), Q); };
  BackwardVectors<QN> bv(Q, work.data());
  auto &v = bv.v, &w = bv.w, &u = bv.u, &g = bv.g;
  double S = 0.0;
  int ES = kNoExponent;
  const auto block_rescale = [&](int s) {
    return [&cnt, s](double r) {
      cnt.delta_block(s) *= r;
      cnt.lambda_block(s) *= r;
    };
  };
  v.setConstant(1.0 / Q);
  for (std::size_t j = jstart;; --j) {
    if constexpr (Exact) {
      add_at(S, ES, C[j], Ce[j]);
      if (S > 0.0 && S < kRenormalizeBelow) {  // a power of two: nothing computed from S rounds differently
        int e = 0;
        S = frexp_positive(S, e);
        ES += e;
      }
    } else {
      S += C[j];
    }
    const ConstVecMap<QN> a = alpha_row(j);
    // The factor that S's exponent takes in the block that the counts at j go to.
    double f = 0.0;
    if (S > 0.0) {
      int& be = j == 0 ? cnt.first_exponent : cnt.block_exponent[static_cast<std::size_t>(slot[j])];
      if constexpr (Exact) {
        f = j == 0 ? align(be, ES,
                           [&](double r) {
                             cnt.mu *= r;
                             cnt.lambda0 *= r;
                           })
                   : align(be, ES, block_rescale(slot[j]));
      } else {
        be = 0;
        f = 1.0;
      }
    }
    // lambda counts at j (and mu at j = 0): S alphahat_j .* v_j / (alphahat_j . v_j).
    if (f > 0.0) {
      const double z = seq_dot(a, v);
      if (z > 0.0) {
        const Share share(S, z);
        if (j == 0) {
          share.into(g, f, a, v);
          column_map<QN>(cnt.lambda0, act[0]) += g;
          cnt.mu += g;
        } else {
          share.add_to(column_map<QN>(cnt.lambda_block(slot[j]), act[j]), f, a, v);
        }
      }
    }
    if (j == 0) break;
    // The message for j - 1: u = D w with w = lambda(., o, m) .* v_j, as the sum of the rows of
    // the transposed block (contiguous, so it vectorizes).
    const int o = obs[j], m = act[j];
    w = column_map<QN>(c.lambda_block(o), m).cwiseProduct(v);
    const ConstVecMap<QN> ap = alpha_row(j - 1);
    rows_times<QN>(square_map<QN>(observation_rows(delta_t, o, Q)), w, u);
    const double su = seq_sum(u), Z = seq_dot(ap, u);
    if (!(S > 0.0 && Z > 0.0 && su > 0.0)) {
      S = 0.0;  // nothing carried back (only possible when no open sub-episode reaches j)
      v.setConstant(1.0 / Q);
      continue;
    }
    // delta counts at j: S alphahat_{j-1}(q) D(q, .) .* w / Z.
    const BlockMap<QN> D = square_map<QN>(c.delta_block(o));
    CountBlockMap<QN> counts = square_map<QN>(cnt.delta_block(slot[j]));
    const Share share(S, Z);
    if (f > 0.0)
      for (int q = 0; q < Q; ++q) {
        if (ap[q] == 0.0) continue;
        share.add_to(counts.row(q).transpose(), Exact ? ap[q] * f : ap[q], D.row(q).transpose(), w);
      }
    // C_{j-1} at S's exponent; when it is the heavier, S moves to C's exponent instead.
    double cj = C[j - 1];
    if (Exact && cj > 0.0 && Ce[j - 1] != ES) {
      if (Ce[j - 1] < ES) {
        cj *= pow2(Ce[j - 1] - ES);
      } else {
        S *= pow2(ES - Ce[j - 1]);
        ES = Ce[j - 1];
      }
    }
    // y b_{j-1} = S u / su + y C_{j-1} with y = Z / su = alphahat_{j-1} . (u / su).
    // (Divisions, not reciprocals: su may be subnormal.)
    const double y = Z / su, cy = y * cj;
    v = ((S * (u / su)).array() + cy).matrix();
    const double sv = seq_sum(v);
    if (sv > 0.0) {
      v /= sv;
    } else {  // S and C_{j-1} subnormal: a negligible episode
      S = 0.0;
      v.setConstant(1.0 / Q);
    }
  }
}

// sum_n log L_n(j_n(e)) over the agents that have decided by epoch e, added to `start` in agent
// order. `log_l`: the episode's log L, agent n's from `pos[n]` on.
double add_log_likelihoods(double start, const int* last, const std::size_t* pos, std::size_t N, const double* log_l) {
  for (std::size_t n = 0; n < N; ++n)
    if (last[n] >= 0) start += log_l[pos[n] + static_cast<std::size_t>(last[n])];
  return start;
}

}  // namespace

struct EStep::Chunk : ChunkScratch {};

EStep::EStep(const LearningData& data, std::span<const ControllerShape> shapes, int chunks, int min_chunk_episodes,
             std::span<const double> log_rt)
    : data_(data), log_rt_(log_rt.empty() ? data.log_rt.data() : log_rt.data()), shapes_(shapes.begin(), shapes.end()) {
  if (!log_rt.empty() && log_rt.size() != data.total_epochs())
    throw std::invalid_argument("EStep: " + std::to_string(log_rt.size()) + " reward weights for " +
                                std::to_string(data.total_epochs()) + " epochs");
  if (shapes_.size() != static_cast<std::size_t>(data.agents))
    throw std::invalid_argument("EStep: " + std::to_string(shapes_.size()) + " controller shapes for " +
                                std::to_string(data.agents) + " agents");
  for (int n = 0; n < data.agents; ++n) {
    const auto& s = shapes_[static_cast<std::size_t>(n)];
    if (s.observations != data.observations[static_cast<std::size_t>(n)] ||
        s.actions != data.actions[static_cast<std::size_t>(n)] || s.nodes < 1)
      throw std::invalid_argument("EStep: agent " + std::to_string(n) +
                                  ": controller sizes do not match the dataset");
  }
  if (chunks < 1) throw std::invalid_argument("EStep: chunks must be >= 1");
  // At most `chunks`, and at least min_chunk_episodes episodes per chunk (each chunk zeroes and
  // reduces a full set of count buffers every iteration). Depends on K only, never on threads.
  if (min_chunk_episodes < 1) throw std::invalid_argument("EStep: min_chunk_episodes must be >= 1");
  const std::size_t C = std::clamp<std::size_t>(data.episodes / static_cast<std::size_t>(min_chunk_episodes), 1,
                                                static_cast<std::size_t>(chunks));
  std::size_t stride = 1;
  for (const auto& s : shapes_) stride = std::max(stride, static_cast<std::size_t>(s.nodes));
  std::size_t max_epochs = 1;
  for (std::size_t k = 0; k < data.episodes; ++k)
    max_epochs = std::max(max_epochs, data.epoch_begin[k + 1] - data.epoch_begin[k]);
  const std::size_t D = std::max<std::size_t>(1, data.max_episode_decisions);
  for (std::size_t c = 0; c < C; ++c) {
    auto ch = std::make_unique<Chunk>();
    ch->begin = data.episodes * c / C;
    ch->end = data.episodes * (c + 1) / C;
    ch->alpha.resize(static_cast<Eigen::Index>(D), static_cast<Eigen::Index>(stride));
    ch->scale.resize(D);
    ch->log_l.resize(D);
    ch->weight.resize(D);
    ch->weight_exp.resize(D);
    ch->log_w.resize(max_epochs);
    ch->log_w_exp.resize(max_epochs);
    ch->work.resize(4 * stride);
    ch->pos.resize(shapes_.size());
    ch->decisions.resize(shapes_.size());
    ch->scaled_blocks.assign(shapes_.size(), 0);
    ch->counts.resize(shapes_.size());
    for (std::size_t n = 0; n < shapes_.size(); ++n)
      shape_counts(ch->counts[n], shapes_[n], data.seen_observations[n].size());
    chunks_.push_back(std::move(ch));
  }
  result_.agents.resize(shapes_.size());
  for (std::size_t n = 0; n < shapes_.size(); ++n)
    shape_counts(result_.agents[n], shapes_[n], data.seen_observations[n].size());
}

EStep::~EStep() = default;

double EStep::flops() const {
  double f = 0.0;
  for (std::size_t k = 0; k < data_.episodes; ++k)
    for (int n = 0; n < data_.agents; ++n) {
      const double Q = shapes_[static_cast<std::size_t>(n)].nodes;
      // forward 2Q^2 + 3Q; backward: w, u = D w (2Q^2), Z, v update; delta counts 3Q^2; lambda counts.
      f += static_cast<double>(data_.decisions_of(k, n)) * (7.0 * Q * Q + 16.0 * Q);
    }
  return f;
}

// The log terms of the sub-episodes, w_e = rt_e (prod_n L_n(j_n(e)))^P.
//
// Tempering, derived. The target counts are sum_e w_e E_e[count], where E_e is the expectation
// under the usual node-path posterior of sub-episode e (agents are independent given their
// decisions, so for agent n it is p(q_{0:j} | m_{0:j}, o_{0:j}) with j = j_n(e)). The combined
// backward message gives, for any per-sub-episode weights c_e collected on agent n's
// decisions, sum_e c_e * sum over agent n's paths of p(q_{0:j}, m_{0:j}) count =
// sum_e c_e L_n(j_n(e)) E_e[count]. So the weight of e seen by agent n must be
//   c_e = w_e / L_n(j_n(e)) = rt_e (prod_{n' != n} L_n'(j_n'(e)))^P L_n(j_n(e))^(P - 1),
// which is docs/learning.md's c_e = rt_e prod_{n' != n} L_n' at P = 1. The backward pass below
// carries b_j = betahat_j L(j) / exp(ref), i.e. it collects Ctilde_j = sum over e with
// j_n(e) = j of c_e L_n(j) / exp(ref) = w_e / exp(ref): only the term w_e changes with P,
// and the recursion (which uses A_j = delta lambda, the posterior) stays as it is.
//
// Monotonicity at fixed P. With Q_e(Theta) = E_e,old[log p_e(q, m; Theta)] (the expectation
// under the posterior of the current controller), Jensen gives log L_e(Theta) >= Q_e(Theta) +
// H_e with equality at the current controller, and exp(P x) >= exp(P x0) (1 + P (x - x0)), so
//   sum_e rt_e L_e(Theta)^P >= sum_e w_e^old + P sum_e w_e^old (Q_e(Theta) - Q_e(Theta_old)),
// and the M-step maximizes sum_e w_e^old Q_e(Theta): sum_e w_e (log_objective) cannot decrease.
// (MAP at P = 1, see m_step: log F(Theta) - log F_old >= sum_e (w_e^old / F_old) (Q_e(Theta) -
// Q_e(Theta_old)) by Jensen on the mixture over (e, node path), and the MAP M-step maximizes
// K * that + log pi.)
void EStep::run_chunk(Chunk& ch, const JointController& controller, double temper) const {
  const LearningData& d = data_;
  const auto N = static_cast<std::size_t>(d.agents);
  for (auto& c : ch.counts) zero_counts(c);
  std::fill(ch.scaled_blocks.begin(), ch.scaled_blocks.end(), 0);
  ch.ref = kNegInf;
  ch.objective = 0.0;
  std::size_t* pos = ch.pos.data();  // agent n's first decision in the episode's rows
  // Agent n's rows of the episode's alpha, scales and log L.
  const auto alpha_rows = [&](std::size_t n, std::size_t J) {
    return ch.alpha.middleRows(static_cast<Eigen::Index>(pos[n]), static_cast<Eigen::Index>(J));
  };

  for (std::size_t k = ch.begin; k < ch.end; ++k) {
    const std::size_t first = d.decision_begin[k * N];
    // Forward messages of every agent.
    for (std::size_t n = 0; n < N; ++n) {
      const detail::AgentDecisions& dec = ch.decisions[n] = detail::decisions_of(d, k, n);
      const std::size_t J = dec.size();
      pos[n] = d.decision_begin[k * N + n] - first;
      detail::forward(controller.agents[n], dec, alpha_rows(n, J), std::span(ch.scale).subspan(pos[n], J),
                      std::span(ch.log_l).subspan(pos[n], J));
    }
    // The log terms (see above); at P = 1 the paper's arithmetic, unchanged.
    const std::size_t eb = d.epoch_begin[k], ee = d.epoch_begin[k + 1];
    double ref_k = kNegInf;
    for (std::size_t e = eb; e < ee; ++e) {
      double lw = log_rt_[e];
      if (lw != kNegInf) {
        const int* last = d.last.data() + e * N;
        lw = temper == 1.0 ? add_log_likelihoods(lw, last, pos, N, ch.log_l.data())
                           : lw + temper * add_log_likelihoods(0.0, last, pos, N, ch.log_l.data());
      }
      if (std::isnan(lw)) lw = kNegInf;  // cannot happen: log L <= 0 and log rt finite or -inf
      ch.log_w[e - eb] = lw;
      ref_k = std::max(ref_k, lw);
    }
    if (ref_k == kNegInf) continue;
    if (ch.ref == kNegInf) {
      ch.ref = ref_k;
    } else if (ref_k > ch.ref + kRescaleMargin) {
      const double f = std::exp(ch.ref - ref_k);
      const auto fs = split_exp(ch.ref - ref_k);
      for (auto& c : ch.counts) scale_counts(c, fs);
      if (fs.second != 0) std::fill(ch.scaled_blocks.begin(), ch.scaled_blocks.end(), 1);
      ch.objective *= f;
      ch.ref = ref_k;
    }
    // Each term against the chunk's reference: exp(d) as a single scale computes it, or, far
    // below the reference (where that double loses digits or is 0), a mantissa and an exponent.
    // A term below exp(kDirectLog) adds nothing to the objective (>= 1) at double precision.
    bool scaled_terms = false;  // some term carries an exponent of its own
    for (std::size_t e = eb; e < ee; ++e) {
      const double lw = ch.log_w[e - eb];
      int& te = ch.log_w_exp[e - eb];
      te = 0;
      if (lw == kNegInf) {
        ch.log_w[e - eb] = 0.0;
      } else if (lw - ch.ref >= kDirectLog) {
        ch.log_w[e - eb] = std::exp(lw - ch.ref);
        ch.objective += ch.log_w[e - eb];
      } else {
        const auto [m, x] = split_exp(lw - ch.ref);
        ch.log_w[e - eb] = m;
        te = x;
        scaled_terms = scaled_terms || x != 0;
      }
    }

    // Combined backward message and counts, agent by agent.
    for (std::size_t n = 0; n < N; ++n) {
      const Controller& c = controller.agents[n];
      const detail::AgentDecisions& dec = ch.decisions[n];
      const std::size_t J = dec.size();
      if (J == 0) continue;
      // Ctilde_j: the terms w_e / exp(ref) of the epochs whose last decision of agent n is j.
      double* C = ch.weight.data() + pos[n];
      int* Ce = ch.weight_exp.data() + pos[n];
      std::fill(C, C + J, 0.0);
      std::fill(Ce, Ce + J, 0);
      if (scaled_terms) {
        for (std::size_t e = eb; e < ee; ++e) {
          const int j = d.last[e * N + n];
          if (j >= 0) add_at(C[j], Ce[j], ch.log_w[e - eb], ch.log_w_exp[e - eb]);
        }
      } else {  // every term at exponent 0: add_at is this sum, bit for bit (terms >= 0)
        for (std::size_t e = eb; e < ee; ++e) {
          const int j = d.last[e * N + n];
          if (j >= 0) C[j] += ch.log_w[e - eb];
        }
      }
      std::size_t jstart = J;
      while (jstart > 0 && !(C[jstart - 1] > 0.0)) --jstart;
      if (jstart == 0) continue;
      // The pass without exponents when it would compute the same (backward_n): every weight at
      // exponent 0 and >= kRenormalizeBelow, every block it reaches empty or at exponent 0.
      // (Bitwise, without branches: which weights and blocks qualify is data-dependent. An
      // exponent is 0 or kNoExponent exactly when its bits other than the sign are 0.)
      const AgentCounts& cn = ch.counts[n];
      const int* block_exp = cn.block_exponent.data();
      bool plain = true;
      for (std::size_t j = 0; j < jstart; ++j)
        plain &= (C[j] == 0.0) | ((Ce[j] == 0) & (C[j] >= kRenormalizeBelow));
      if (ch.scaled_blocks[n] != 0) {
        plain &= (cn.first_exponent & 0x7fffffff) == 0;
        for (std::size_t j = 1; j < jstart; ++j) plain &= (block_exp[dec.slot[j]] & 0x7fffffff) == 0;
      }
      detail::with_nodes(c.nodes(), [&](auto qn) {
        const auto run = [&](auto exact) {
          backward_n<decltype(qn)::value, decltype(exact)::value>(
              c, delta_transposed_[n], dec.first(jstart), alpha_rows(n, jstart), Weights{{C, jstart}, {Ce, jstart}},
              ch.counts[n], ch.work);
        };
        if (plain) {
          run(std::false_type{});
        } else {
          run(std::true_type{});
          ch.scaled_blocks[n] = 1;
        }
      });
    }
  }
}

const ExpectedCounts& EStep::run(const JointController& controller, engine::ThreadPool& pool, double temper) {
  if (!(temper > 0.0 && temper <= 1.0))
    throw std::invalid_argument("EStep::run: temper must be in (0, 1], got " + std::to_string(temper));
  if (controller.agents.size() != shapes_.size())
    throw std::invalid_argument("EStep::run: the controller has " + std::to_string(controller.agents.size()) +
                                " agents, expected " + std::to_string(shapes_.size()));
  for (std::size_t n = 0; n < shapes_.size(); ++n)
    if (!(controller.agents[n].shape == shapes_[n]))
      throw std::invalid_argument("EStep::run: agent " + std::to_string(n) + ": controller sizes differ");
  delta_transposed_.resize(shapes_.size());
  for (std::size_t n = 0; n < shapes_.size(); ++n) {
    const Controller& c = controller.agents[n];
    const int Q = c.nodes();
    RowMatrix& t = delta_transposed_[n];
    t.resize(c.delta.rows(), Q);
    for (int o = 0; o < c.observations(); ++o) observation_rows(t, o, Q) = c.delta_block(o).transpose();
  }
  pool.parallel_for(chunks_.size(), [&](std::size_t c) { run_chunk(*chunks_[c], controller, temper); });

  double ref = kNegInf;
  for (const auto& ch : chunks_)
    if (ch->objective > 0.0) ref = std::max(ref, ch->ref);
  for (auto& c : result_.agents) zero_counts(c);
  result_.log_scale = ref;
  result_.log_objective = kNegInf;
  if (ref == kNegInf) {
    for (auto& c : result_.agents) settle_counts(c);
    return result_;
  }
  double objective = 0.0;
  for (const auto& ch : chunks_) {  // in chunk order: the same sums whatever the thread count
    if (!(ch->objective > 0.0)) continue;
    const double f = std::exp(ch->ref - ref);
    objective += f * ch->objective;
    const auto fs = split_exp(ch->ref - ref);
    for (std::size_t n = 0; n < shapes_.size(); ++n) add_scaled(result_.agents[n], ch->counts[n], fs);
  }
  for (auto& c : result_.agents) settle_counts(c);
  result_.log_objective = ref + std::log(objective);
  return result_;
}

}  // namespace learning

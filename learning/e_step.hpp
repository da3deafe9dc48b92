#pragma once
// The PoEM E-step (docs/learning.md, "PoEM"): scaled forward messages, one combined reward-weighted
// backward message per agent and episode (O(J |Q|^2)), and the expected counts.
//
// Tempering (docs/learning.md, "Learning variants"): with P in (0, 1] the sub-episode terms are
// w_{k,e} = rt_{k,e} (prod_n L_n,k(j_n(e)))^P; the node-path posterior within each sub-episode is
// the usual one. P = 1 is the paper (and runs exactly the paper's arithmetic). For any fixed P the
// M-step (m_step.hpp) on these counts cannot decrease sum_{k,e} w_{k,e} (derivation in e_step.cpp).
//
// Scaling. Every term w_{k,e} = rt_{k,e} (prod_n L_n,k(j_n(e)))^P is computed in log space. The
// result is reported against one global reference: counts and objective are exact up to the
// factor exp(log_scale), log_scale = max over all terms. (Episodes are processed in a fixed
// partition of chunks; a chunk accumulates against a provisional reference, the maximum term it
// has seen, and is rescaled exactly into the global reference when the chunks are reduced in
// order. So the result does not depend on the number of threads.) The backward pass carries
// sum-normalized vectors and the exact total weight of the sub-episodes still open, so no
// message can overflow or underflow whatever the episode length.
//
// Block scales. A weight far below the largest (an episode 1e-600 below another, say) has no
// double at the global reference. So the weights, the backward pass's S and every block of
// counts carry a binary exponent of their own: the decision-0 block (mu and lambda0) and, per
// seen observation, the block of its delta and lambda rows. Each block is kept at the scale of
// its heaviest contribution, so its rows are normalized exactly whatever their weight against
// the other blocks'. Powers of two change no rounding in the normal range, so data whose counts
// fit a double at the global reference give the same bits as a single scale.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "engine/thread_pool.hpp"
#include "learning/controller.hpp"
#include "learning/learning_data.hpp"

namespace learning {

// Expected counts of one agent, relative to exp(ExpectedCounts::log_scale). delta and lambda
// have blocks only for the observations in LearningData::seen_observations[n]: block s
// (delta_block(s), lambda_block(s)) holds observation seen_observations[n][s].
// A block's true counts are its stored values * 2^exponent * exp(log_scale) (see "Block scales"
// above); the exponent is 0 wherever the stored values fit a double at exp(log_scale), which is
// every block of well-scaled data. The M-step normalizes each row on its own, so it needs the
// exponents only for the MAP prior.
struct AgentCounts {
  Eigen::VectorXd mu;  // nodes
  RowMatrix lambda0;   // nodes x actions
  RowMatrix delta;     // (seen * nodes) x nodes
  RowMatrix lambda;    // (seen * nodes) x actions
  int first_exponent = 0;           // mu and lambda0
  std::vector<int> block_exponent;  // per seen slot s: the rows of delta_block(s) and lambda_block(s)

  int nodes() const { return static_cast<int>(mu.size()); }
  // The counts of seen slot s: |Q| x |Q| and |Q| x |M| views, as Controller's blocks.
  auto delta_block(int s) { return observation_rows(delta, s, nodes()); }
  auto delta_block(int s) const { return observation_rows(delta, s, nodes()); }
  auto lambda_block(int s) { return observation_rows(lambda, s, nodes()); }
  auto lambda_block(int s) const { return observation_rows(lambda, s, nodes()); }
};

struct ExpectedCounts {
  static constexpr double kNoTerms = -std::numeric_limits<double>::infinity();
  double log_objective = kNoTerms;  // log sum_{k,e} rt_{k,e} (prod_n L_n,k(j_n(e)))^P; -inf when 0
  double log_scale = kNoTerms;      // true counts = counts * exp(log_scale)
  std::vector<AgentCounts> agents;
};

class EStep {
 public:
  // The episodes are split into min(chunks, max(1, K / min_chunk_episodes)) contiguous chunks; the
  // result depends on that partition (rounding only), never on the number of threads.
  // `log_rt`: log rt_{k,e} per epoch (reward_weights.hpp) in place of LearningData::log_rt; empty
  // means data.log_rt (the paper). Not copied: it must outlive the EStep, as `data` must.
  EStep(const LearningData& data, std::span<const ControllerShape> shapes, int chunks = 8,
        int min_chunk_episodes = 64, std::span<const double> log_rt = {});
  std::size_t chunk_count() const { return chunks_.size(); }
  ~EStep();
  EStep(const EStep&) = delete;
  EStep& operator=(const EStep&) = delete;

  // The result stays valid until the next call. The controller must match the shapes; `temper`
  // is P, in (0, 1] (1: the paper).
  const ExpectedCounts& run(const JointController& controller, engine::ThreadPool& pool, double temper = 1.0);

  // Floating-point operations of one E-step (the dominant terms, for benchmarks).
  double flops() const;

 private:
  struct Chunk;
  void run_chunk(Chunk& chunk, const JointController& controller, double temper) const;

  const LearningData& data_;
  const double* log_rt_;  // data_.log_rt or the EStep's override, one per epoch
  std::vector<ControllerShape> shapes_;
  std::vector<std::unique_ptr<Chunk>> chunks_;
  std::vector<RowMatrix> delta_transposed_;  // per agent, block o holds delta(., o, .)^T
  ExpectedCounts result_;
};

}  // namespace learning

#pragma once
// `awr`: advantage-weighted cloning (docs/learning.md, "awr"; beyond the paper: MARWIL, Wang et
// al. NeurIPS 2018; AWR, Peng et al. 2019). A batch, reactive (|Q| = 1) learner that never
// multiplies importance ratios. For every decision j of agent n in episode k, at time t:
//   G = sum over the episode's rewards at times > t (for a decision at time 0, also the rewards
//       at time 0) of gamma^(t_r - t) r       (the team's return-to-go; the tie rule of the epochs)
//   V(o) = the mean G over agent n's decisions at observation o in the data
//   A = G - V(o_j),   s = sqrt(mean of A^2 over every decision of every agent)
//   w = min(exp(A / (beta s)), w_max)         (w = min(1, w_max) when beta = +inf or s = 0)
// The controller takes, per agent and observation o, the macro-action of largest total weight
// over the agent's decisions at o (every decision, decision 0 included, as the frequency
// baseline counts), ties to the lowest index; lambda0 likewise over the decisions 0; rows
// without data as the frequency baseline has them (uniform over the valid set of o; lambda0
// uniform over all). greedy = false: the total weights normalized instead. beta = +inf with
// greedy is exactly learning::frequency_controller.
#include <limits>
#include <vector>

#include "learning/controller.hpp"
#include "learning/learning_data.hpp"

namespace learning {

struct AwrSettings {
  double beta = 1.0;    // temperature, > 0; +inf: every weight min(1, w_max) (the frequency limit)
  double w_max = 20.0;  // weight cap, > 0
  bool greedy = true;   // argmax of the total weights, else the normalized weights
};

// Throws std::invalid_argument naming the field (beta or w_max) unless beta > 0 (+inf allowed)
// and w_max > 0 is finite.
void validate(const AwrSettings& settings);

// The per-decision quantities, in LearningData's decision order (LearningData::observation).
struct AwrWeights {
  std::vector<double> return_to_go;  // G
  std::vector<double> baseline;      // V(o_j) of the deciding agent
  std::vector<double> advantage;     // A = G - V
  std::vector<double> weight;        // w
  double scale = 0.0;                // s, the RMS of A
};
AwrWeights awr_weights(const LearningData& train, const AwrSettings& settings);

// The learned controller (one node per agent); the valid sets come from the data (format 2).
JointController awr_controller(const LearningData& train, const AwrSettings& settings = {});

}  // namespace learning

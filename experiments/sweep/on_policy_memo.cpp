#include "experiments/sweep/on_policy_memo.hpp"

#include <cstring>

#include "learning/memory_estimate.hpp"

namespace experiments {

namespace {

// Bit for bit (so -0.0 differs from 0.0 and a NaN equals the same NaN): exactly what the
// digest sees.
template <class M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0);
}

}  // namespace

bool same_controller(const learning::JointController& a, const learning::JointController& b) {
  if (a.agents.size() != b.agents.size() || a.scenario_hash != b.scenario_hash || a.agent_types != b.agent_types)
    return false;
  for (std::size_t n = 0; n < a.agents.size(); ++n) {
    const learning::Controller &x = a.agents[n], &y = b.agents[n];
    if (!(x.shape == y.shape) || !same_bits(x.mu, y.mu) || !same_bits(x.lambda0, y.lambda0) ||
        !same_bits(x.delta, y.delta) || !same_bits(x.lambda, y.lambda))
      return false;
  }
  return true;
}

bool OnPolicyKey::operator==(const OnPolicyKey& o) const {
  return digest == o.digest && seed == o.seed && episodes == o.episodes && same_controller(controller, o.controller);
}

OnPolicyResult OnPolicyMemo::get(const learning::JointController& controller, std::uint64_t seed,
                                 std::size_t episodes, const std::function<OnPolicyResult()>& compute) {
  return memo_.get(OnPolicyKey{controller_digest(controller), controller, seed, episodes},
                   learning::controller_bytes(controller),
                   compute);
}

}  // namespace experiments

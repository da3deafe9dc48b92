#include "experiments/sweep/on_policy_memo.hpp"

#include <cstring>
#include <vector>

namespace experiments {

namespace {

// 64-bit FNV-1a over raw words.
struct Digest {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add(std::uint64_t word) {
    for (int i = 0; i < 8; ++i) {
      h ^= (word >> (8 * i)) & 0xffU;
      h *= 0x100000001b3ULL;
    }
  }
  void add(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    add(bits);
  }
  template <class M>
  void add_matrix(const M& m) {
    add(static_cast<std::uint64_t>(m.rows()));
    add(static_cast<std::uint64_t>(m.cols()));
    for (Eigen::Index i = 0; i < m.size(); ++i) add(m.data()[i]);
  }
};

// Bit for bit (so -0.0 differs from 0.0 and a NaN equals the same NaN): exactly what the
// digest sees.
template <class M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0);
}

}  // namespace

std::uint64_t controller_digest(const learning::JointController& controller) {
  Digest d;
  d.add(static_cast<std::uint64_t>(controller.agents.size()));
  for (const learning::Controller& c : controller.agents) {
    d.add(static_cast<std::uint64_t>(c.nodes()));
    d.add(static_cast<std::uint64_t>(c.observations()));
    d.add(static_cast<std::uint64_t>(c.actions()));
    d.add_matrix(c.mu);
    d.add_matrix(c.lambda0);
    d.add_matrix(c.delta);
    d.add_matrix(c.lambda);
  }
  return d.h;
}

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

std::size_t controller_bytes(std::span<const learning::ControllerShape> shapes) {
  std::size_t doubles = 0;
  for (const auto& s : shapes) {
    const auto Q = static_cast<std::size_t>(s.nodes), O = static_cast<std::size_t>(s.observations),
               A = static_cast<std::size_t>(s.actions);
    doubles += Q + Q * A + O * Q * Q + O * Q * A;  // mu, lambda0, delta, lambda
  }
  return doubles * sizeof(double);
}

std::size_t controller_bytes(const learning::JointController& controller) {
  std::vector<learning::ControllerShape> shapes;
  for (const auto& c : controller.agents) shapes.push_back(c.shape);
  return controller_bytes(shapes);
}

bool OnPolicyKey::operator==(const OnPolicyKey& o) const {
  return digest == o.digest && seed == o.seed && episodes == o.episodes && same_controller(controller, o.controller);
}

OnPolicyResult OnPolicyMemo::get(const learning::JointController& controller, std::uint64_t seed,
                                 std::size_t episodes, const std::function<OnPolicyResult()>& compute) {
  return memo_.get(OnPolicyKey{controller_digest(controller), controller, seed, episodes}, controller_bytes(controller),
                   compute);
}

}  // namespace experiments

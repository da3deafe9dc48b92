#include "experiments/controller_fingerprint.hpp"

#include "engine/hash.hpp"

namespace experiments {

namespace {

template <class M>
void add_matrix(engine::Fnv1a& d, const M& m) {
  d.add_word(static_cast<std::uint64_t>(m.rows()));
  d.add_word(static_cast<std::uint64_t>(m.cols()));
  for (Eigen::Index i = 0; i < m.size(); ++i) d.add_double(m.data()[i]);
}

}  // namespace

std::uint64_t controller_digest(const learning::JointController& controller) {
  engine::Fnv1a d;
  d.add_word(static_cast<std::uint64_t>(controller.agents.size()));
  for (const learning::Controller& c : controller.agents) {
    d.add_word(static_cast<std::uint64_t>(c.nodes()));
    d.add_word(static_cast<std::uint64_t>(c.observations()));
    d.add_word(static_cast<std::uint64_t>(c.actions()));
    add_matrix(d, c.mu);
    add_matrix(d, c.lambda0);
    add_matrix(d, c.delta);
    add_matrix(d, c.lambda);
  }
  return d.value;
}

std::string controller_fingerprint(const learning::JointController& controller) {
  return engine::hex64(controller_digest(controller));
}

}  // namespace experiments

#include "learning/valid_sets.hpp"

#include <stdexcept>
#include <string>

namespace learning {

namespace {

// Dirichlet(1) over the entries of `row` whose mask is set; the others 0.
void restricted_dirichlet(double* row, const std::uint8_t* mask, int size, engine::RandomStream& stream,
                          std::vector<double>& scratch) {
  scratch.clear();
  for (int m = 0; m < size; ++m)
    if (mask[m]) scratch.push_back(0.0);
  if (scratch.empty()) throw std::invalid_argument("restricted sampling: a row has no valid entry");
  stream.dirichlet(1.0, std::span<double>(scratch.data(), scratch.size()));
  std::size_t i = 0;
  for (int m = 0; m < size; ++m) row[m] = mask[m] ? scratch[i++] : 0.0;
}

// Masks `row` to `mask` and renormalizes in place; uniform over the mask if no mass is left.
void project_row(double* row, const std::uint8_t* mask, int size) {
  double sum = 0.0;
  int valid = 0;
  for (int m = 0; m < size; ++m) {
    if (mask[m]) {
      sum += row[m];
      ++valid;
    } else {
      row[m] = 0.0;
    }
  }
  for (int m = 0; m < size; ++m)
    if (mask[m]) row[m] = sum > 0.0 ? row[m] / sum : 1.0 / valid;
}

}  // namespace

std::vector<ActionRestriction> action_restrictions(const LearningData& data) {
  std::vector<ActionRestriction> out;
  if (!data.has_valid_sets()) return out;
  for (int n = 0; n < data.agents; ++n) {
    const auto un = static_cast<std::size_t>(n);
    out.push_back({data.valid[un], data.initial_valid[un]});
  }
  return out;
}

Controller sample_restricted_controller(ControllerShape shape, const ActionRestriction* restriction,
                                        engine::RandomStream& stream) {
  if (restriction == nullptr) return sample_controller(shape, stream);
  const auto M = static_cast<std::size_t>(shape.actions);
  if (restriction->lambda.size() != static_cast<std::size_t>(shape.observations) * M || restriction->lambda0.size() != M)
    throw std::invalid_argument("restricted sampling: the valid sets do not match the controller's sizes");
  Controller c(shape);
  std::vector<double> scratch;
  stream.dirichlet(1.0, std::span<double>(c.mu.data(), static_cast<std::size_t>(c.mu.size())));
  for (int q = 0; q < shape.nodes; ++q)
    restricted_dirichlet(c.lambda0.row(q).data(), restriction->lambda0.data(), shape.actions, stream, scratch);
  for (Eigen::Index r = 0; r < c.delta.rows(); ++r)
    stream.dirichlet(1.0, std::span<double>(c.delta.row(r).data(), static_cast<std::size_t>(shape.nodes)));
  for (int o = 0; o < shape.observations; ++o)
    for (int q = 0; q < shape.nodes; ++q)
      restricted_dirichlet(c.lambda_block(o).row(q).data(),
                           restriction->lambda.data() + static_cast<std::size_t>(o) * M, shape.actions, stream, scratch);
  return c;
}

JointController sample_restricted_joint_controller(std::span<const ControllerShape> shapes,
                                                   std::span<const ActionRestriction> restrictions,
                                                   engine::RandomStream& stream) {
  if (!restrictions.empty() && restrictions.size() != shapes.size())
    throw std::invalid_argument("restricted sampling: one set of restrictions per agent expected");
  JointController j;
  j.agents.reserve(shapes.size());
  for (std::size_t n = 0; n < shapes.size(); ++n)
    j.agents.push_back(sample_restricted_controller(shapes[n], restrictions.empty() ? nullptr : &restrictions[n], stream));
  return j;
}

JointController executed_controller(const JointController& controller, const LearningData& data) {
  if (!data.has_valid_sets()) return controller;
  check_compatible(data, controller);
  JointController out = controller;
  for (int n = 0; n < data.agents; ++n) {
    const auto un = static_cast<std::size_t>(n);
    if (!data.initial_valid_common[un])
      throw std::invalid_argument("agent " + std::to_string(n) +
                                  ": the decision-0 observations of the data have different initiation sets, so "
                                  "lambda0 cannot be projected onto one of them");
    Controller& c = out.agents[un];
    const int Q = c.nodes(), M = c.actions();
    for (int q = 0; q < Q; ++q) project_row(c.lambda0.row(q).data(), data.initial_valid[un].data(), M);
    for (int o = 0; o < c.observations(); ++o)
      for (int q = 0; q < Q; ++q)
        project_row(c.lambda_block(o).row(q).data(),
                    data.valid[un].data() + static_cast<std::size_t>(o) * static_cast<std::size_t>(M), M);
  }
  return out;
}

void set_uniform_over_valid(Eigen::Ref<Eigen::RowVectorXd> row, const std::uint8_t* mask) {
  const auto M = row.size();
  Eigen::Index valid = 0;
  if (mask)
    for (Eigen::Index m = 0; m < M; ++m) valid += mask[m] ? 1 : 0;
  if (valid == 0) {
    row.setConstant(1.0 / static_cast<double>(M));
    return;
  }
  row.setZero();
  for (Eigen::Index m = 0; m < M; ++m)
    if (mask[m]) row(m) = 1.0 / static_cast<double>(valid);
}

}  // namespace learning

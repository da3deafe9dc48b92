#include "experiments/sweep/algorithms.hpp"

#include <stdexcept>

#include "learning/learner_registry.hpp"

namespace experiments {

const std::vector<AlgorithmInfo>& sweep_algorithms() {
  static const std::vector<AlgorithmInfo> table = [] {
    std::vector<AlgorithmInfo> t;
    for (const learning::Learner* l : learning::learners()) {
      const auto selections = l->selections();
      t.push_back({l->name(), l, selections.empty() ? "" : selections.front()});
    }
    for (const learning::Learner* l : learning::learners()) {
      const auto selections = l->selections();
      for (std::size_t i = 1; i < selections.size(); ++i) t.push_back({l->name() + "-" + selections[i], l, selections[i]});
    }
    return t;
  }();
  return table;
}

const AlgorithmInfo& info(Algorithm a) { return sweep_algorithms().at(static_cast<std::size_t>(a.id)); }
const learning::Learner& learner_of(Algorithm a) { return *info(a).learner; }
const char* algorithm_name(Algorithm a) { return info(a).name.c_str(); }

std::optional<Algorithm> parse_algorithm(const std::string& name) {
  const auto& t = sweep_algorithms();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].name == name) return Algorithm{static_cast<int>(i)};
  return std::nullopt;
}

Algorithm algorithm_named(const std::string& name) {
  if (const auto a = parse_algorithm(name)) return *a;
  throw std::logic_error("no registered algorithm \"" + name + "\"");
}

std::optional<Algorithm> algorithm_of(const learning::Learner& learner, const std::string& selection) {
  const auto& t = sweep_algorithms();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].learner == &learner && t[i].selection == selection) return Algorithm{static_cast<int>(i)};
  return std::nullopt;
}

std::vector<std::string> config_algorithm_names() {
  std::vector<std::string> names;
  for (const auto& a : sweep_algorithms()) {
    names.push_back(a.name);
    if (!a.selection.empty() && a.name == a.learner->name()) names.push_back(a.name + "-" + a.selection);
  }
  return names;
}

bool is_isem(Algorithm a) { return learner_of(a).has_slots(); }
const char* selection_name(Algorithm a) { return info(a).selection.c_str(); }
bool has_nodes(Algorithm a) { return learner_of(a).has_nodes(); }

std::string learner_label(Algorithm a) {
  const learning::Learner& l = learner_of(a);
  std::string label = l.label_with(info(a).selection);
  if (l.beyond_paper()) label += l.needs_simulator() ? " (beyond the paper, simulates)" : " (beyond the paper)";
  return label;
}

}  // namespace experiments

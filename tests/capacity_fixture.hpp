#pragma once
// A scenario where one robot of capacity 2 can carry two victims (tests/data/sar-capacity2.json):
// the committed sar.json with only site 1 holding victims (two of them, decaying slowly, so
// that none dies) and one robot of type "heavy", a variant of the UGV written as JSON only
// ("model": "ugv" with carry_capacity 2). And a scripted policy that plays macro-actions by label, in order.
// Shared by tests/models (observations, initiation sets, the expert) and tests/experiments
// (trace, SVG and HTML replay).
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/policy.hpp"
#include "models/scenario.hpp"

namespace capacity_fixture {

// tests/data/sar-capacity2.json; rule: the heavy type's "expert_when_partly_loaded", or ""
// for the file's (the default).
inline nlohmann::json capacity_json(const std::string& rule = "") {
  std::ifstream in(std::string(MACDEC_SOURCE_DIR) + "/tests/data/sar-capacity2.json");
  nlohmann::json j = nlohmann::json::parse(in);
  if (!rule.empty()) j["robot_types"]["heavy"]["expert_when_partly_loaded"] = rule;
  return j;
}

inline models::Scenario capacity_scenario(const std::string& rule = "") {
  return models::parse_scenario(capacity_json(rule).dump(), "capacity.json");
}

// Plays `script` (macro-action labels, e.g. "GoToSite(1)", "PickUp") one decision at a time;
// throws when the next one is not valid (or the script is over).
class Scripted final : public models::Policy {
 public:
  Scripted(const models::Scenario& s, std::vector<std::string> script) : scenario_(s), script_(std::move(script)) {}
  void begin_episode(const models::EpisodeInfo&) override { next_ = 0; }
  models::PolicyChoice decide(const models::DecisionContext& c) override {
    if (next_ >= script_.size()) throw std::logic_error("script over");
    const auto mas = scenario_.robot_type(c.robot).macro_actions();
    for (std::size_t m = 0; m < mas.size(); ++m)
      if (models::macro_action_name(mas[m]) == script_[next_]) {
        if (!c.valid[m]) throw std::logic_error(script_[next_] + " is not valid at decision " + std::to_string(next_));
        ++next_;
        return {static_cast<int>(m), 1.0};
      }
    throw std::logic_error("no macro-action " + script_[next_]);
  }

 private:
  const models::Scenario& scenario_;
  std::vector<std::string> script_;
  std::size_t next_ = 0;
};

// Go to site 1, pick up twice, bring both home; then go to site 2 (the episode ends when
// both are delivered, before that).
inline const std::vector<std::string> kTwoVictims = {"GoToSite(1)", "PickUp", "PickUp", "GoToMuster", "GoToSite(2)"};

}  // namespace capacity_fixture

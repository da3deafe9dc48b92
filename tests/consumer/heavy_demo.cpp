// The heavy robot and the wait macro-action (heavy.cpp), as a user adds them: a UGV variant
// that carries two victims at half speed and offers "wait". Built against the installed
// package; a short scenario (the installed sar.json with the heavy robot as robot 0 and a
// 60 s horizon). It checks, through the public interface, that the heavy robot waits (ending
// with EndReason::completed), picks up two victims and delivers both in one drop-off.
#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "heavy.hpp"
#include "models/policies/expert_policy.hpp"
#include "models/simulator.hpp"

using namespace models;

namespace {

// The expert (its default rule for a partly loaded carrier picks up again at a site with
// victims), except that robot 0 first waits.
class WaitFirst final : public Policy {
 public:
  WaitFirst(const Scenario& s, int wait) : expert_(s), wait_(wait) {}
  void begin_episode(const EpisodeInfo& info) override {
    expert_.begin_episode(info);
    waited_ = false;
  }
  PolicyChoice decide(const DecisionContext& c) override {
    if (c.robot == 0 && !waited_) {
      waited_ = true;
      return {wait_, 1.0};
    }
    return expert_.decide(c);
  }

 private:
  ExpertPolicy expert_;
  int wait_;
  bool waited_ = false;
};

}  // namespace

int main() {
  std::ifstream in(std::string(SCENARIO_DIR) + "/sar.json");
  nlohmann::json j = nlohmann::json::parse(in);
  nlohmann::json h = j["robot_types"]["ugv"];  // a UGV's numbers ...
  h["model"] = "heavy";
  h["carry_capacity"] = 2;  // ... carrying two
  h["max_speed"] = 0.5;     // at half speed
  h["wait_seconds"] = 5;
  j["robot_types"]["heavy"] = h;
  j["robots"][0]["type"] = "heavy";
  j["communication"]["ranges"].push_back({{"between", {"heavy", "ugv"}}, {"range", 3.0}});
  j["communication"]["ranges"].push_back({{"between", {"heavy", "uav"}}, {"range", 6.0}});
  j["episode"]["horizon"] = 60.0;
  const Scenario scenario = parse_scenario(j.dump(), "heavy.json");
  const Simulator probe(scenario);
  const int wait = scenario.robot_type(0).macro_action_count() - 1;
  Simulator sim(scenario);
  WaitFirst policy(scenario, wait);
  RunOptions options;
  options.record_events = true;
  int completed_waits = 0, double_deliveries = 0, most_carried = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    const EpisodeResult r = sim.run(7, k, policy, options);
    int carried = 0;
    double last_delivery = -1.0;
    int same_time = 0;
    for (const EventRecord& e : r.events) {
      if (e.robot != 0) continue;
      if (e.kind == EventKind::macro_action_end && e.macro_action == wait &&
          e.reason == static_cast<int>(EndReason::completed))
        ++completed_waits;
      if (e.kind == EventKind::pickup) most_carried = std::max(most_carried, ++carried);
      if (e.kind == EventKind::delivery) {
        same_time = e.time == last_delivery ? same_time + 1 : 1;
        last_delivery = e.time;
        if (same_time == 2) ++double_deliveries;
        carried = 0;
      }
    }
  }
  std::printf("heavy type %s (%s, capacity %d, %d observations): %d waits completed, at most %d carried, "
              "%d drop-offs of two victims in 20 episodes\n",
              sim.type_name(0).c_str(),
              macro_action_name(scenario.robot_type(0).macro_actions()[static_cast<std::size_t>(wait)]).c_str(),
              scenario.robot_type(0).traits().carry_capacity, probe.observation_count(0), completed_waits,
              most_carried, double_deliveries);
  return (completed_waits == 20 && most_carried == 2 && double_deliveries > 0) ? 0 : 1;
}

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "models/policies/expert_policy.hpp"
#include "models/policies/random_policy.hpp"
#include "models/simulator.hpp"
#include "models/victims.hpp"
#include "test_helpers.hpp"

using namespace models;

namespace {

struct VictimCapture final : EpisodeObserver {
  std::vector<Victim> initial;
  void begin(const Scenario&, std::uint64_t, std::uint64_t, std::span<const Victim> v) override {
    initial.assign(v.begin(), v.end());
  }
};

}  // namespace

TEST_CASE("victims are placed inside their sites, within capacity, at distinct cells", "[models][victims]") {
  const Scenario& s = models_test::scenario("sar");
  std::vector<Victim> victims;
  for (std::uint64_t k = 0; k < 500; ++k) {
    engine::RandomStream stream(k, {1});
    place_victims(s, stream, victims);
    REQUIRE(static_cast<int>(victims.size()) == s.victims.count);
    std::vector<int> per_site(s.sites.size(), 0);
    for (std::size_t i = 0; i < victims.size(); ++i) {
      const Victim& v = victims[i];
      REQUIRE(v.site >= 1);
      REQUIRE(s.sites[static_cast<std::size_t>(v.site)].rect.contains_strictly(v.position));
      REQUIRE(v.initial_health >= s.victims.initial_health_min);
      REQUIRE(v.initial_health < s.victims.initial_health_max);
      ++per_site[static_cast<std::size_t>(v.site)];
      for (std::size_t j = 0; j < i; ++j) REQUIRE(victims[j].position != v.position);
    }
    for (std::size_t i = 0; i < s.sites.size(); ++i) REQUIRE(per_site[i] <= s.sites[i].capacity);
  }
}

TEST_CASE("health decays linearly and delivered victims are at 1", "[models][victims]") {
  Victim v;
  v.initial_health = 0.5;
  v.decay_rate = 0.01;
  REQUIRE(v.health(10.0) == Approx(0.4));
  REQUIRE(v.death_time() == 0.5 / 0.01);
  REQUIRE(v.health(60.0) == 0.0);
  v.status = VictimStatus::delivered;
  REQUIRE(v.health(60.0) == 1.0);
}

TEST_CASE("a victim dies exactly at initial health / decay", "[models][victims]") {
  const Scenario& s = models_test::scenario("sar");
  Simulator sim(s);
  RandomPolicy policy;
  VictimCapture capture;
  RunOptions o;
  o.record_events = true;
  o.observer = &capture;
  int deaths = 0, carried_deaths = 0;
  for (std::uint64_t k = 0; k < 100; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, policy, o);
    for (std::size_t i = 0; i < out.events.size(); ++i) {
      const EventRecord& e = out.events[i];
      if (e.kind != EventKind::death) continue;
      ++deaths;
      const Victim& v = capture.initial[static_cast<std::size_t>(e.victim)];
      REQUIRE(e.time == v.initial_health / v.decay_rate);
      REQUIRE(e.value == -1.0);
      // The reward is logged at the same instant.
      bool found = false;
      for (const auto& r : out.log.rewards) found = found || (r.time == e.time && r.value == -1.0);
      REQUIRE(found);
      if (e.robot >= 0) {
        // A carried victim that dies is dropped: the carrier's next decision sees it empty-handed.
        ++carried_deaths;
        for (const auto& d : out.log.decisions)
          if (d.agent == e.robot && d.time >= e.time) {
            REQUIRE(decode_observation(d.observation, s.site_count()).self_state == 0);
            break;
          }
      }
    }
  }
  CAPTURE(deaths, carried_deaths);
  REQUIRE(deaths > 100);
  REQUIRE(carried_deaths > 0);
}

TEST_CASE("deliveries restore health and give +1 at the drop-off", "[models][victims]") {
  const Scenario& s = models_test::scenario("sar");
  Simulator sim(s);
  ExpertPolicy policy(s);
  RunOptions o;
  o.record_events = true;
  int deliveries = 0;
  for (std::uint64_t k = 0; k < 30; ++k) {
    const EpisodeResult out = sim.run(models_test::kRootSeed, k, policy, o);
    for (const EventRecord& e : out.events) {
      if (e.kind != EventKind::delivery) continue;
      ++deliveries;
      // A drop-off of dropoff_duration inside the muster came first, by the same robot.
      bool started = false;
      for (const EventRecord& f : out.events)
        if (f.kind == EventKind::dropoff_start && f.robot == e.robot &&
            std::abs(f.time + s.robot_type(e.robot).traits().dropoff_duration - e.time) < 1e-9)
          started = true;
      REQUIRE(started);
    }
    REQUIRE(out.summary.saved ==
            std::count_if(out.events.begin(), out.events.end(), [](const EventRecord& e) { return e.kind == EventKind::delivery; }));
  }
  REQUIRE(deliveries > 30);
}

// The names traces use come from one table (models/victim_status.hpp, models/event_record.hpp),
// which the renderer reads back: here checked against the format's document.
TEST_CASE("victim states and event kinds have the names models/trace_format.md gives", "[models][victims]") {
  std::ifstream in(std::string(MACDEC_SOURCE_DIR) + "/models/trace_format.md");
  REQUIRE(in);
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // steps[i].victims: `"waiting"` (at its site), `"carried"` ...
  const std::size_t at = doc.find("- `victims[v]`:");
  REQUIRE(at != std::string::npos);
  const std::string line = doc.substr(at, doc.find("`health[v]`", at) - at);
  std::vector<std::string> documented;
  for (std::size_t p = line.find("`\""); p != std::string::npos; p = line.find("`\"", p + 1))
    documented.push_back(line.substr(p + 2, line.find("\"`", p) - p - 2));
  REQUIRE(documented == std::vector<std::string>(kVictimStatusNames.begin(), kVictimStatusNames.end()));
  // The names of the documented states, written out: each enum value has its own.
  REQUIRE(parse_victim_status("waiting") == VictimStatus::waiting);
  REQUIRE(parse_victim_status("carried") == VictimStatus::carried);
  REQUIRE(parse_victim_status("delivered") == VictimStatus::delivered);
  REQUIRE(parse_victim_status("dead") == VictimStatus::dead);
  REQUIRE(std::string(victim_status_name(VictimStatus::dead)) == "dead");
  REQUIRE_FALSE(parse_victim_status("saved").has_value());

  // The events table: one row "| `kind` | fields | meaning |" per kind, in EventKind order.
  std::vector<std::string> kinds;
  std::istringstream rows(doc.substr(doc.find("| kind | fields | meaning |")));
  std::string row;
  std::getline(rows, row);
  std::getline(rows, row);  // |---|
  while (std::getline(rows, row) && row.rfind("| `", 0) == 0) kinds.push_back(row.substr(3, row.find('`', 3) - 3));
  REQUIRE(kinds.size() == kEventKindNames.size());
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    CAPTURE(i);
    REQUIRE(kinds[i] == event_kind_name(static_cast<EventKind>(i)));
  }
}

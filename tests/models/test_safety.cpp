// Over 1000 random-policy episodes: no two UGVs overlap by more than 5% of their combined
// radius, no UGV enters a wall (its body may not reach into a wall, or through the world
// boundary, by more than 5% of its radius: the same tolerance as between robots), no UGV turns
// faster than its speed / minimum turning radius allows. Checked at every event time (at
// least every control tick, 0.1 s).
#include <catch2/catch.hpp>

#include <cmath>

#include "models/policies/random_policy.hpp"
#include "models/robots/ugv.hpp"
#include "models/simulator.hpp"
#include "test_helpers.hpp"

using namespace models;

namespace {

struct SafetyChecker final : EpisodeObserver {
  const Scenario* scenario = nullptr;
  double worst_overlap = 0.0;       // overlap / combined radius
  double worst_wall = 0.0;          // penetration into a wall / radius
  double worst_boundary = 0.0;      // penetration through the world boundary / radius
  double worst_turn_excess = 0.0;   // |turn rate| - speed / r_min
  double worst_speed_excess = 0.0;  // speed - max speed
  long long checks = 0;

  void begin(const Scenario& s, std::uint64_t, std::uint64_t, std::span<const Victim>) override { scenario = &s; }

  void step(double, bool, std::span<const RobotSnapshot> robots, std::span<const Victim>) override {
    ++checks;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      const auto* ugv = dynamic_cast<const UgvBody*>(robots[i].body);
      if (!ugv) continue;
      const double r = ugv->type().traits().radius;
      const Vec2 p = robots[i].pose.position;
      for (std::size_t j = i + 1; j < robots.size(); ++j) {
        const auto* other = dynamic_cast<const UgvBody*>(robots[j].body);
        if (!other) continue;
        const double combined = r + other->type().traits().radius;
        const double overlap = combined - (p - robots[j].pose.position).norm();
        worst_overlap = std::max(worst_overlap, overlap / combined);
      }
      for (const Rect& w : scenario->walls) worst_wall = std::max(worst_wall, (r - w.distance(p)) / r);
      const Rect& b = scenario->world;
      const double inside = std::min({p.x() - b.x0, b.x1 - p.x(), p.y() - b.y0, b.y1 - p.y()});
      worst_boundary = std::max(worst_boundary, (r - inside) / r);
      const auto& c = ugv->control();
      const auto& limits = ugv->type().params().navigator.limits;
      worst_turn_excess = std::max(worst_turn_excess, std::abs(c.turn_rate) - c.speed / limits.min_turning_radius);
      worst_speed_excess = std::max(worst_speed_excess, c.speed - limits.max_speed);
    }
  }
};

void check_variant(const char* name, int episodes) {
  const Scenario& s = models_test::scenario(name);
  Simulator sim(s);
  RandomPolicy policy;
  SafetyChecker checker;
  RunOptions options;
  options.observer = &checker;
  EpisodeResult out;
  for (int k = 0; k < episodes; ++k) sim.run(models_test::kRootSeed, static_cast<std::uint64_t>(k), policy, options, out);
  CAPTURE(name, models_test::kRootSeed, checker.checks, checker.worst_overlap, checker.worst_wall,
          checker.worst_boundary, checker.worst_turn_excess);
  REQUIRE(checker.checks > 500 * episodes);  // at least every control tick (0.1 s)
  REQUIRE(checker.worst_overlap <= 0.05);
  REQUIRE(checker.worst_wall <= 0.05);
  REQUIRE(checker.worst_boundary <= 0.05);
  REQUIRE(checker.worst_turn_excess <= 1e-9);
  REQUIRE(checker.worst_speed_excess <= 1e-12);
}

}  // namespace

TEST_CASE("1000 random episodes with obstacles: UGVs do not overlap, enter walls or out-turn their limits",
          "[models][safety]") {
  check_variant("sar-obstacles", 1000);
}

TEST_CASE("random episodes without obstacles: UGVs do not overlap or leave the world", "[models][safety]") {
  check_variant("sar", 200);
}

#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/random_stream.hpp"
#include "models/motion/orca.hpp"

using models::motion::cross;
using models::motion::linear_program2;
using models::motion::OrcaLine;
using models::motion::OrcaNeighbor;
using models::motion::OrcaParams;
using models::motion::OrcaWorkspace;
using models::motion::Rect;
using models::motion::Vec2;

namespace {

struct Agent {
  Vec2 position, velocity, goal;
  double radius, max_speed;
};

// One synchronous ORCA step for every agent (new velocities from the old state, then an
// Euler move), preferred velocity straight at the goal, slowing within 1 m of it.
void step_all(std::vector<Agent>& agents, std::span<const Rect> walls, const OrcaParams& params, double dt,
              OrcaWorkspace& ws, std::vector<Vec2>& new_velocity) {
  std::vector<OrcaNeighbor> others;
  new_velocity.resize(agents.size());
  for (std::size_t i = 0; i < agents.size(); ++i) {
    others.clear();
    for (std::size_t j = 0; j < agents.size(); ++j)
      if (j != i) others.push_back({agents[j].position, agents[j].velocity, agents[j].radius});
    const Agent& a = agents[i];
    const Vec2 to_goal = a.goal - a.position;
    const double d = to_goal.norm();
    const Vec2 preferred = d > 1e-9 ? Vec2(to_goal / d * a.max_speed * std::min(1.0, d)) : Vec2(Vec2::Zero());
    new_velocity[i] = models::motion::orca_velocity(a.position, a.velocity, a.radius, a.max_speed, preferred, others,
                                                    walls, params, dt, ws);
  }
  for (std::size_t i = 0; i < agents.size(); ++i) {
    agents[i].velocity = new_velocity[i];
    agents[i].position += dt * new_velocity[i];
  }
}

double worst_overlap_fraction(const std::vector<Agent>& agents) {
  double worst = 0.0;
  for (std::size_t i = 0; i < agents.size(); ++i)
    for (std::size_t j = i + 1; j < agents.size(); ++j) {
      const double combined = agents[i].radius + agents[j].radius;
      const double overlap = combined - (agents[i].position - agents[j].position).norm();
      worst = std::max(worst, overlap / combined);
    }
  return worst;
}

bool satisfies(std::span<const OrcaLine> lines, const Vec2& v, double tol) {
  for (const OrcaLine& l : lines)
    if (cross(l.direction, l.point - v) > tol) return false;
  return true;
}

}  // namespace

TEST_CASE("ORCA: two agents head-on pass each other without touching and reach their goals", "[orca]") {
  std::vector<Agent> agents{{{-5.0, 0.0}, Vec2::Zero(), {5.0, 0.0}, 0.3, 1.0},
                            {{5.0, 0.0}, Vec2::Zero(), {-5.0, 0.0}, 0.3, 1.0}};
  const OrcaParams params;
  OrcaWorkspace ws;
  std::vector<Vec2> nv;
  double min_dist = 1e9, max_side = 0.0;
  for (int k = 0; k < 250; ++k) {
    step_all(agents, {}, params, 0.1, ws, nv);
    min_dist = std::min(min_dist, (agents[0].position - agents[1].position).norm());
    max_side = std::max(max_side, std::abs(agents[0].position.y()));
  }
  CHECK(min_dist >= 0.95 * 0.6);
  CHECK(max_side > 0.1);  // they did swerve (the symmetric case is broken by the leg choice)
  // Mirror symmetry: each swerves to its own right, so the pair stays point-symmetric.
  CHECK((agents[0].position + agents[1].position).norm() < 1e-6);
  CHECK((agents[0].position - agents[0].goal).norm() < 0.05);
  CHECK((agents[1].position - agents[1].goal).norm() < 0.05);
}

TEST_CASE("ORCA: without neighbours or walls the result is the preferred velocity, clipped", "[orca]") {
  const OrcaParams params;
  const Vec2 p(1.0, 2.0), v(0.3, -0.2);
  CHECK((models::motion::orca_velocity(p, v, 0.3, 1.0, Vec2(0.3, 0.4), {}, {}, params, 0.1) - Vec2(0.3, 0.4)).norm() ==
        Approx(0.0).margin(1e-15).epsilon(0));
  CHECK((models::motion::orca_velocity(p, v, 0.3, 1.0, Vec2(3.0, 4.0), {}, {}, params, 0.1) - Vec2(0.6, 0.8)).norm() ==
        Approx(0.0).margin(1e-12).epsilon(0));
  // A neighbour beyond neighbor_distance and a wall beyond reach change nothing.
  const OrcaNeighbor far{{1.0 + 3.5, 2.0}, {-1.0, 0.0}, 0.3};
  const Rect far_wall{10.0, 11.0, 0.0, 5.0};
  CHECK((models::motion::orca_velocity(p, v, 0.3, 1.0, Vec2(1.0, 0.0), std::span(&far, 1), std::span(&far_wall, 1),
                                       params, 0.1) -
         Vec2(1.0, 0.0))
            .norm() == Approx(0.0).margin(1e-15).epsilon(0));
}

TEST_CASE("ORCA: the 2-D LP returns the feasible point nearest the preferred velocity", "[orca]") {
  // Random constraint sets from random scenarios; check feasibility, unchanged-if-feasible,
  // and optimality against a brute-force scan of the speed disc.
  const std::uint64_t seed = 20240517;
  INFO("root seed " << seed);
  engine::RandomStream rng(seed, {1});
  const OrcaParams params;
  OrcaWorkspace ws;
  int feasible_cases = 0, unchanged_cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec2 p(0.0, 0.0);
    const Vec2 v(rng.uniform(-1, 1), rng.uniform(-1, 1));
    std::vector<OrcaNeighbor> nbs;
    const int n = rng.uniform_int(1, 4);
    for (int i = 0; i < n; ++i) {
      Vec2 q;
      do q = Vec2(rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5));
      while (q.norm() < 0.7);
      nbs.push_back({q, Vec2(rng.uniform(-1, 1), rng.uniform(-1, 1)), 0.3});
    }
    const Vec2 pref(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5));
    const double max_speed = 1.0;
    models::motion::orca_lines(p, v, 0.3, max_speed, nbs, {}, params, 0.1, ws);
    const std::vector<OrcaLine> lines = ws.lines;
    Vec2 result;
    const std::size_t fail = linear_program2(lines, max_speed, pref, false, result);
    if (fail < lines.size()) continue;
    ++feasible_cases;
    REQUIRE(result.norm() <= max_speed + 1e-9);
    REQUIRE(satisfies(lines, result, 1e-9));
    const Vec2 via_api = models::motion::orca_velocity(p, v, 0.3, max_speed, pref, nbs, {}, params, 0.1);
    REQUIRE((via_api - result).norm() < 1e-12);
    if (pref.norm() <= max_speed && satisfies(lines, pref, 0.0)) {
      ++unchanged_cases;
      REQUIRE(result == pref);
    }
    // Brute force: no feasible grid point of the disc is nearer to pref.
    const double best = (result - pref).norm();
    for (double x = -1.0; x <= 1.0; x += 0.02)
      for (double y = -1.0; y <= 1.0; y += 0.02) {
        const Vec2 c(x, y);
        if (c.norm() <= max_speed && satisfies(lines, c, 0.0)) REQUIRE((c - pref).norm() >= best - 1e-9);
      }
  }
  CHECK(feasible_cases > 100);
  CHECK(unchanged_cases > 5);
}

TEST_CASE("ORCA: random multi-agent scenarios never overlap by more than 5% and respect max speed", "[orca]") {
  const std::uint64_t seed = 7;
  INFO("root seed " << seed);
  const OrcaParams params;
  OrcaWorkspace ws;
  std::vector<Vec2> nv;
  double worst_overlap = 0.0;
  for (std::uint64_t scenario = 0; scenario < 60; ++scenario) {
    engine::RandomStream rng(seed, {2, scenario});
    const int n = rng.uniform_int(2, 9);
    std::vector<Agent> agents;
    while (static_cast<int>(agents.size()) < n) {
      Agent a{{rng.uniform(0, 8), rng.uniform(0, 8)}, Vec2::Zero(), {rng.uniform(0, 8), rng.uniform(0, 8)},
              rng.uniform(0.2, 0.5), rng.uniform(0.5, 2.0)};
      bool ok = true;
      for (const Agent& b : agents)
        ok = ok && (a.position - b.position).norm() > a.radius + b.radius + 0.05 &&
             (a.goal - b.goal).norm() > a.radius + b.radius + 0.05;
      if (ok) agents.push_back(a);
    }
    for (int k = 0; k < 200; ++k) {
      step_all(agents, {}, params, 0.1, ws, nv);
      for (const Agent& a : agents) REQUIRE(a.velocity.norm() <= a.max_speed * (1.0 + 1e-9));
      const double o = worst_overlap_fraction(agents);
      INFO("scenario " << scenario << " step " << k);
      REQUIRE(o <= 0.05);
      worst_overlap = std::max(worst_overlap, o);
    }
  }
  WARN("worst overlap fraction over all scenarios: " << worst_overlap);
}

TEST_CASE("ORCA: agents driven at walls stay out of them, corners included", "[orca]") {
  const std::vector<Rect> walls{{4.0, 5.0, 0.0, 4.0}, {6.0, 9.0, 5.0, 5.5}};
  const OrcaParams params;
  OrcaWorkspace ws;
  std::vector<Vec2> nv;
  const std::uint64_t seed = 11;
  INFO("root seed " << seed);
  for (std::uint64_t scenario = 0; scenario < 40; ++scenario) {
    engine::RandomStream rng(seed, {3, scenario});
    // Start left of the first wall, goal to its right or behind the second one: the straight
    // preferred velocity points into a wall most of the way.
    std::vector<Agent> agents{{{rng.uniform(0.5, 3.0), rng.uniform(0.5, 5.5)}, Vec2::Zero(),
                               {rng.uniform(5.5, 9.0), rng.uniform(0.5, 7.0)}, 0.3, rng.uniform(0.5, 2.0)}};
    double min_clear = 1e9;
    for (int k = 0; k < 200; ++k) {
      step_all(agents, walls, params, 0.1, ws, nv);
      for (const Rect& w : walls) min_clear = std::min(min_clear, w.distance(agents[0].position));
      REQUIRE(std::isfinite(agents[0].position.x()));
    }
    INFO("scenario " << scenario);
    CHECK(min_clear >= 0.95 * 0.3);
  }
}

TEST_CASE("ORCA: an infeasible, crowded situation still gives a finite velocity within max speed", "[orca]") {
  // Eight neighbours overlapping the agent from all sides, all pushing inward.
  std::vector<OrcaNeighbor> nbs;
  for (int i = 0; i < 8; ++i) {
    const double a = i * std::numbers::pi / 4.0;
    const Vec2 dir(std::cos(a), std::sin(a));
    nbs.push_back({0.45 * dir, -0.8 * dir, 0.3});
  }
  const std::vector<Rect> walls{{-3.0, 3.0, 0.35, 1.0}};
  const Vec2 v = models::motion::orca_velocity(Vec2::Zero(), Vec2(0.5, 0.0), 0.3, 1.0, Vec2(0.0, 1.0), nbs, walls,
                                               OrcaParams{}, 0.1);
  CHECK(std::isfinite(v.x()));
  CHECK(std::isfinite(v.y()));
  CHECK(v.norm() <= 1.0 + 1e-9);
}

TEST_CASE("ORCA: the 3-D LP minimises the largest violation when the 2-D LP is infeasible", "[orca]") {
  const std::uint64_t seed = 5;
  INFO("root seed " << seed);
  engine::RandomStream rng(seed, {4});
  const OrcaParams params;
  OrcaWorkspace ws;
  std::vector<OrcaLine> scratch;
  int infeasible = 0;
  for (int trial = 0; trial < 400 && infeasible < 40; ++trial) {
    // Crowded: neighbours close around the agent, moving in random directions.
    std::vector<OrcaNeighbor> nbs;
    const int n = rng.uniform_int(3, 6);
    for (int i = 0; i < n; ++i) {
      const double a = rng.uniform(0.0, 2.0 * std::numbers::pi);
      nbs.push_back({rng.uniform(0.5, 0.9) * Vec2(std::cos(a), std::sin(a)),
                     Vec2(rng.uniform(-1, 1), rng.uniform(-1, 1)), 0.3});
    }
    const Vec2 v(rng.uniform(-1, 1), rng.uniform(-1, 1));
    models::motion::orca_lines(Vec2::Zero(), v, 0.3, 1.0, nbs, {}, params, 0.1, ws);
    const std::vector<OrcaLine> lines = ws.lines;
    Vec2 result;
    const std::size_t fail = linear_program2(lines, 1.0, Vec2(0.5, 0.0), false, result);
    if (fail == lines.size()) continue;
    ++infeasible;
    models::motion::linear_program3(lines, 0, fail, 1.0, result, scratch);
    auto worst = [&](const Vec2& c) {
      double w = -1e9;
      for (const OrcaLine& l : lines) w = std::max(w, cross(l.direction, l.point - c));
      return w;
    };
    REQUIRE(result.norm() <= 1.0 + 1e-9);
    // Brute force over the disc: the LP3 optimum is no worse than any grid point, and (the
    // worst violation being 1-Lipschitz) at most one grid diagonal better than the best one.
    double grid_best = 1e9;
    const double h = 0.01;
    for (double x = -1.0; x <= 1.0; x += h)
      for (double y = -1.0; y <= 1.0; y += h)
        if (x * x + y * y <= 1.0) grid_best = std::min(grid_best, worst(Vec2(x, y)));
    CHECK(worst(result) <= grid_best + 1e-9);
    CHECK(worst(result) >= grid_best - h * std::sqrt(2.0) - 1e-9);
    // orca_velocity takes the same route.
    const Vec2 api = models::motion::orca_velocity(Vec2::Zero(), v, 0.3, 1.0, Vec2(0.5, 0.0), nbs, {}, params, 0.1);
    CHECK((api - result).norm() < 1e-12);
  }
  CHECK(infeasible >= 20);
}

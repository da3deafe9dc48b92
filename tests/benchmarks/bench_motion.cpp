// Motion throughput: the per-control-event costs that bound the simulator's episode rate
// (UGV navigator control, Dubins and quadrotor flows, ORCA, path planning). Prints times per
// call; absolute numbers on shared machines are noisy.
#include <chrono>
#include <cstdio>

#include "bench_timer.hpp"
#include <vector>

#include "engine/continuous_system.hpp"
#include "engine/random_stream.hpp"
#include "models/motion/dubins_car.hpp"
#include "models/motion/orca.hpp"
#include "models/motion/path_planner.hpp"
#include "models/motion/quadrotor.hpp"
#include "models/motion/ugv_navigator.hpp"

using namespace models::motion;

namespace {
using bench::seconds;
}  // namespace

int main() {
  const Rect world{0.0, 20.0, 0.0, 10.0};
  const std::vector<Rect> walls{{8.5, 9.0, 2.0, 8.0}, {14.0, 14.5, 0.0, 5.5}};
  std::vector<Rect> orca_walls = walls;
  for (const Rect& b : boundary_walls(world)) orca_walls.push_back(b);
  const UgvNavigatorParams params;
  const PathPlanner planner(world, walls, params.radius + 0.15, 0.1);
  double sink = 0.0;

  // Three UGVs shuttling between far corners for 120 s simulated, repeatedly: navigator
  // control + exact Dubins integration per robot per 0.1 s control event.
  constexpr int kEpisodes = 200;
  long long controls = 0;
  const double t_nav = seconds([&] {
    for (int e = 0; e < kEpisodes; ++e) {
      std::vector<std::vector<double>> x{{1.5, 4.0, 0.0}, {1.5, 5.0, 0.0}, {1.5, 6.0, 0.0}};
      std::vector<DubinsCar> cars(3);
      std::vector<UgvNavigator> navs(3, UgvNavigator(params, &planner));
      std::vector<engine::RandomStream> streams{engine::RandomStream(e, {0}), engine::RandomStream(e, {1}),
                                                engine::RandomStream(e, {2})};
      const Vec2 goals[2] = {{18.0, 8.0}, {1.5, 5.0}};
      std::vector<OrcaNeighbor> nbs;
      std::vector<DubinsControl> next(3);
      for (int i = 0; i < 3; ++i) navs[static_cast<std::size_t>(i)].set_goal(goals[0]);
      for (int k = 0; k < 1200; ++k) {
        for (std::size_t i = 0; i < 3; ++i) {
          nbs.clear();
          for (std::size_t j = 0; j < 3; ++j)
            if (j != i) nbs.push_back({{x[j][0], x[j][1]}, cars[j].velocity(x[j][2]), params.radius});
          const Vec2 p(x[i][0], x[i][1]);
          if (navs[i].at_goal(p) || (k % 400 == 399)) navs[i].set_goal(goals[(k / 400 + 1) % 2]);
          next[i] = navs[i].control(p, x[i][2], cars[i].velocity(x[i][2]), nbs, orca_walls, 0.1, streams[i]);
          ++controls;
        }
        for (std::size_t i = 0; i < 3; ++i) {
          cars[i].set_control(next[i]);
          engine::integrate(cars[i], x[i], 0.1 * k, 0.1 * (k + 1));
        }
      }
      sink += x[0][0];
    }
  });

  constexpr int kCalls = 2'000'000;
  const DubinsCar car({0.8, 1.3});
  std::vector<double> x0{1.0, 2.0, 0.3}, x1(3);
  const double t_dubins = seconds([&] {
    for (int i = 0; i < kCalls; ++i) {
      car.flow(x0, 1e-7 * i, x1);
      sink += x1[0];
    }
  });
  NearHoverQuadrotor quad(QuadrotorParams{});
  quad.set_command({0.1, -0.2});
  std::vector<double> q0{0, 0, 1, 2, 0.05, 0.01}, q1(6);
  const double t_quad = seconds([&] {
    for (int i = 0; i < kCalls; ++i) {
      quad.flow(q0, 1e-7 * i, q1);
      sink += q1[0];
    }
  });
  const double t_quad_ctrl = seconds([&] {
    for (int i = 0; i < kCalls; ++i) {
      q0[0] = 1e-6 * i;
      const QuadrotorCommand c = waypoint_control(q0, Vec2(15.0, 3.0), QuadrotorParams{});
      sink += c.pitch;
    }
  });
  OrcaWorkspace ws;
  const std::vector<OrcaNeighbor> nbs{{{1.0, 0.5}, {-0.5, 0.0}, 0.3}, {{-0.8, 1.0}, {0.2, -0.4}, 0.3},
                                      {{0.5, -1.5}, {0.0, 0.6}, 0.3}};
  const double t_orca = seconds([&] {
    for (int i = 0; i < kCalls / 4; ++i) {
      const Vec2 v = orca_velocity({8.0, 5.0}, {0.5, 0.1}, 0.35, 1.0, {1.0, 1e-7 * i}, nbs, orca_walls, OrcaParams{},
                                   0.1, ws);
      sink += v.x();
    }
  });
  const double t_plan = seconds([&] {
    for (int i = 0; i < 20000; ++i) {
      const auto path = planner.plan({1.5, 5.0 + 1e-6 * i}, {18.0, 2.0});
      sink += path ? static_cast<double>(path->size()) : 0.0;
    }
  });

  std::printf("UGV navigator control + Dubins integrate: %.2f us per robot per control event (%lld events)\n",
              1e6 * t_nav / static_cast<double>(controls), controls);
  std::printf("  => 4 robots x 1200 events: %.2f ms per 120 s episode\n",
              4.0 * 1200.0 * 1e3 * t_nav / static_cast<double>(controls));
  std::printf("DubinsCar::flow: %.1f ns\n", 1e9 * t_dubins / kCalls);
  std::printf("NearHoverQuadrotor::flow: %.1f ns\n", 1e9 * t_quad / kCalls);
  std::printf("waypoint_control: %.1f ns\n", 1e9 * t_quad_ctrl / kCalls);
  std::printf("orca_velocity (3 neighbours, 6 walls): %.1f ns\n", 1e9 * t_orca / (kCalls / 4));
  std::printf("PathPlanner::plan (2 walls, across the world): %.2f us\n", 1e6 * t_plan / 20000);
  std::printf("(checksum %g)\n", sink);
  return 0;
}

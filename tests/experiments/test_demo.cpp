// `macdec demo`, the engine's domain-free example, checked against the unicycle's closed-form
// arcs rebuilt from the turn rates it prints, and against brute-force sampling of the region
// guard along them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/run_macdec.hpp"
#include "tests/test_temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

struct Pose {
  double x = 0.0, y = 0.0, heading = 0.0;
};

struct DemoLog {
  std::vector<double> control_times, turn_rates;
  std::vector<double> crossing_times;
  std::vector<Pose> crossing_points;  // heading unused
  std::vector<bool> enters;
  std::string done_line;
};

DemoLog run_demo(int seed, double duration, const fs::path& dir) {
  const fs::path out = dir / ("demo_" + std::to_string(seed) + ".txt");
  std::ostringstream args;
  args << "demo --seed " << seed << " --duration " << duration;
  REQUIRE(test_support::run_macdec(args.str(), out, dir / "err.txt") == 0);
  DemoLog log;
  std::ifstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("done:", 0) == 0) {
      log.done_line = line;
      continue;
    }
    double t = 0.0;
    char kind[16] = {};
    REQUIRE(std::sscanf(line.c_str(), "t=%lf %15s", &t, kind) == 2);
    const std::string k = kind;
    if (k == "control") {
      double w = 0.0;
      REQUIRE(std::sscanf(line.c_str() + line.find("turn_rate=") + 10, "%lf", &w) == 1);
      log.control_times.push_back(t);
      log.turn_rates.push_back(w);
    } else {
      REQUIRE((k == "enter" || k == "exit"));
      Pose p;
      REQUIRE(std::sscanf(line.c_str() + line.find('('), "(%lf, %lf)", &p.x, &p.y) == 2);
      log.crossing_times.push_back(t);
      log.crossing_points.push_back(p);
      log.enters.push_back(k == "enter");
    }
  }
  return log;
}

// The unicycle at unit speed from the origin, heading 0, turning at turn_rates[i] from
// control_times[i]: closed-form arcs.
Pose pose_at(const DemoLog& log, double t) {
  Pose p;
  for (std::size_t i = 0; i < log.control_times.size() && log.control_times[i] < t; ++i) {
    const double end = i + 1 < log.control_times.size() ? std::min(t, log.control_times[i + 1]) : t;
    const double dt = end - log.control_times[i], w = log.turn_rates[i];
    const double h1 = p.heading + w * dt;
    if (std::abs(w) < 1e-12) {
      p.x += dt * std::cos(p.heading);
      p.y += dt * std::sin(p.heading);
    } else {
      p.x += (std::sin(h1) - std::sin(p.heading)) / w;
      p.y -= (std::cos(h1) - std::cos(p.heading)) / w;
    }
    p.heading = h1;
  }
  return p;
}

double inside_region(const Pose& p) { return std::min({p.x - 2.0, 4.0 - p.x, p.y + 1.0, 1.0 - p.y}); }

}  // namespace

TEST_CASE("macdec demo: crossings on the region's boundary, where the closed-form arcs cross it", "[cli][engine]") {
  const fs::path dir = test_support::fresh_temp_dir("demo");
  int total_crossings = 0;
  for (const double duration : {30.0, 7.5}) {
    for (int seed = 1; seed <= 12; ++seed) {
      INFO("seed " << seed << ", duration " << duration);
      const DemoLog log = run_demo(seed, duration, dir);
      // A control event every second from 0 up to the duration, then the end.
      const auto controls = static_cast<std::size_t>(std::floor(duration)) + 1;
      REQUIRE(log.control_times.size() == controls);
      for (std::size_t i = 0; i < controls; ++i) CHECK(log.control_times[i] == static_cast<double>(i));
      CHECK(log.done_line.find("done: " + std::to_string(controls) + " control events, " +
                               std::to_string(log.crossing_times.size()) + " region crossings") == 0);

      // The turn rates are printed with 6 decimals (error <= 5e-7 rad/s each), so over at most
      // 30 s the rebuilt heading is off by <= 1.5e-5 and the position by <= 4.5e-4.
      constexpr double kTolerance = 1e-3;
      for (std::size_t c = 0; c < log.crossing_times.size(); ++c) {
        CHECK(log.enters[c] == (c % 2 == 0));  // from outside: enter, exit, enter, ...
        CHECK(std::abs(inside_region(log.crossing_points[c])) <= 2e-6);  // on the boundary, to the print
        const Pose p = pose_at(log, log.crossing_times[c]);
        CHECK(std::abs(p.x - log.crossing_points[c].x) <= kTolerance);
        CHECK(std::abs(p.y - log.crossing_points[c].y) <= kTolerance);
      }
      // Brute force: the guard sampled every millisecond along the rebuilt arcs changes sign as
      // often as the demo reports crossings, each within a sample of a reported time.
      std::vector<double> sampled;
      double before = inside_region(Pose{});
      for (int k = 1; k <= static_cast<int>(std::lround(duration * 1000.0)); ++k) {
        const double t = 1e-3 * k;
        const double now = inside_region(pose_at(log, t));
        if ((before > 0.0) != (now > 0.0)) sampled.push_back(t);
        before = now;
      }
      REQUIRE(sampled.size() == log.crossing_times.size());
      // (The crossing lies in the sample's millisecond; the rebuilt arcs may move it by about
      // their position error over the speed, 1 cell/s.)
      for (std::size_t c = 0; c < sampled.size(); ++c) {
        CHECK(log.crossing_times[c] <= sampled[c] + kTolerance);
        CHECK(log.crossing_times[c] >= sampled[c] - 1e-3 - kTolerance);
      }
      // The final pose, printed at the end, is the rebuilt arcs' pose at the duration.
      const Pose end = pose_at(log, duration);
      double fx = 0.0, fy = 0.0, fh = 0.0;
      REQUIRE(std::sscanf(log.done_line.c_str() + log.done_line.find("final pose ("), "final pose (%lf, %lf, %lf)", &fx,
                          &fy, &fh) == 3);
      CHECK(std::abs(end.x - fx) <= kTolerance);
      CHECK(std::abs(end.y - fy) <= kTolerance);
      CHECK(std::abs(end.heading - fh) <= kTolerance);
      total_crossings += static_cast<int>(log.crossing_times.size());
    }
  }
  CHECK(total_crossings >= 20);  // the seeds do cross the region
}

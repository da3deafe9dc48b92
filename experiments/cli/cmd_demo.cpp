// `macdec demo`: exercises the engine end to end without any domain model: a unicycle whose
// turn rate is re-drawn from its random stream at each control event drives through a square
// region; entries and exits are found as guard crossings and logged as events.
#include <cmath>
#include <iomanip>
#include <iostream>

#include "engine/continuous_system.hpp"
#include "engine/event_queue.hpp"
#include "engine/random_stream.hpp"
#include "experiments/cli/command.hpp"

namespace experiments::cli {

namespace {

// x = (px, py, heading); constant speed and turn rate between control events.
class Unicycle : public engine::ContinuousSystem {
 public:
  double speed = 1.0;
  double turn_rate = 0.0;
  std::size_t dimension() const override { return 3; }
  void derivative(std::span<const double> x, std::span<double> dxdt) const override {
    dxdt[0] = speed * std::cos(x[2]);
    dxdt[1] = speed * std::sin(x[2]);
    dxdt[2] = turn_rate;
  }
  bool has_exact_flow() const override { return true; }
  void flow(std::span<const double> x0, double dt, std::span<double> x) const override {
    const double th = x0[2] + turn_rate * dt;
    if (std::abs(turn_rate) < 1e-12) {
      x[0] = x0[0] + speed * dt * std::cos(x0[2]);
      x[1] = x0[1] + speed * dt * std::sin(x0[2]);
    } else {
      x[0] = x0[0] + speed / turn_rate * (std::sin(th) - std::sin(x0[2]));
      x[1] = x0[1] - speed / turn_rate * (std::cos(th) - std::cos(x0[2]));
    }
    x[2] = th;
  }
};

}  // namespace

int run_demo(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  po::options_description options("demo options");
  options.add_options()("seed", po::value<std::uint64_t>()->default_value(1), "master seed")(
      "duration", po::value<double>()->default_value(30.0), "simulated seconds");
  po::variables_map vm;
  if (!parse_options("demo", "[--seed N] [--duration S]", args, options, vm)) return 0;
  const auto seed = vm["seed"].as<std::uint64_t>();
  const double duration = vm["duration"].as<double>();
  if (!(duration > 0.0 && duration <= 1e6)) throw UsageError("--duration must be in (0, 1e6]");

  engine::EventQueue queue;
  engine::RandomStream control_stream(seed, {0, 1});
  Unicycle robot;
  std::vector<double> state{0.0, 0.0, 0.0};
  // The region [2, 4] x [-1, 1]; the guard is positive inside.
  const engine::GuardFunction inside = [](std::span<const double> x) {
    return std::min({x[0] - 2.0, 4.0 - x[0], x[1] + 1.0, 1.0 - x[1]});
  };
  bool is_inside = false;
  int crossings = 0, controls = 0;
  std::cout << std::fixed << std::setprecision(6);

  std::function<void()> control = [&] {
    robot.turn_rate = control_stream.uniform(-0.8, 0.8);
    ++controls;
    std::cout << "t=" << queue.now() << "  control   turn_rate=" << robot.turn_rate << "\n";
    if (queue.now() + 1.0 <= duration) queue.schedule(queue.now() + 1.0, 1, control);
  };
  queue.schedule(0.0, 1, control);

  double t = 0.0;
  while (t < duration) {
    const double t_next = std::min(queue.next_time(), duration);
    const auto hit = engine::integrate(robot, state, t, t_next, std::span(&inside, 1));
    t = hit.time;
    if (hit.guard >= 0) {
      is_inside = !is_inside;
      ++crossings;
      std::cout << "t=" << t << "  " << (is_inside ? "enter" : "exit ") << "     at (" << state[0] << ", "
                << state[1] << ")\n";
      continue;
    }
    queue.run_until(t);
  }
  std::cout << "done: " << controls << " control events, " << crossings << " region crossings, final pose ("
            << state[0] << ", " << state[1] << ", " << state[2] << ")\n";
  return 0;
}

}  // namespace experiments::cli

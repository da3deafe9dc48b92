// `macdec demo`: exercises the engine end to end without any domain model: a unicycle whose
// turn rate is re-drawn from its random stream at each control event drives through a square
// region; entries and exits are found as guard crossings and logged as events. It runs on
// engine::run_hybrid, the loop the SAR simulator runs on, so it is also the smallest example
// of a hybrid system built on the engine.
#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <span>
#include <vector>

#include "engine/continuous_system.hpp"
#include "engine/event_queue.hpp"
#include "engine/hybrid_run_loop.hpp"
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

// The region [2, 4] x [-1, 1]; the guard is positive inside.
double inside_region(std::span<const double> x) { return std::min({x[0] - 2.0, 4.0 - x[0], x[1] + 1.0, 1.0 - x[1]}); }

// The unicycle and its region for engine::run_hybrid: locate() integrates a trial copy of the
// state to the next event or to the first crossing of the region's boundary, and advance()
// takes it (the trial ends exactly where the loop moves time to) and logs a crossing.
class RegionCrossing final : public engine::HybridSystem {
 public:
  RegionCrossing(const Unicycle& robot, std::ostream& out) : robot_(robot), out_(out) {}
  std::vector<double> state{0.0, 0.0, 0.0};
  int crossings = 0;
  bool done = false;

  engine::GuardCrossing locate(engine::SimTime t0, engine::SimTime t_end) override {
    trial_ = state;
    const engine::IntegrationResult hit =
        engine::integrate(robot_, trial_, t0, t_end, std::span(&guard_, 1), {}, workspace_);
    return {hit.time, hit.guard >= 0};
  }
  void advance(engine::SimTime t, bool crossing) override {
    state.swap(trial_);
    if (!crossing) return;
    inside_ = !inside_;
    ++crossings;
    out_ << "t=" << t << "  " << (inside_ ? "enter" : "exit ") << "     at (" << state[0] << ", " << state[1] << ")\n";
  }
  bool finished() const override { return done; }

 private:
  const Unicycle& robot_;
  std::ostream& out_;
  const engine::GuardFunction guard_ = inside_region;
  bool inside_ = false;
  std::vector<double> trial_;
  engine::IntegrationWorkspace workspace_;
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
  std::cout << std::fixed << std::setprecision(6);
  RegionCrossing system(robot, std::cout);
  int controls = 0;

  // Control events every second up to the duration; the end after any event at that instant.
  constexpr engine::EventPriority kControl = 1, kEnd = 2;
  std::function<void()> control = [&] {
    robot.turn_rate = control_stream.uniform(-0.8, 0.8);
    ++controls;
    std::cout << "t=" << queue.now() << "  control   turn_rate=" << robot.turn_rate << "\n";
    if (queue.now() + 1.0 <= duration) queue.schedule(queue.now() + 1.0, kControl, control);
  };
  queue.schedule(0.0, kControl, control);
  queue.schedule(duration, kEnd, [&] { system.done = true; });
  engine::run_hybrid(queue, system);

  const std::vector<double>& state = system.state;
  std::cout << "done: " << controls << " control events, " << system.crossings << " region crossings, final pose ("
            << state[0] << ", " << state[1] << ", " << state[2] << ")\n";
  return 0;
}

}  // namespace experiments::cli

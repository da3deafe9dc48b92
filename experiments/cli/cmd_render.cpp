// `macdec render`: pictures of a SAR episode. --svg OUT draws the episode at --time T
// (poses interpolated linearly between control steps, discrete state from the last step at or
// before T); --html OUT writes a self-contained replay of the whole episode. The episode comes
// from a trace file (--trace, written by `macdec simulate --trace`) or is simulated here
// (--scenario, --policy, --rho, --seed, --episode) with the same trace recorder.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "experiments/cli/command.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/output_path.hpp"
#include "experiments/cli/option_bounds.hpp"
#include "experiments/cli/scenario_path.hpp"
#include "experiments/render/html_replay.hpp"
#include "experiments/render/svg_render.hpp"
#include "experiments/render/trace_reader.hpp"
#include "models/policies/builtin_policies.hpp"
#include "models/scenario.hpp"
#include "models/simulator.hpp"
#include "models/trace.hpp"

namespace experiments::cli {

namespace {

std::string input_of(const boost::program_options::variables_map& vm) {
  return vm.count("trace") ? vm["trace"].as<std::string>() : resolve_scenario_path(vm["scenario"].as<std::string>());
}

namespace po = boost::program_options;

void add_render_options(po::options_description& options) {
  options.add_options()("trace", po::value<std::string>(), "episode trace JSON (from macdec simulate --trace)")(
      "scenario", po::value<std::string>(), "or simulate: scenario file or name in configs/scenarios")(
      "policy", po::value<std::string>(), "with --scenario: random | expert | behaviour (default expert)")(
      "rho", po::value<double>(), "with --policy behaviour: share of the expert (default 0.85)")(
      "seed", po::value<std::uint64_t>(), "with --scenario: master seed (default 1)")(
      "episode", po::value<std::uint64_t>(), "with --scenario: episode index (default 0)")(
      "time,t", po::value<double>(), "time (s) of the --svg picture; poses interpolated between control steps")(
      "svg", po::value<std::string>(), "write the picture at --time to this SVG file")(
      "html", po::value<std::string>(), "write a self-contained HTML replay of the episode to this file");
}

// The checks that need no episode, in the order the errors are reported; returns --time.
double check_render_options(const po::variables_map& vm) {
  const bool from_trace = vm.count("trace") > 0, from_scenario = vm.count("scenario") > 0;
  if (from_trace == from_scenario) throw UsageError("give exactly one of --trace FILE and --scenario S");
  if (from_trace)
    for (const char* o : {"policy", "rho", "seed", "episode"})
      if (vm.count(o)) throw UsageError(std::string("--") + o + " applies only with --scenario");
  if (!vm.count("svg") && !vm.count("html")) throw UsageError("nothing to do: give --svg OUT.svg and/or --html OUT.html");
  if (vm.count("svg") && !vm.count("time")) throw UsageError("--svg needs --time T");
  if (vm.count("time") && !vm.count("svg")) throw UsageError("--time applies only with --svg");
  if (vm.count("svg") && vm.count("html") && vm["svg"].as<std::string>() == vm["html"].as<std::string>())
    throw UsageError("--svg and --html name the same file");
  const double t = vm.count("time") ? vm["time"].as<double>() : 0.0;
  if (!std::isfinite(t)) throw UsageError("--time must be a finite number");
  for (const char* o : {"svg", "html"})
    if (vm.count(o) && vm[o].as<std::string>().empty()) throw UsageError(std::string("--") + o + " needs a file name");

  {
    std::vector<engine::NamedPath> outputs;
    for (const char* o : {"svg", "html"})
      if (vm.count(o)) outputs.push_back({std::string("--") + o, vm[o].as<std::string>()});
    engine::check_outputs(outputs, {{from_trace ? "--trace" : "--scenario", input_of(vm)}});
  }
  if (vm.count("episode")) check_episode_range(vm["episode"].as<std::uint64_t>(), 1, "episode", "episode");
  return t;
}

// Runs the --scenario episode through the same recorder as `macdec simulate --trace`.
render::Trace simulate_trace(const po::variables_map& vm) {
  const std::string policy_name = vm.count("policy") ? vm["policy"].as<std::string>() : "expert";
  if (policy_name != "random" && policy_name != "expert" && policy_name != "behaviour")
    throw UsageError("--policy must be random, expert or behaviour");
  const double rho = vm.count("rho") ? vm["rho"].as<double>() : 0.85;
  if (!(rho >= 0.0 && rho <= 1.0)) throw UsageError("--rho must be in [0, 1]");
  const std::uint64_t seed = vm.count("seed") ? vm["seed"].as<std::uint64_t>() : 1;
  const std::uint64_t episode = vm.count("episode") ? vm["episode"].as<std::uint64_t>() : 0;
  const models::Scenario scenario = models::load_scenario(resolve_scenario_path(vm["scenario"].as<std::string>()));
  const models::PolicyFactory factory = models::builtin_policy_factory(policy_name, scenario, rho);
  models::Simulator sim(scenario);
  const std::unique_ptr<models::Policy> policy = factory();
  models::TraceRecorder recorder;
  models::RunOptions run_options;
  run_options.observer = &recorder;
  sim.run(seed, episode, *policy, run_options);
  std::ostringstream name;
  name << "(simulated " << scenario.name << ", policy " << policy_name << ", seed " << seed << ", episode " << episode
       << ")";
  return render::parse_trace(recorder.document(), name.str());
}

void write_render_outputs(const po::variables_map& vm, const render::Trace& trace, double t) {
  // Everything is rendered before anything is written.
  std::string svg, html;
  if (vm.count("svg")) {
    if (!(t >= 0 && t <= trace.end_time())) {
      std::ostringstream s;
      s << "--time " << t << " is outside the episode [0, " << trace.end_time() << "]";
      throw UsageError(s.str());
    }
    svg = render::render_svg(trace, t);
  }
  if (vm.count("html")) html = render::render_html(trace);
  // Both files appear, or neither.
  engine::OutputSet outputs;
  if (vm.count("svg")) outputs.add(vm["svg"].as<std::string>(), svg);
  if (vm.count("html")) outputs.add(vm["html"].as<std::string>(), html);
  outputs.commit();
  if (vm.count("svg")) std::cout << "wrote " << vm["svg"].as<std::string>() << " (t = " << t << " s)\n";
  if (vm.count("html")) {
    std::cout << "wrote " << vm["html"].as<std::string>() << " (" << trace.steps.size() << " steps, "
              << trace.end_time() << " s)\n";
  }
}

}  // namespace

int run_render(const std::vector<std::string>& args) {
  po::options_description options("render options");
  add_render_options(options);
  po::variables_map vm;
  if (!parse_options("render",
                     "(--trace FILE | --scenario S [--policy P] [--seed N] [--episode K]) "
                     "[--time T --svg OUT.svg] [--html OUT.html]",
                     args, options, vm))
    return 0;
  const double t = check_render_options(vm);
  const render::Trace trace =
      vm.count("trace") ? render::read_trace_file(vm["trace"].as<std::string>()) : simulate_trace(vm);
  write_render_outputs(vm, trace, t);
  return 0;
}

}  // namespace experiments::cli

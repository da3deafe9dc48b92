#pragma once
// Shared pieces of the Python bindings (python/src/*.cpp): the loaded inputs as Python objects
// and the small conversions every part uses. The bindings compute nothing themselves: every
// result is the C++ library's.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "learning/controller.hpp"
#include "learning/dataset.hpp"
#include "models/dpomdp/dpomdp_model.hpp"
#include "models/scenario.hpp"

namespace macdec_python {

namespace py = pybind11;

// A SAR scenario loaded from a file, with the identity datasets and controllers carry.
struct ScenarioHandle {
  std::shared_ptr<const models::Scenario> scenario;
  std::string path;
  std::string hash;  // experiments::scenario_hash of the file
};

// A .dpomdp problem.
struct ProblemHandle {
  std::shared_ptr<const models::dpomdp::Model> model;
  std::string path;
};

struct DatasetHandle {
  std::shared_ptr<const learning::Dataset> data;
};

struct ControllerHandle {
  std::shared_ptr<const learning::JointController> controller;
  std::shared_ptr<const nlohmann::json> log;  // the learner's run log, for a learned controller
};

// threads = 0: every hardware thread (as `macdec learn --threads 0`).
unsigned pool_size(unsigned threads);

// The agent names of a scenario ("uav_0", "ugv_1", ...) and of a problem (its agent names, made
// unique with the index when two agents share one).
std::vector<std::string> scenario_agent_names(const models::Scenario& scenario);
std::vector<std::string> problem_agent_names(const models::dpomdp::Model& model);
// An agent given by name or index; ValueError naming `what` otherwise.
int agent_index(const py::handle& agent, const std::vector<std::string>& names, const char* what);
// The same for the keys of step()'s actions: names only.
int agent_key_index(const py::handle& agent, const std::vector<std::string>& names, const char* what);

// Which episode an environment's reset(seed, options) starts, the same rule for SarEnv and
// DecPomdpEnv: reset(seed=s) is episode 0 of master seed s (`simulate --seed s`); reset() goes on
// with the next episode of the same master seed (1 before any seed, the command line's default);
// options may hold only "episode", an integer >= 0, which picks the episode. ValueError otherwise.
struct EpisodeCounter {
  std::uint64_t seed = 1, episode = 0;
  void reset(const std::optional<std::uint64_t>& new_seed, const std::optional<py::dict>& options, bool started);
};

// The value of a Python int or numpy integer scalar (never a bool); nullopt for anything else.
std::optional<long long> integer_value(const py::handle& x);

// A read-only numpy copy of a bool mask.
py::array_t<bool> bool_array(const bool* data, std::size_t n);

// A discrete space {0, ..., n - 1}: what observation_space() and action_space() return, the same
// object for an agent on every call.
struct Discrete {
  int n = 1;
};
py::object discrete(int n);

void bind_inputs(py::module_& m);
void bind_sar_env(py::module_& m);
void bind_dpomdp_env(py::module_& m);
void bind_data(py::module_& m);
void bind_batch(py::module_& m);
void bind_learn(py::module_& m);
// The run log of a learned controller as Python objects (None for a loaded one).
py::object controller_log(const ControllerHandle& c);

}  // namespace macdec_python

// The `macdec._macdec` extension module: errors, scenarios and problems; the environments,
// datasets, controllers and batch calls are bound in the other files of python/src/.
#include <set>
#include <sstream>

#include "common.hpp"
#include "engine/json_input.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/data_collection.hpp"
#include "models/observation.hpp"

namespace macdec_python {

unsigned pool_size(unsigned threads) { return threads == 0 ? engine::ThreadPool::hardware_threads() : threads; }

std::vector<std::string> scenario_agent_names(const models::Scenario& s) {
  std::vector<std::string> names;
  for (int r = 0; r < s.robot_count(); ++r) names.push_back(s.robot_type(r).name() + "_" + std::to_string(r));
  return names;
}

std::vector<std::string> problem_agent_names(const models::dpomdp::Model& model) {
  std::vector<std::string> names = model.agent_names;
  const std::set<std::string> distinct(names.begin(), names.end());
  if (distinct.size() != names.size())
    for (std::size_t n = 0; n < names.size(); ++n) names[n].append("_").append(std::to_string(n));
  return names;
}

[[noreturn]] void unknown_agent(const py::handle& agent, const std::vector<std::string>& names, const char* what) {
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw py::value_error(std::string(what) + ": unknown agent " + py::repr(agent).cast<std::string>() + " (agents: " +
                        known + ")");
}

int agent_index(const py::handle& agent, const std::vector<std::string>& names, const char* what) {
  if (py::isinstance<py::int_>(agent) && !py::isinstance<py::bool_>(agent)) {
    const long long n = agent.cast<long long>();
    if (n >= 0 && n < static_cast<long long>(names.size())) return static_cast<int>(n);
    unknown_agent(agent, names, what);
  }
  return agent_key_index(agent, names, what);
}

int agent_key_index(const py::handle& agent, const std::vector<std::string>& names, const char* what) {
  if (py::isinstance<py::str>(agent)) {
    const std::string name = agent.cast<std::string>();
    for (std::size_t n = 0; n < names.size(); ++n)
      if (names[n] == name) return static_cast<int>(n);
  }
  unknown_agent(agent, names, what);
}

void EpisodeCounter::reset(const std::optional<std::uint64_t>& new_seed, const std::optional<py::dict>& options,
                           bool started) {
  std::optional<std::uint64_t> chosen;
  if (options) {
    for (const auto& item : *options) {
      const std::string key = py::str(item.first);
      if (key != "episode") throw py::value_error("reset: unknown option '" + key + "' (known: episode)");
      if (!py::isinstance<py::int_>(item.second) || py::isinstance<py::bool_>(item.second) ||
          item.second.cast<long long>() < 0)
        throw py::value_error("reset: options['episode'] must be an integer >= 0, got " +
                              py::repr(item.second).cast<std::string>());
      chosen = item.second.cast<std::uint64_t>();
    }
  }
  if (new_seed) {
    seed = *new_seed;
    episode = 0;
  } else if (started) {
    episode += 1;
  }
  if (chosen) episode = *chosen;
}

std::optional<long long> integer_value(const py::handle& x) {
  if (py::isinstance<py::bool_>(x)) return std::nullopt;
  if (py::isinstance<py::int_>(x)) return x.cast<long long>();
  if (py::hasattr(x, "dtype") && py::hasattr(x, "ndim") && x.attr("ndim").cast<int>() == 0) {
    const std::string kind = py::str(x.attr("dtype").attr("kind"));
    if (kind == "i" || kind == "u") return py::int_(py::reinterpret_borrow<py::object>(x)).cast<long long>();
  }
  return std::nullopt;
}

py::array_t<bool> bool_array(const bool* data, std::size_t n) {
  py::array_t<bool> a(static_cast<py::ssize_t>(n));
  std::copy(data, data + n, a.mutable_data());
  return a;
}

namespace {

std::string site_label(const models::Scenario& s, int site) {
  return s.sites[static_cast<std::size_t>(site)].name + " (" + std::to_string(site) + ")";
}

const char* site_state_name(int state) {
  switch (state) {
    case 0: return "no victim needing help";
    case 1: return "victims needing help";
    default: return "a critical victim";
  }
}

std::string describe_sar_observation(const models::Scenario& s, int index) {
  const int n = models::observation_count(s.site_count());
  if (index < 0 || index >= n)
    throw py::value_error("observation " + std::to_string(index) + " is outside [0, " + std::to_string(n) + ")");
  const models::Observation o = models::decode_observation(index, s.site_count());
  std::ostringstream out;
  out << (o.self_state ? "holding a victim" : "not holding") << "; at " << site_label(s, o.location) << ": "
      << site_state_name(o.location_state) << "; second location " << site_label(s, o.second_location) << ": "
      << site_state_name(o.second_location_state);
  return out.str();
}

void bind_scenario(py::module_& m) {
  py::class_<ScenarioHandle>(m, "Scenario", "A SAR scenario (configs/scenarios/*.json), loaded and validated.")
      .def_static(
          "load",
          [](const std::string& path) {
            ScenarioHandle h;
            h.scenario = std::make_shared<const models::Scenario>(models::load_scenario(path));
            h.path = path;
            h.hash = experiments::scenario_hash(path);
            return h;
          },
          py::arg("path"), "Loads a scenario JSON file; a bad file raises macdec.InputError.")
      .def_property_readonly("name", [](const ScenarioHandle& h) { return h.scenario->name; })
      .def_property_readonly("path", [](const ScenarioHandle& h) { return h.path; })
      .def_property_readonly("hash", [](const ScenarioHandle& h) { return h.hash; },
                             "The identity datasets and controllers of this scenario carry.")
      .def_property_readonly("discount", [](const ScenarioHandle& h) { return h.scenario->discount; },
                             "gamma per second")
      .def_property_readonly("horizon", [](const ScenarioHandle& h) { return h.scenario->horizon; })
      .def_property_readonly("agents", [](const ScenarioHandle& h) { return scenario_agent_names(*h.scenario); })
      .def_property_readonly("sites", [](const ScenarioHandle& h) {
        std::vector<std::string> names;
        for (const auto& site : h.scenario->sites) names.push_back(site.name);
        return names;
      })
      .def(
          "agent_type",
          [](const ScenarioHandle& h, const py::object& agent) {
            const int r = agent_index(agent, scenario_agent_names(*h.scenario), "agent_type");
            return h.scenario->robot_type(r).name();
          },
          py::arg("agent"))
      .def(
          "observation_count",
          [](const ScenarioHandle& h, const py::object& agent) {
            agent_index(agent, scenario_agent_names(*h.scenario), "observation_count");
            return models::observation_count(h.scenario->site_count());
          },
          py::arg("agent"))
      .def(
          "macro_action_count",
          [](const ScenarioHandle& h, const py::object& agent) {
            const int r = agent_index(agent, scenario_agent_names(*h.scenario), "macro_action_count");
            return h.scenario->robot_type(r).macro_action_count();
          },
          py::arg("agent"))
      .def(
          "macro_action_names",
          [](const ScenarioHandle& h, const py::object& agent) {
            const int r = agent_index(agent, scenario_agent_names(*h.scenario), "macro_action_names");
            std::vector<std::string> names;
            for (const auto& a : h.scenario->robot_type(r).macro_actions()) names.push_back(models::macro_action_name(a));
            return names;
          },
          py::arg("agent"))
      .def(
          "valid_macro_actions",
          [](const ScenarioHandle& h, const py::object& agent, int observation) {
            const int r = agent_index(agent, scenario_agent_names(*h.scenario), "valid_macro_actions");
            describe_sar_observation(*h.scenario, observation);  // range check
            const models::RobotType& t = h.scenario->robot_type(r);
            std::unique_ptr<bool[]> mask(new bool[static_cast<std::size_t>(t.macro_action_count())]);
            t.initiation_mask(models::decode_observation(observation, h.scenario->site_count()),
                              std::span<bool>(mask.get(), static_cast<std::size_t>(t.macro_action_count())));
            return bool_array(mask.get(), static_cast<std::size_t>(t.macro_action_count()));
          },
          py::arg("agent"), py::arg("observation"), "The initiation set of an observation, as a numpy bool mask.")
      .def(
          "describe_observation",
          [](const ScenarioHandle& h, const py::object& agent, int observation) {
            agent_index(agent, scenario_agent_names(*h.scenario), "describe_observation");
            return describe_sar_observation(*h.scenario, observation);
          },
          py::arg("agent"), py::arg("observation"))
      .def("__repr__", [](const ScenarioHandle& h) { return "<macdec.Scenario " + h.scenario->name + " from " + h.path + ">"; });
}

void bind_problem(py::module_& m) {
  py::class_<ProblemHandle>(m, "Problem", "A Dec-POMDP problem in the MADP Toolbox's .dpomdp format.")
      .def_static(
          "load",
          [](const std::string& path) {
            ProblemHandle h;
            h.model = std::make_shared<const models::dpomdp::Model>(models::dpomdp::load_dpomdp(path));
            h.path = path;
            return h;
          },
          py::arg("path"), "Loads a .dpomdp or .dpomdp.gz file; a bad file raises macdec.InputError.")
      .def_property_readonly("name", [](const ProblemHandle& h) { return h.model->name; })
      .def_property_readonly("path", [](const ProblemHandle& h) { return h.path; })
      .def_property_readonly("hash", [](const ProblemHandle& h) { return h.model->hash; })
      .def_property_readonly("discount", [](const ProblemHandle& h) { return h.model->discount; },
                             "the file's discount line")
      .def_property_readonly("agents", [](const ProblemHandle& h) { return problem_agent_names(*h.model); })
      .def_property_readonly("states", [](const ProblemHandle& h) { return h.model->state_names; })
      .def(
          "observation_count",
          [](const ProblemHandle& h, const py::object& agent) {
            const int n = agent_index(agent, problem_agent_names(*h.model), "observation_count");
            return h.model->observations(n) + 1;
          },
          py::arg("agent"), "|O_n| + 1: the last index is 'start', what an agent sees at its first decision.")
      .def(
          "action_count",
          [](const ProblemHandle& h, const py::object& agent) {
            return h.model->actions(agent_index(agent, problem_agent_names(*h.model), "action_count"));
          },
          py::arg("agent"))
      .def(
          "action_names",
          [](const ProblemHandle& h, const py::object& agent) {
            return h.model->action_names[static_cast<std::size_t>(
                agent_index(agent, problem_agent_names(*h.model), "action_names"))];
          },
          py::arg("agent"))
      .def(
          "describe_observation",
          [](const ProblemHandle& h, const py::object& agent, int observation) {
            const int n = agent_index(agent, problem_agent_names(*h.model), "describe_observation");
            const int count = h.model->observations(n);
            if (observation < 0 || observation > count)
              throw py::value_error("observation " + std::to_string(observation) + " is outside [0, " +
                                    std::to_string(count + 1) + ")");
            return observation == count ? std::string("start")
                                        : h.model->observation_names[static_cast<std::size_t>(n)]
                                                                    [static_cast<std::size_t>(observation)];
          },
          py::arg("agent"), py::arg("observation"))
      .def("__repr__", [](const ProblemHandle& h) { return "<macdec.Problem " + h.model->name + " from " + h.path + ">"; });
}

}  // namespace

py::object discrete(int n) { return py::cast(Discrete{n}); }

void bind_inputs(py::module_& m) {
  py::class_<Discrete>(m, "Discrete", "The space {0, ..., n - 1}.")
      .def(py::init([](int n) {
             if (n < 1) throw py::value_error("Discrete: n must be at least 1");
             return Discrete{n};
           }),
           py::arg("n"))
      .def_readonly("n", &Discrete::n)
      .def("contains",
           [](const Discrete& d, const py::handle& x) {
             const auto v = integer_value(x);
             return v && *v >= 0 && *v < d.n;
           },
           py::arg("x"))
      .def("__contains__", [](const Discrete& d, long long v) { return v >= 0 && v < d.n; })
      .def("__eq__", [](const Discrete& a, const Discrete& b) { return a.n == b.n; })
      .def("__hash__", [](const Discrete& d) { return std::hash<int>()(d.n); })
      .def("__repr__", [](const Discrete& d) { return "Discrete(" + std::to_string(d.n) + ")"; });
  bind_scenario(m);
  bind_problem(m);
}

}  // namespace macdec_python

PYBIND11_MODULE(_macdec, m) {
  namespace py = pybind11;
  m.doc() = "macdec: the SAR simulator as a multi-agent environment, and collect, learn, evaluate and sweep.";
  m.attr("__version__") = MACDEC_VERSION;
  // The C++ input errors (engine::InputError): the same one-line message, "file[:line]: field: ...".
  py::register_exception<engine::InputError>(m, "InputError", PyExc_ValueError);
  macdec_python::bind_inputs(m);
  macdec_python::bind_sar_env(m);
  macdec_python::bind_dpomdp_env(m);
  macdec_python::bind_data(m);
  macdec_python::bind_batch(m);
  macdec_python::bind_learn(m);
}

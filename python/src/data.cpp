// macdec.Dataset and macdec.Controller: files in and out (the library's readers and writers), and
// their contents as numpy arrays, both ways. Building one from arrays goes through the library's
// validation (learning::validate_header / validate_episode, learning::validate), so an array
// that breaks a rule raises ValueError naming the field.
#include "common.hpp"
#include "learning/controller_io.hpp"
#include "learning/dataset.hpp"

namespace macdec_python {

namespace {

template <class T>
py::array_t<T> column(std::size_t n) {
  return py::array_t<T>(static_cast<py::ssize_t>(n));
}

// A 1-d column of `dict` converted to T, with length checked against `n` (n < 0: any).
template <class T>
py::array_t<T, py::array::c_style | py::array::forcecast> column_of(const py::dict& d, const char* table,
                                                                   const char* key, py::ssize_t n) {
  if (!d.contains(key)) throw py::value_error(std::string(table) + ": missing column '" + key + "'");
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(d[key]);
  if (!a || a.ndim() != 1)
    throw py::value_error(std::string(table) + "['" + key + "']: expected a 1-d array of numbers");
  if (n >= 0 && a.shape(0) != n)
    throw py::value_error(std::string(table) + "['" + key + "']: " + std::to_string(a.shape(0)) + " rows, the other columns have " +
                          std::to_string(n));
  return a;
}

py::dict header_dict(const learning::DatasetHeader& h, std::size_t episodes) {
  py::dict d;
  d["format_version"] = h.format_version;
  d["scenario_name"] = h.scenario_name;
  d["scenario_hash"] = h.scenario_hash;
  d["behaviour_policy"] = h.behaviour_policy;
  d["rho"] = h.rho;
  d["seed"] = h.seed;
  d["program_version"] = h.program_version;
  d["gamma"] = h.gamma;
  d["episodes"] = episodes;
  py::list agents;
  for (const auto& a : h.agents) {
    py::dict ad;
    ad["type"] = a.type;
    ad["observations"] = a.observations;
    ad["actions"] = a.actions;
    if (a.has_valid_sets()) {
      py::array_t<bool> valid({static_cast<py::ssize_t>(a.observations), static_cast<py::ssize_t>(a.actions)});
      for (std::size_t i = 0; i < a.valid.size(); ++i) valid.mutable_data()[i] = a.valid[i] != 0;
      ad["valid"] = valid;
    } else {
      ad["valid"] = py::none();
    }
    agents.append(ad);
  }
  d["agents"] = agents;
  return d;
}

learning::DatasetHeader header_from(const py::dict& d) {
  static const char* known[] = {"format_version", "scenario_name", "scenario_hash", "behaviour_policy", "rho",
                                "seed", "program_version", "gamma", "episodes", "agents"};
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    if (std::find(std::begin(known), std::end(known), key) == std::end(known))
      throw py::value_error("header: unknown key '" + key + "'");
  }
  auto need = [&](const char* key) -> py::object {
    if (!d.contains(key)) throw py::value_error(std::string("header: missing '") + key + "'");
    return d[key];
  };
  learning::DatasetHeader h;
  try {
    if (d.contains("format_version")) h.format_version = d["format_version"].cast<int>();
    h.scenario_name = need("scenario_name").cast<std::string>();
    h.scenario_hash = need("scenario_hash").cast<std::string>();
    h.behaviour_policy = need("behaviour_policy").cast<std::string>();
    h.rho = need("rho").cast<double>();
    h.seed = need("seed").cast<std::uint64_t>();
    h.program_version = d.contains("program_version") ? d["program_version"].cast<std::string>() : MACDEC_VERSION;
    h.gamma = need("gamma").cast<double>();
    for (const auto& item : need("agents").cast<py::list>()) {
      const py::dict a = item.cast<py::dict>();
      learning::AgentSpec spec(a["type"].cast<std::string>(), a["observations"].cast<int>(), a["actions"].cast<int>());
      if (a.contains("valid") && !a["valid"].is_none()) {
        auto valid = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(a["valid"]);
        if (!valid || valid.ndim() != 2 || valid.shape(0) != spec.observations || valid.shape(1) != spec.actions)
          throw py::value_error("header: agents[].valid: expected a bool array of shape (observations, actions)");
        spec.valid.assign(valid.data(), valid.data() + valid.size());
      }
      h.agents.push_back(std::move(spec));
    }
  } catch (const py::cast_error& e) {
    throw py::value_error(std::string("header: a value of the wrong type (") + e.what() + ")");
  }
  learning::validate_header(h);
  return h;
}

py::dict decisions_dict(const learning::Dataset& data) {
  std::size_t n = 0;
  for (const auto& e : data.episodes) n += e.decisions.size();
  auto episode = column<std::int64_t>(n);
  auto agent = column<std::int32_t>(n), observation = column<std::int32_t>(n), action = column<std::int32_t>(n);
  auto time = column<double>(n), probability = column<double>(n);
  std::size_t i = 0;
  for (std::size_t k = 0; k < data.episodes.size(); ++k)
    for (const auto& d : data.episodes[k].decisions) {
      episode.mutable_data()[i] = static_cast<std::int64_t>(k);
      agent.mutable_data()[i] = d.agent;
      time.mutable_data()[i] = d.time;
      observation.mutable_data()[i] = d.observation;
      action.mutable_data()[i] = d.action;
      probability.mutable_data()[i] = d.probability;
      ++i;
    }
  py::dict out;
  out["episode"] = episode;
  out["agent"] = agent;
  out["time"] = time;
  out["observation"] = observation;
  out["macro_action"] = action;
  out["probability"] = probability;
  return out;
}

py::dict rewards_dict(const learning::Dataset& data) {
  std::size_t n = 0;
  for (const auto& e : data.episodes) n += e.rewards.size();
  auto episode = column<std::int64_t>(n);
  auto time = column<double>(n), reward = column<double>(n);
  std::size_t i = 0;
  for (std::size_t k = 0; k < data.episodes.size(); ++k)
    for (const auto& r : data.episodes[k].rewards) {
      episode.mutable_data()[i] = static_cast<std::int64_t>(k);
      time.mutable_data()[i] = r.time;
      reward.mutable_data()[i] = r.value;
      ++i;
    }
  py::dict out;
  out["episode"] = episode;
  out["time"] = time;
  out["reward"] = reward;
  return out;
}

DatasetHandle dataset_from_arrays(const py::dict& header, const py::dict& decisions, const py::dict& rewards) {
  auto data = std::make_shared<learning::Dataset>();
  data->header = header_from(header);
  if (!header.contains("episodes")) throw py::value_error("header: missing 'episodes'");
  const long long K = header["episodes"].cast<long long>();
  if (K < 0) throw py::value_error("header: 'episodes' must be >= 0");
  data->episodes.resize(static_cast<std::size_t>(K));
  {
    const auto ep = column_of<std::int64_t>(decisions, "decisions", "episode", -1);
    const py::ssize_t n = ep.shape(0);
    const auto agent = column_of<std::int32_t>(decisions, "decisions", "agent", n);
    const auto time = column_of<double>(decisions, "decisions", "time", n);
    const auto obs = column_of<std::int32_t>(decisions, "decisions", "observation", n);
    const auto act = column_of<std::int32_t>(decisions, "decisions", "macro_action", n);
    const auto prob = column_of<double>(decisions, "decisions", "probability", n);
    for (py::ssize_t i = 0; i < n; ++i) {
      const std::int64_t k = ep.data()[i];
      if (k < 0 || k >= K)
        throw py::value_error("decisions['episode'][" + std::to_string(i) + "]: " + std::to_string(k) +
                              " is outside [0, " + std::to_string(K) + ")");
      data->episodes[static_cast<std::size_t>(k)].decisions.push_back(
          engine::Decision{time.data()[i], agent.data()[i], obs.data()[i], act.data()[i], prob.data()[i]});
    }
  }
  {
    const auto ep = column_of<std::int64_t>(rewards, "rewards", "episode", -1);
    const py::ssize_t n = ep.shape(0);
    const auto time = column_of<double>(rewards, "rewards", "time", n);
    const auto value = column_of<double>(rewards, "rewards", "reward", n);
    for (py::ssize_t i = 0; i < n; ++i) {
      const std::int64_t k = ep.data()[i];
      if (k < 0 || k >= K)
        throw py::value_error("rewards['episode'][" + std::to_string(i) + "]: " + std::to_string(k) +
                              " is outside [0, " + std::to_string(K) + ")");
      data->episodes[static_cast<std::size_t>(k)].rewards.push_back(engine::Reward{time.data()[i], value.data()[i]});
    }
  }
  for (std::size_t k = 0; k < data->episodes.size(); ++k) {
    try {
      learning::validate_episode(data->header, data->episodes[k]);
    } catch (const std::invalid_argument& e) {
      throw py::value_error("episode " + std::to_string(k) + ": " + e.what());
    }
  }
  data->header.episode_count = data->episodes.size();
  return DatasetHandle{std::move(data)};
}

// Controller tables in the file's indexing (learning/controller_io.hpp): mu[q], lambda0[q][m],
// delta[q][o][q'], lambda[q'][o][m]. Storage is observation-major (row o * Q + q).
py::dict agent_tables(const learning::Controller& c) {
  const py::ssize_t Q = c.nodes(), O = c.observations(), M = c.actions();
  py::array_t<double> mu(Q), lambda0({Q, M}), delta({Q, O, Q}), lambda({Q, O, M});
  for (py::ssize_t q = 0; q < Q; ++q) {
    mu.mutable_at(q) = c.mu(q);
    for (py::ssize_t m = 0; m < M; ++m) lambda0.mutable_at(q, m) = c.lambda0(q, m);
    for (py::ssize_t o = 0; o < O; ++o) {
      for (py::ssize_t q2 = 0; q2 < Q; ++q2)
        delta.mutable_at(q, o, q2) = c.delta_at(static_cast<int>(q), static_cast<int>(o), static_cast<int>(q2));
      for (py::ssize_t m = 0; m < M; ++m)
        lambda.mutable_at(q, o, m) = c.lambda_at(static_cast<int>(q), static_cast<int>(o), static_cast<int>(m));
    }
  }
  py::dict d;
  d["mu"] = mu;
  d["lambda0"] = lambda0;
  d["delta"] = delta;
  d["lambda"] = lambda;
  return d;
}

learning::Controller agent_from(const py::dict& d, std::size_t index) {
  const std::string where = "agents[" + std::to_string(index) + "]";
  auto table = [&](const char* key, int ndim) {
    if (!d.contains(key)) throw py::value_error(where + ": missing '" + key + "'");
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d[key]);
    if (!a || a.ndim() != ndim)
      throw py::value_error(where + "['" + key + "']: expected a " + std::to_string(ndim) + "-d array of numbers");
    return a;
  };
  const auto mu = table("mu", 1), lambda0 = table("lambda0", 2), delta = table("delta", 3), lambda = table("lambda", 3);
  const int Q = static_cast<int>(mu.shape(0)), M = static_cast<int>(lambda0.shape(1)),
            O = static_cast<int>(delta.shape(1));
  if (Q < 1 || M < 1 || O < 1) throw py::value_error(where + ": every size must be at least 1");
  if (lambda0.shape(0) != Q || delta.shape(0) != Q || delta.shape(2) != Q || lambda.shape(0) != Q ||
      lambda.shape(1) != O || lambda.shape(2) != M)
    throw py::value_error(where + ": shapes must be mu (Q,), lambda0 (Q, M), delta (Q, O, Q), lambda (Q, O, M)");
  learning::Controller c(learning::ControllerShape{Q, O, M});
  for (int q = 0; q < Q; ++q) {
    c.mu(q) = mu.at(q);
    for (int m = 0; m < M; ++m) c.lambda0(q, m) = lambda0.at(q, m);
    for (int o = 0; o < O; ++o) {
      for (int q2 = 0; q2 < Q; ++q2) c.delta_at(q, o, q2) = delta.at(q, o, q2);
      for (int m = 0; m < M; ++m) c.lambda_at(q, o, m) = lambda.at(q, o, m);
    }
  }
  return c;
}

}  // namespace

py::object controller_log(const ControllerHandle& c) {
  return c.log ? py::module_::import("json").attr("loads")(c.log->dump()) : py::object(py::none());
}

void bind_data(py::module_& m) {
  py::class_<DatasetHandle>(m, "Dataset", "Episodes of one collection run (learning/DATASET_FORMAT.md).")
      .def_static(
          "load",
          [](const std::string& path, const std::optional<std::string>& hash) {
            py::gil_scoped_release release;
            return DatasetHandle{std::make_shared<const learning::Dataset>(learning::load_dataset(path, hash))};
          },
          py::arg("path"), py::arg("hash") = py::none(),
          "Reads and validates a dataset file; with hash, refuses one of another scenario.")
      .def(
          "save",
          [](const DatasetHandle& d, const std::string& path) {
            py::gil_scoped_release release;
            learning::save_dataset(*d.data, path);
          },
          py::arg("path"), "Writes the dataset (atomically: the file appears complete or not at all).")
      .def_static("from_arrays", &dataset_from_arrays, py::arg("header"), py::arg("decisions"), py::arg("rewards"),
                  "A dataset from a header dict (as .header gives it) and the columns of .decisions() and .rewards().")
      .def_property_readonly("header", [](const DatasetHandle& d) { return header_dict(d.data->header, d.data->episodes.size()); })
      .def("__len__", [](const DatasetHandle& d) { return d.data->episodes.size(); })
      .def("decisions", [](const DatasetHandle& d) { return decisions_dict(*d.data); },
           "One row per decision: episode, agent, time, observation, macro_action, probability (numpy columns).")
      .def("rewards", [](const DatasetHandle& d) { return rewards_dict(*d.data); },
           "One row per reward: episode, time, reward (numpy columns).")
      .def(
          "slice",
          [](const DatasetHandle& d, std::size_t begin, std::size_t end) {
            if (begin > end || end > d.data->episodes.size())
              throw py::value_error("slice: [" + std::to_string(begin) + ", " + std::to_string(end) + ") is not within [0, " +
                                    std::to_string(d.data->episodes.size()) + "]");
            return DatasetHandle{std::make_shared<const learning::Dataset>(learning::slice(*d.data, begin, end))};
          },
          py::arg("begin"), py::arg("end"), "Episodes [begin, end) with the same header.")
      .def("__repr__", [](const DatasetHandle& d) {
        return "<macdec.Dataset " + d.data->header.scenario_name + ", " + std::to_string(d.data->episodes.size()) +
               " episodes, policy " + d.data->header.behaviour_policy + ">";
      });

  py::class_<ControllerHandle>(m, "Controller", "A joint Mealy controller, one per agent (learning/controller.hpp).")
      .def_static(
          "load",
          [](const std::string& path) {
            py::gil_scoped_release release;
            return ControllerHandle{std::make_shared<const learning::JointController>(learning::load_controller(path)), nullptr};
          },
          py::arg("path"))
      .def(
          "save",
          [](const ControllerHandle& c, const std::string& path) {
            py::gil_scoped_release release;
            learning::save_controller(*c.controller, path);
          },
          py::arg("path"))
      .def_static(
          "from_arrays",
          [](const py::list& agents, const std::string& scenario_hash, const std::vector<std::string>& agent_types) {
            auto c = std::make_shared<learning::JointController>();
            for (std::size_t n = 0; n < agents.size(); ++n) c->agents.push_back(agent_from(agents[n].cast<py::dict>(), n));
            c->scenario_hash = scenario_hash;
            c->agent_types = agent_types;
            if (!agent_types.empty() && agent_types.size() != c->agents.size())
              throw py::value_error("agent_types: " + std::to_string(agent_types.size()) + " labels for " +
                                    std::to_string(c->agents.size()) + " agents");
            learning::validate(*c);
            return ControllerHandle{std::move(c), nullptr};
          },
          py::arg("agents"), py::arg("scenario_hash") = "", py::arg("agent_types") = std::vector<std::string>{},
          "A controller from per-agent dicts of tables (as .agent(n) gives them); rows must be distributions.")
      .def_property_readonly("log", &controller_log, "The learner's run log (learn only; None for a loaded controller).")
      .def_property_readonly("scenario_hash", [](const ControllerHandle& c) { return c.controller->scenario_hash; })
      .def_property_readonly("agent_types", [](const ControllerHandle& c) { return c.controller->agent_types; })
      .def("__len__", [](const ControllerHandle& c) { return c.controller->agents.size(); })
      .def_property_readonly("shapes",
                             [](const ControllerHandle& c) {
                               py::list l;
                               for (const auto& a : c.controller->agents) {
                                 py::dict d;
                                 d["nodes"] = a.nodes();
                                 d["observations"] = a.observations();
                                 d["actions"] = a.actions();
                                 l.append(d);
                               }
                               return l;
                             })
      .def(
          "agent",
          [](const ControllerHandle& c, int n) {
            if (n < 0 || n >= static_cast<int>(c.controller->agents.size()))
              throw py::value_error("agent: " + std::to_string(n) + " is outside [0, " +
                                    std::to_string(c.controller->agents.size()) + ")");
            return agent_tables(c.controller->agents[static_cast<std::size_t>(n)]);
          },
          py::arg("n"), "Agent n's tables: mu[q], lambda0[q, m], delta[q, o, q'], lambda[q', o, m].")
      .def("to_json", [](const ControllerHandle& c) { return learning::controller_to_json(*c.controller); })
      .def("__eq__", [](const ControllerHandle& a, const ControllerHandle& b) {
        return learning::controller_to_json(*a.controller) == learning::controller_to_json(*b.controller);
      })
      .def("__repr__", [](const ControllerHandle& c) {
        std::string s = "<macdec.Controller " + std::to_string(c.controller->agents.size()) + " agents, nodes";
        for (const auto& a : c.controller->agents) s += " " + std::to_string(a.nodes());
        return s + ">";
      });
}

}  // namespace macdec_python

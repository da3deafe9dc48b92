// macdec.learn and macdec.learners: every registered learner (learning/learner_registry.hpp) with
// its fields, through the same request as `macdec learn` (experiments/learn_request.hpp). Nothing
// here names a learner: the list, the sections and the fields are the registry's.
#include <optional>

#include <nlohmann/json.hpp>

#include "common.hpp"
#include "engine/thread_pool.hpp"
#include "experiments/learn_request.hpp"
#include "learning/learner_registry.hpp"
#include "learning/learning_data.hpp"
#include "learning/memory_estimate.hpp"

namespace macdec_python {

namespace {

// Python values to JSON (numbers, bools, strings, None, lists and dicts of them), for fields.
nlohmann::json to_json(const py::handle& v, const std::string& where) {
  if (v.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) return v.cast<long long>();
  if (py::isinstance<py::float_>(v)) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "dtype") && py::hasattr(v, "item")) return to_json(v.attr("item")(), where);  // numpy scalars
  if (py::isinstance<py::dict>(v)) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& item : py::reinterpret_borrow<py::dict>(v)) {
      const std::string key = py::str(item.first);
      o[key] = to_json(item.second, where + "." + key);
    }
    return o;
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    nlohmann::json a = nlohmann::json::array();
    std::size_t i = 0;
    for (const auto& item : v) a.push_back(to_json(item, where + "[" + std::to_string(i++) + "]"));
    return a;
  }
  throw py::value_error(where + ": expected a number, a bool, a string or None, got " +
                        std::string(py::str(v.get_type().attr("__name__"))));
}

const char* kind_name(learning::LearnerField::Kind k) {
  switch (k) {
    case learning::LearnerField::Kind::number: return "number";
    case learning::LearnerField::Kind::integer: return "integer";
    case learning::LearnerField::Kind::boolean: return "boolean";
    case learning::LearnerField::Kind::text: return "text";
  }
  return "number";
}

py::list learner_list() {
  py::list out;
  for (const learning::Learner* l : learning::learners()) {
    py::dict d;
    d["name"] = l->name();
    d["label"] = l->label();
    d["beyond_paper"] = l->beyond_paper();
    d["has_nodes"] = l->has_nodes();
    d["has_slots"] = l->has_slots();
    d["needs_simulator"] = l->needs_simulator();
    d["selections"] = l->selections();
    d["sections"] = l->sections();
    py::list fields;
    for (const auto& f : l->fields()) {
      py::dict fd;
      fd["section"] = f.section;
      fd["name"] = f.name;
      fd["key"] = f.key();
      fd["kind"] = kind_name(f.kind);
      fd["default"] = f.default_text;
      fd["help"] = f.help;
      fields.append(fd);
    }
    d["fields"] = fields;
    out.append(d);
  }
  return out;
}

ControllerHandle learn(const std::string& algo, const DatasetHandle& train, const std::optional<DatasetHandle>& eval,
                       int Q, std::optional<int> M, std::uint64_t seed, unsigned threads, bool restrict,
                       const std::optional<ScenarioHandle>& scenario, const std::optional<ProblemHandle>& problem,
                       std::optional<int> horizon, const std::optional<py::dict>& fields, const py::kwargs& own) {
  // The environment of the learners that simulate: a scenario, or a problem with its horizon.
  if (scenario && problem) throw py::value_error("learn: pass scenario= or problem=, not both");
  if (problem.has_value() != horizon.has_value())
    throw py::value_error("learn: a problem needs horizon= (steps per simulated episode), and only a problem takes it");
  if (horizon && *horizon < 1) throw py::value_error("learn: horizon must be >= 1, got " + std::to_string(*horizon));
  const learning::Learner* learner = learning::find_learner(algo);
  if (!learner) throw py::value_error("learn: unknown learner '" + algo + "' (known: " + learning::learner_names() + ")");
  experiments::LearnRequest request;
  request.learner = algo;
  request.nodes = Q;
  request.slots = M;
  request.seed = seed;
  request.restrict_to_initiation_sets = restrict;
  request.fields = fields ? to_json(*fields, "fields") : nlohmann::json::object();
  if (!request.fields.is_object()) throw py::value_error("fields: expected a dict of sections");
  request.fields_source = "learn(fields=...)";
  // Keyword arguments are fields of the learner's own section (the one named after it).
  if (own.size() > 0) {
    const auto sections = learner->sections();
    if (std::find(sections.begin(), sections.end(), algo) == sections.end())
      throw py::value_error("learn: " + algo + " has no section '" + algo + "' for keyword fields; pass fields={...}");
    for (const auto& item : own) {
      const std::string key = py::str(item.first);
      if (request.fields.contains(algo) && request.fields[algo].contains(key))
        throw py::value_error("learn: " + algo + "." + key + " is given both as a keyword and in fields");
      request.fields[algo][key] = to_json(item.second, algo + "." + key);
    }
  }
  if (Q < 1 || Q > 1000) throw py::value_error("learn: Q must be in [1, 1000], got " + std::to_string(Q));
  const experiments::PreparedLearn prepared = experiments::prepare_learn(request);
  if (prepared.needs_simulator && !scenario && !problem)
    throw py::value_error("learn: " + algo + (prepared.selection.empty() ? "" : " selecting by " + prepared.selection) +
                          " simulates: pass scenario= (or problem= with horizon=)");
  const learning::Dataset& tr = *train.data;
  const learning::Dataset& ev = eval ? *eval->data : tr;
  if (ev.header.scenario_hash != tr.header.scenario_hash || !(ev.header.agents == tr.header.agents) ||
      ev.header.gamma != tr.header.gamma)
    throw py::value_error("learn: the evaluation and training datasets come from different scenarios, agents or gamma");
  if (tr.episodes.empty()) throw py::value_error("learn: no training episodes");
  if (scenario && scenario->hash != tr.header.scenario_hash)
    throw py::value_error("learn: the training data comes from scenario " + tr.header.scenario_hash + " but " +
                          scenario->path + " is scenario " + scenario->hash);
  if (problem && problem->model->hash != tr.header.scenario_hash)
    throw py::value_error("learn: the training data comes from problem " + tr.header.scenario_hash + " but " +
                          problem->path + " is problem " + problem->model->hash);
  // As `macdec learn`: refuse a run that would not fit in memory before it starts.
  const int chunks = request.fields.contains("poem") && request.fields["poem"].contains("e_step_chunks") &&
                             request.fields["poem"]["e_step_chunks"].is_number_integer()
                         ? request.fields["poem"]["e_step_chunks"].get<int>()
                         : learning::defaults::e_step_chunks;
  learning::check_learning_memory(tr.header.agents, Q, prepared.slots, chunks, "Q");
  learning::LearnerResult result;
  {
    py::gil_scoped_release release;
    const learning::LearningData train_data = learning::prepare(tr);
    const learning::LearningData eval_data = eval ? learning::prepare(ev) : train_data;
    engine::ThreadPool pool(pool_size(threads));
    if (problem) {  // the problem's simulator, at the data's discount
      result = experiments::run_learn_request(request, prepared, tr, train_data, eval_data, *problem->model, *horizon,
                                              pool);
    } else {
      result = experiments::run_learn_request(request, prepared, tr, train_data, eval_data,
                                              scenario ? scenario->scenario.get() : nullptr, pool);
    }
  }
  return ControllerHandle{std::make_shared<const learning::JointController>(std::move(result.controller)),
                          std::make_shared<const nlohmann::json>(std::move(result.log))};
}

}  // namespace

void bind_learn(py::module_& m) {
  m.def("learners", &learner_list,
        "The registered learners: name, label, what they need, their sections and fields (with defaults).");
  m.def("learn", &learn, py::arg("algo"), py::arg("train"), py::arg("eval") = py::none(), py::kw_only(),
        py::arg("Q") = 1, py::arg("M") = py::none(), py::arg("seed") = 1, py::arg("threads") = 0,
        py::arg("restrict") = true, py::arg("scenario") = py::none(), py::arg("problem") = py::none(),
        py::arg("horizon") = py::none(), py::arg("fields") = py::none(),
        "Runs a registered learner (macdec.learners()) on a training dataset (and eval for selection); returns the "
        "Controller, with the run's log in .log. Learners that simulate need scenario= (or problem= with "
        "horizon=). Keyword arguments are fields of the learner's own section; "
        "fields={section: {field: value}} reaches any section.");
}

}  // namespace macdec_python

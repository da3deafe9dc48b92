#include "learning/controller_io.hpp"

#include "engine/io/atomic_file.hpp"
#include "engine/json_input.hpp"
#include "engine/io/text_file.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

namespace learning {

namespace {

using nlohmann::json;

constexpr int kFormatVersion = 1;
constexpr const char* kFormatName = "macdec-controller";

json row_json(const double* row, int n) {
  json a = json::array();
  for (int i = 0; i < n; ++i) a.push_back(row[i]);
  return a;
}

// A row of n numbers.
void read_row(const engine::JsonArray& row, double* out, int n) {
  for (int i = 0; i < n; ++i) out[i] = row.number(static_cast<std::size_t>(i));
}

}  // namespace

std::string controller_to_json(const JointController& jc) {
  validate(jc);
  json agents = json::array();
  for (std::size_t n = 0; n < jc.agents.size(); ++n) {
    const Controller& c = jc.agents[n];
    const int Q = c.nodes(), O = c.observations(), M = c.actions();
    json lambda0 = json::array(), delta = json::array(), lambda = json::array();
    for (int q = 0; q < Q; ++q) {
      lambda0.push_back(row_json(c.lambda0.row(q).data(), M));
      json dq = json::array(), lq = json::array();
      for (int o = 0; o < O; ++o) {
        dq.push_back(row_json(c.delta_block(o).row(q).data(), Q));
        lq.push_back(row_json(c.lambda_block(o).row(q).data(), M));
      }
      delta.push_back(std::move(dq));
      lambda.push_back(std::move(lq));
    }
    json a = {{"nodes", Q}, {"observations", O}, {"actions", M}, {"mu", row_json(c.mu.data(), Q)},
              {"lambda0", std::move(lambda0)}, {"delta", std::move(delta)}, {"lambda", std::move(lambda)}};
    if (!jc.agent_types.empty()) a["type"] = jc.agent_types[n];
    agents.push_back(std::move(a));
  }
  json doc = {{"format", kFormatName}, {"version", kFormatVersion}, {"scenario_hash", jc.scenario_hash},
              {"agents", std::move(agents)}};
  return doc.dump() + "\n";
}

JointController controller_from_json(const std::string& text, const std::string& source) {
  const engine::JsonSource file{source};
  const json doc = engine::parse_json_text(text, source);
  const engine::JsonObject top(doc, file);
  top.only({"format", "version", "scenario_hash", "agents"});
  if (top.string("format") != kFormatName)
    top.fail("format", std::string("expected \"") + kFormatName + "\" (not a controller file?), got " +
                           engine::describe_json(top.value("format")));
  const json& version = top.value("version");
  if (!version.is_number_integer() || version.get<long long>() != kFormatVersion)
    top.fail("version", "expected controller format version " + std::to_string(kFormatVersion) + ", got " +
                            engine::describe_json(version) + " (unsupported controller format version)");
  JointController jc;
  jc.scenario_hash = top.string_or("scenario_hash", "");
  const engine::JsonArray agents = top.array("agents", 1);
  std::size_t typed = 0;
  for (std::size_t n = 0; n < agents.size(); ++n) {
    const engine::JsonObject a = agents.object(n);
    a.only({"type", "nodes", "observations", "actions", "mu", "lambda0", "delta", "lambda"});
    const ControllerShape shape{static_cast<int>(a.integer("nodes", 1, 1'000'000)),
                                static_cast<int>(a.integer("observations", 1, 1'000'000)),
                                static_cast<int>(a.integer("actions", 1, 1'000'000))};
    const int Q = shape.nodes, O = shape.observations, M = shape.actions;
    if (static_cast<long long>(Q) * O * std::max(Q, M) > 100'000'000LL)
      a.fail_here("expected at most 1e8 entries in delta and lambda (controller too large)");
    const auto uQ = static_cast<std::size_t>(Q), uO = static_cast<std::size_t>(O), uM = static_cast<std::size_t>(M);
    Controller c(shape);
    read_row(a.array("mu", uQ, uQ), c.mu.data(), Q);
    const engine::JsonArray l0 = a.array("lambda0", uQ, uQ), d = a.array("delta", uQ, uQ), l = a.array("lambda", uQ, uQ);
    for (int q = 0; q < Q; ++q) {
      const auto uq = static_cast<std::size_t>(q);
      read_row(l0.array(uq, uM, uM), c.lambda0.row(q).data(), M);
      const engine::JsonArray dq = d.array(uq, uO, uO), lq = l.array(uq, uO, uO);
      for (int o = 0; o < O; ++o) {
        const auto uo = static_cast<std::size_t>(o);
        read_row(dq.array(uo, uQ, uQ), c.delta_block(o).row(q).data(), Q);
        read_row(lq.array(uo, uM, uM), c.lambda_block(o).row(q).data(), M);
      }
    }
    try {
      validate(c);
    } catch (const std::invalid_argument& e) {
      a.fail_here(e.what());
    }
    if (a.has("type")) {
      jc.agent_types.push_back(a.string("type"));
      ++typed;
    }
    jc.agents.push_back(std::move(c));
  }
  if (typed != 0 && typed != agents.size()) top.fail("agents", "expected a \"type\" in every agent or in none");
  return jc;
}

void save_controller(const JointController& controller, const std::filesystem::path& path) {
  const std::string text = controller_to_json(controller);
  engine::write_file_atomically(path, text);
}

JointController load_controller(const std::filesystem::path& path) {
  return controller_from_json(engine::read_text_file(path), path.string());
}

}  // namespace learning

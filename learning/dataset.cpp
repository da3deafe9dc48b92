#include "learning/dataset.hpp"

#include "engine/io/atomic_file.hpp"
#include "engine/json_input.hpp"
#include "engine/io/text_file.hpp"
#include "learning/dataset_limits.hpp"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

namespace learning {

namespace {

using nlohmann::json;
constexpr const char* kFormatName = "macdec-dataset";

std::string num(double x) { return json(x).dump(); }

json header_json(const DatasetHeader& h, std::size_t episodes) {
  json agents = json::array();
  for (const auto& a : h.agents) {
    json agent = {{"type", a.type}, {"observations", a.observations}, {"actions", a.actions}};
    if (a.has_valid_sets()) {
      // One list of valid macro-action indices per observation.
      json valid = json::array();
      for (int o = 0; o < a.observations; ++o) {
        json set = json::array();
        for (int m = 0; m < a.actions; ++m)
          if (a.valid[static_cast<std::size_t>(o) * static_cast<std::size_t>(a.actions) + static_cast<std::size_t>(m)])
            set.push_back(m);
        valid.push_back(std::move(set));
      }
      agent["valid"] = std::move(valid);
    }
    agents.push_back(std::move(agent));
  }
  json behaviour = {{"policy", h.behaviour_policy}, {"rho", h.rho}};
  if (!h.behaviour_controller.empty()) {  // only then: files without a controller keep their bytes
    behaviour["controller"] = h.behaviour_controller;
    behaviour["epsilon"] = h.behaviour_epsilon;
  }
  return {{"format", kFormatName},
          {"version", h.format_version},
          {"scenario", {{"name", h.scenario_name}, {"hash", h.scenario_hash}}},
          {"behaviour", std::move(behaviour)},
          {"seed", h.seed},
          {"episodes", episodes},
          {"program_version", h.program_version},
          {"gamma", h.gamma},
          {"agents", std::move(agents)}};
}

// agents[n].valid: |O_n| lists of distinct macro-action indices, each list non-empty.
ValidMask parse_valid_sets(const engine::JsonArray& v, const AgentSpec& spec) {
  const auto M = static_cast<std::size_t>(spec.actions);
  ValidMask mask(static_cast<std::size_t>(spec.observations) * M, 0);
  for (std::size_t o = 0; o < v.size(); ++o) {
    const engine::JsonArray set = v.array(o, 1);
    for (std::size_t k = 0; k < set.size(); ++k) {
      const auto i = static_cast<std::size_t>(set.integer(k, 0, spec.actions - 1));
      if (mask[o * M + i]) set.fail(k, "expected distinct macro-actions, got " + std::to_string(i) + " twice");
      mask[o * M + i] = 1;
    }
  }
  return mask;
}

DatasetHeader parse_header(const json& doc, const std::optional<std::string>& expected_hash, const engine::JsonSource& source) {
  const engine::JsonObject top(doc, source);
  if (top.string("format") != kFormatName)
    top.fail("format", std::string("expected \"") + kFormatName + "\" (not a dataset file?), got " +
                           engine::describe_json(top.value("format")));
  const json& version = top.value("version");
  if (!version.is_number_integer() || version.get<long long>() < kOldestDatasetFormatVersion ||
      version.get<long long>() > kDatasetFormatVersion)
    top.fail("version", "expected a dataset format version this program reads (" +
                            std::to_string(kOldestDatasetFormatVersion) + " to " + std::to_string(kDatasetFormatVersion) +
                            "), got " + engine::describe_json(version) + " (unsupported dataset format version)");
  top.only({"format", "version", "scenario", "behaviour", "seed", "episodes", "program_version", "gamma", "agents"});
  DatasetHeader h;
  h.format_version = static_cast<int>(version.get<long long>());
  const engine::JsonObject scenario = top.object("scenario");
  scenario.only({"name", "hash"});
  h.scenario_name = scenario.string("name");
  h.scenario_hash = scenario.string("hash");
  if (expected_hash && h.scenario_hash != *expected_hash)
    scenario.fail("hash", "expected the scenario hash \"" + *expected_hash + "\", got \"" + h.scenario_hash +
                              "\" (data from another scenario or scenario version)");
  const engine::JsonObject behaviour = top.object("behaviour");
  if (h.format_version >= 2)
    behaviour.only({"policy", "rho", "controller", "epsilon"});
  else
    behaviour.only({"policy", "rho"});
  h.behaviour_policy = behaviour.string("policy");
  h.rho = behaviour.number("rho", 0.0, 1.0);
  if (behaviour.has("controller") != behaviour.has("epsilon"))
    behaviour.fail(behaviour.has("controller") ? "epsilon" : "controller",
                   "expected behaviour.controller and behaviour.epsilon together (a collection with a controller "
                   "names both), got only one");
  if (behaviour.has("controller")) {
    h.behaviour_controller = behaviour.string("controller");
    if (h.behaviour_controller.empty()) behaviour.fail("controller", "expected a controller fingerprint, got \"\"");
    h.behaviour_epsilon = behaviour.number("epsilon", 0.0, 1.0);
  }
  h.seed = top.unsigned_integer("seed");
  h.episode_count = static_cast<std::size_t>(top.integer("episodes", 0, std::int64_t{1} << 62));
  h.program_version = top.string("program_version");
  h.gamma = top.number("gamma", engine::Interval{0.0, 1.0, true, false});
  const engine::JsonArray agents = top.array("agents", 1);
  for (std::size_t n = 0; n < agents.size(); ++n) {
    const engine::JsonObject a = agents.object(n);
    if (h.format_version >= 2)
      a.only({"type", "observations", "actions", "valid"});
    else
      a.only({"type", "observations", "actions"});
    AgentSpec spec;
    spec.type = a.string("type");
    const std::int64_t o = a.integer("observations", 1, 100'000'000);
    const std::int64_t m = a.integer("actions", 1, 100'000'000);
    try {
      check_table_size(a.path(), o, m);
    } catch (const std::invalid_argument& e) {
      source.fail("", e.what());
    }
    spec.observations = static_cast<int>(o);
    spec.actions = static_cast<int>(m);
    if (a.has("valid")) spec.valid = parse_valid_sets(a.array("valid", spec.observations, spec.observations), spec);
    h.agents.push_back(std::move(spec));
  }
  try {
    validate_header(h);
  } catch (const DatasetRuleError& e) {
    source.fail(e.field(), e.message());
  }
  return h;
}

engine::EpisodeLog parse_episode(const json& doc, const DatasetHeader& h, std::size_t index, const engine::JsonSource& source) {
  const engine::JsonObject record(doc, source);
  record.only({"episode", "decisions", "rewards"});
  const std::int64_t k = record.integer("episode", 0, INT64_MAX);
  if (k != static_cast<std::int64_t>(index))
    record.fail("episode", "expected episode number " + std::to_string(index) + " (in order), got " + std::to_string(k));
  engine::EpisodeLog e;
  const engine::JsonArray decisions = record.array("decisions");
  e.decisions.reserve(decisions.size());
  const auto agents = static_cast<std::int64_t>(h.agents.size());
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    // [time, agent, observation, action, probability]; indices against the agent's sets are
    // checked by validate_episode.
    const engine::JsonArray d = decisions.array(i, 5, 5);
    engine::Decision x;
    x.time = d.number(0);
    x.agent = static_cast<int>(d.integer(1, 0, agents - 1));
    x.observation = static_cast<int>(d.integer(2, -1, 100'000'000));
    x.action = static_cast<int>(d.integer(3, -1, 100'000'000));
    x.probability = d.number(4);
    e.decisions.push_back(x);
  }
  const engine::JsonArray rewards = record.array("rewards");
  e.rewards.reserve(rewards.size());
  for (std::size_t i = 0; i < rewards.size(); ++i) {
    const engine::JsonArray r = rewards.array(i, 2, 2);  // [time, value]
    e.rewards.push_back({r.number(0), r.number(1)});
  }
  try {
    validate_episode(h, e);
  } catch (const DatasetRuleError& ex) {
    source.fail(ex.field(), ex.message());
  }
  return e;
}

}  // namespace

void validate_header(const DatasetHeader& h) {
  if (h.format_version < kOldestDatasetFormatVersion || h.format_version > kDatasetFormatVersion)
    throw DatasetRuleError("version", "unsupported dataset format version " + std::to_string(h.format_version));
  if (!(h.rho >= 0.0 && h.rho <= 1.0)) throw DatasetRuleError("behaviour.rho", "rho " + num(h.rho) + " outside [0, 1]");
  if (!(h.gamma > 0.0 && h.gamma <= 1.0)) throw DatasetRuleError("gamma", "gamma " + num(h.gamma) + " outside (0, 1]");
  if (!(h.behaviour_epsilon >= 0.0 && h.behaviour_epsilon <= 1.0))
    throw DatasetRuleError("behaviour.epsilon", "epsilon " + num(h.behaviour_epsilon) + " outside [0, 1]");
  if (h.behaviour_controller.empty() && h.behaviour_epsilon != 0.0)
    throw DatasetRuleError("behaviour.epsilon", "epsilon " + num(h.behaviour_epsilon) + " without a behaviour.controller");
  if (!h.behaviour_controller.empty() && h.format_version < 2)
    throw DatasetRuleError("behaviour.controller", "format version 1 carries no behaviour controller");
  if (h.agents.empty()) throw DatasetRuleError("agents", "no agents");
  for (std::size_t n = 0; n < h.agents.size(); ++n) {
    const AgentSpec& a = h.agents[n];
    const std::string agent = "agents[" + std::to_string(n) + "]";
    if (a.observations < 1 || a.actions < 1)
      throw DatasetRuleError(agent, "observations and actions must be >= 1");
    if (!a.has_valid_sets()) continue;
    if (h.format_version < 2)
      throw DatasetRuleError(agent + ".valid", "format version 1 carries no valid macro-action sets");
    const auto M = static_cast<std::size_t>(a.actions);
    if (a.valid.size() != static_cast<std::size_t>(a.observations) * M)
      throw DatasetRuleError(agent + ".valid", "the valid-set mask has " + std::to_string(a.valid.size()) +
                                                   " entries, not observations x actions");
    for (std::size_t o = 0; o < static_cast<std::size_t>(a.observations); ++o) {
      bool any = false;
      for (std::size_t m = 0; m < M; ++m) any = any || a.valid[o * M + m] != 0;
      if (!any)
        throw DatasetRuleError(agent + ".valid[" + std::to_string(o) + "]",
                               "observation " + std::to_string(o) + " has no valid macro-action");
    }
  }
}

void validate_episode(const DatasetHeader& h, const engine::EpisodeLog& e) {
  if (e.decisions.empty()) throw DatasetRuleError("decisions", "episode without decisions");
  if (e.decisions.front().time != 0.0)
    throw DatasetRuleError("decisions[0][0]", "the first decision is at time " + num(e.decisions.front().time) + ", not 0");
  double last = 0.0;
  for (std::size_t i = 0; i < e.decisions.size(); ++i) {
    const auto& d = e.decisions[i];
    // decisions[i] is [time, agent, observation, action, probability]; the path of item k is
    // built only when a rule breaks.
    auto at = [i](int k) { return "decisions[" + std::to_string(i) + "][" + std::to_string(k) + "]"; };
    if (!std::isfinite(d.time)) throw DatasetRuleError(at(0), "time is not finite");
    if (d.time < last)
      throw DatasetRuleError(at(0), "time " + num(d.time) + " goes backwards (previous " + num(last) + ")");
    last = d.time;
    if (d.agent < 0 || d.agent >= static_cast<int>(h.agents.size()))
      throw DatasetRuleError(at(1), "agent " + std::to_string(d.agent) + " outside [0, " +
                                             std::to_string(h.agents.size()) + ")");
    const AgentSpec& a = h.agents[static_cast<std::size_t>(d.agent)];
    if (d.observation < 0 || d.observation >= a.observations)
      throw DatasetRuleError(at(2), "observation " + std::to_string(d.observation) + " outside [0, " +
                                             std::to_string(a.observations) + ") of agent " + std::to_string(d.agent));
    if (d.action < 0 || d.action >= a.actions)
      throw DatasetRuleError(at(3), "macro-action " + std::to_string(d.action) + " outside the " +
                                             std::to_string(a.actions) + " macro-actions of agent " +
                                             std::to_string(d.agent));
    if (!(d.probability > 0.0 && d.probability <= 1.0))
      throw DatasetRuleError(at(4), "behaviour probability " + num(d.probability) + " outside (0, 1]");
    check_probability_finite([&] { return at(4); }, d.probability);
    if (a.has_valid_sets() &&
        !a.valid[static_cast<std::size_t>(d.observation) * static_cast<std::size_t>(a.actions) + static_cast<std::size_t>(d.action)])
      throw DatasetRuleError(at(3), "macro-action " + std::to_string(d.action) +
                                             " is not in the initiation set of observation " +
                                             std::to_string(d.observation));
  }
  check_reward_sum(e);
  last = 0.0;
  for (std::size_t i = 0; i < e.rewards.size(); ++i) {
    const auto& r = e.rewards[i];
    // rewards[i] is [time, value].
    auto at = [i](int k) { return "rewards[" + std::to_string(i) + "][" + std::to_string(k) + "]"; };
    if (!std::isfinite(r.time)) throw DatasetRuleError(at(0), "time is not finite");
    if (!std::isfinite(r.value)) throw DatasetRuleError(at(1), "value is not finite");
    if (r.time < last)
      throw DatasetRuleError(at(0), "time " + num(r.time) + " goes backwards (previous " + num(last) + ")");
    last = r.time;
  }
}

void save_dataset(const Dataset& dataset, const std::filesystem::path& path) {
  validate_header(dataset.header);
  for (std::size_t k = 0; k < dataset.episodes.size(); ++k) {
    try {
      validate_episode(dataset.header, dataset.episodes[k]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("save_dataset: episode " + std::to_string(k) + ": " + e.what());
    }
  }
  std::string text = header_json(dataset.header, dataset.episodes.size()).dump() + '\n';
  for (std::size_t k = 0; k < dataset.episodes.size(); ++k) {
    const auto& e = dataset.episodes[k];
    json decisions = json::array(), rewards = json::array();
    for (const auto& d : e.decisions)
      decisions.push_back(json::array({d.time, d.agent, d.observation, d.action, d.probability}));
    for (const auto& r : e.rewards) rewards.push_back(json::array({r.time, r.value}));
    text += json{{"episode", k}, {"decisions", std::move(decisions)}, {"rewards", std::move(rewards)}}.dump();
    text += '\n';
  }
  engine::write_file_atomically(path, text);
}

Dataset load_dataset(const std::filesystem::path& path, const std::optional<std::string>& expected_hash) {
  const std::string file = path.string();
  if (const std::string problem = engine::input_file_problem(path); !problem.empty())
    throw engine::InputError(file, "", problem);
  std::ifstream in(path, std::ios::binary);
  Dataset data;
  std::string line;
  engine::JsonSource source{file};
  bool have_header = false;
  for (engine::LineRead got; (got = engine::read_line(in, line)) != engine::LineRead::end;) {
    ++source.line;
    if (got == engine::LineRead::too_long)
      source.fail("", "a record longer than " + std::to_string(engine::kMaxRecordBytes >> 20) +
                          " MiB (the limit of a dataset line); refusing to parse it");
    if (got == engine::LineRead::unterminated) source.fail("", "the last line is not terminated (truncated file?)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) source.fail("", "empty line");
    json doc = engine::parse_json_text(line, file, source.line);
    const engine::JsonTeardown teardown(doc);  // a record's tree goes without allocating
    if (!have_header) {
      data.header = parse_header(doc, expected_hash, source);
      data.episodes.reserve(std::min<std::size_t>(data.header.episode_count, 1'000'000));
      have_header = true;
      continue;
    }
    if (data.episodes.size() == data.header.episode_count)
      source.fail("", "more episode records than the " + std::to_string(data.header.episode_count) +
                          " the header announces");
    data.episodes.push_back(parse_episode(doc, data.header, data.episodes.size(), source));
  }
  if (in.bad()) source.fail("", "read error");
  if (!have_header) throw engine::InputError(file, "", "empty file: no header", 1);
  if (data.episodes.size() != data.header.episode_count)
    throw engine::InputError(file, "",
                             "the file ends after " + std::to_string(data.episodes.size()) +
                                 " episodes; the header announces " + std::to_string(data.header.episode_count),
                             source.line + 1);
  return data;
}

Dataset slice(const Dataset& dataset, std::size_t begin, std::size_t end) {
  if (begin > end || end > dataset.episodes.size())
    throw std::invalid_argument("slice: [" + std::to_string(begin) + ", " + std::to_string(end) + ") outside the " +
                                std::to_string(dataset.episodes.size()) + " episodes");
  Dataset out;
  out.header = dataset.header;
  out.episodes.assign(dataset.episodes.begin() + static_cast<std::ptrdiff_t>(begin),
                      dataset.episodes.begin() + static_cast<std::ptrdiff_t>(end));
  out.header.episode_count = out.episodes.size();
  return out;
}

}  // namespace learning

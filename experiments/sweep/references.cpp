#include "experiments/sweep/references.hpp"

#include <filesystem>

#include "engine/json_input.hpp"
#include "engine/io/text_file.hpp"
#include "experiments/on_policy.hpp"
#include "experiments/sweep/records.hpp"
#include "experiments/sweep/seeds.hpp"
#include "models/policies/builtin_policies.hpp"

namespace experiments {

namespace fs = std::filesystem;
using json = nlohmann::json;

nlohmann::json to_json(const ReferenceRow& row) {
  return {{"policy", row.policy},
          {"rho", row.rho},
          {"onpolicy_value", to_json(row.onpolicy_value)},
          {"victims_saved", to_json(row.victims_saved)},
          {"victims_lost", to_json(row.victims_lost)}};
}

std::vector<ReferenceRow> reference_rows(const SweepConfig& config, const models::Scenario& scenario,
                                         const std::vector<ReferenceRow>& reusable, engine::ThreadPool& pool) {
  const fs::path path = fs::path(config.output_dir) / "references.json";
  std::vector<ReferenceRow> rows;
  if (fs::exists(path)) return read_references_file(path.string(), config);
  const std::uint64_t seed = seed_for(config, 0, SeedPurpose::reference);
  const auto episodes = static_cast<std::size_t>(config.evaluation.reference_episodes);
  auto row = [&](const std::string& policy, double rho) {
    // The same experiment (reusable_references) ran it with the same seed and episode count.
    for (const ReferenceRow& r : reusable)
      if (r.policy == policy && r.rho == rho) return r;
    const auto r = evaluate_on_policy(scenario, models::builtin_policy_factory(policy, scenario, rho), seed, episodes, pool);
    return ReferenceRow{policy, rho, r.discounted_return, r.saved, r.lost};
  };
  rows.push_back(row("expert", 1.0));
  for (double rho : config.grid.rho) rows.push_back(row("behaviour", rho));
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows) out.push_back(to_json(r));
  write_file_atomically(path.string(), out.dump(2) + "\n");
  return rows;
}

std::vector<ReferenceRow> read_references_file(const std::string& file, const SweepConfig& config) {
  const std::vector<ReferenceRow> rows = read_references_file(file);
  // Exactly the rows reference_rows writes: the expert, then the behaviour policy per grid.rho.
  std::vector<std::pair<std::string, double>> expected{{"expert", 1.0}};
  for (double rho : config.grid.rho) expected.emplace_back("behaviour", rho);
  std::string want = "the expert row and one behaviour row per grid.rho (";
  for (std::size_t i = 1; i < expected.size(); ++i) want += (i > 1 ? ", " : "") + engine::format_number(expected[i].second);
  want += ")";
  for (const auto& [policy, rho] : expected) {
    std::size_t n = 0;
    for (const auto& r : rows) n += r.policy == policy && r.rho == rho;
    if (n != 1)
      throw engine::InputError(file, "", "expected " + want + ", got " + std::to_string(rows.size()) + " rows, " +
                                             std::to_string(n) + " of them for " + policy + " rho=" +
                                             engine::format_number(rho) + " (a damaged file: remove it to recompute it)");
  }
  if (rows.size() != expected.size())
    throw engine::InputError(file, "", "expected " + want + ", got " + std::to_string(rows.size()) +
                                           " rows (a damaged file: remove it to recompute it)");
  return rows;
}

std::vector<ReferenceRow> read_references_file(const std::string& file) {
  const std::string text = engine::read_text_file(file);
  const json doc = engine::parse_json_text(text, file);
  // The line where the i-th top-level entry starts.
  auto entry_line = [&](std::size_t index) {
    std::size_t line = 1, seen = 0;
    int depth = 0;
    bool in_string = false, escape = false;
    for (char c : text) {
      if (c == '\n') ++line;
      if (in_string) {
        if (escape) escape = false;
        else if (c == '\\') escape = true;
        else if (c == '"') in_string = false;
        continue;
      }
      if (c == '"') in_string = true;
      if (c == '{' || c == '[') {
        if (depth == 1 && seen++ == index) return line;
        ++depth;
      }
      if (c == '}' || c == ']') --depth;
    }
    return line;
  };
  engine::JsonSource source{file, 1};
  const engine::JsonArray rows(doc, source, "");
  std::vector<ReferenceRow> out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    source.line = entry_line(i);
    const engine::JsonObject row = rows.object(i);
    row.only({"policy", "rho", "onpolicy_value", "victims_saved", "victims_lost"});
    auto statistic = [&](const char* key) {
      const engine::JsonObject st = row.object(key);
      st.only({"mean", "sd", "se", "n"});
      return Statistic{st.number("mean"), st.number("sd"), st.number("se"), static_cast<int>(st.integer("n", 0, INT32_MAX))};
    };
    out.push_back({row.choice("policy", {"expert", "behaviour"}), row.number("rho", 0.0, 1.0), statistic("onpolicy_value"),
                   statistic("victims_saved"), statistic("victims_lost")});
  }
  return out;
}

}  // namespace experiments

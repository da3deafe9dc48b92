// `rowsearch`, single-row changes scored by the simulator on common random numbers
// (learning/row_search.hpp), as a registered learner. Not batch: it needs an EpisodeSource
// (LearnerRun::simulator). Beyond the paper. Reactive: |Q| = 1.
// Section "rowsearch": init (frequency | awr | a controller file), rounds T (4), rows R (16),
// screen_episodes N (300), validation_episodes V (1000), max_changes (4), min_t (2). With init
// "awr" the "awr" section's fields apply.
#include <stdexcept>

#include "learning/learner_registry.hpp"
#include "learning/learners/awr_learner.hpp"
#include "learning/learners/init_choice.hpp"
#include "learning/row_search.hpp"

namespace learning {

namespace {

using nlohmann::json;

struct RowSearchLearnerSettings final : LearnerSettings {
  InitChoice start;
  RowSearchSettings search;
  AwrSettings awr;  // init "awr"
  json to_json() const override {
    return {{"rowsearch",
             {{"init", start.init},
              {"rounds", search.rounds},
              {"rows", search.rows},
              {"screen_episodes", search.screen_episodes},
              {"validation_episodes", search.validation_episodes},
              {"max_changes", search.max_changes},
              {"min_t", search.min_t}}},
            {"awr", awr_section_json(awr)}};
  }
};

json change_json(const RowChange& c) {
  return {{"agent", c.agent},
          {"observation", c.observation == RowChange::kFirstDecision ? json("first decision") : json(c.observation)},
          {"action", c.action},
          {"gain", c.gain},
          {"t", c.t}};
}

class RowSearchLearner final : public Learner {
 public:
  std::string name() const override { return "rowsearch"; }
  std::string label() const override { return "row search"; }
  bool beyond_paper() const override { return true; }
  bool needs_simulator() const override { return true; }
  std::vector<std::string> sections() const override { return {"rowsearch", "awr"}; }
  std::vector<LearnerField> fields() const override {
    using K = LearnerField::Kind;
    return {{"rowsearch", "init", K::text, "frequency", "the start: frequency | awr | a controller file"},
            {"rowsearch", "rounds", K::integer, "4", "rounds T (it stops early at a round that accepts nothing)"},
            {"rowsearch", "rows", K::integer, "16", "rows R screened per round: those that decided most"},
            {"rowsearch", "screen_episodes", K::integer, "300", "episodes N per candidate, on the round's common seeds"},
            {"rowsearch", "validation_episodes", K::integer, "1000", "episodes V on fresh common seeds that accept a change"},
            {"rowsearch", "max_changes", K::integer, "4", "at most this many changes tried per round"},
            {"rowsearch", "min_t", K::number, "2", "a change passes the screening with paired t >= min_t"},
            {"awr", "beta", K::number, "1", "init awr: its temperature"},
            {"awr", "w_max", K::number, "20", "init awr: its weight cap"},
            {"awr", "greedy", K::boolean, "true", "init awr: greedy"}};
  }
  std::shared_ptr<const LearnerSettings> parse(const SectionLookup& sections) const override {
    auto s = std::make_shared<RowSearchLearnerSettings>();
    if (const engine::JsonObject* r = sections("rowsearch")) {
      r->only({"init", "rounds", "rows", "screen_episodes", "validation_episodes", "max_changes", "min_t"});
      s->start = parse_init_choice(*r);
      RowSearchSettings& x = s->search;
      x.rounds = static_cast<int>(r->integer_or("rounds", x.rounds, 1, 10'000));
      x.rows = static_cast<int>(r->integer_or("rows", x.rows, 1, 1'000'000));
      x.screen_episodes = static_cast<std::size_t>(
          r->integer_or("screen_episodes", static_cast<std::int64_t>(x.screen_episodes), 2, 10'000'000));
      x.validation_episodes = static_cast<std::size_t>(
          r->integer_or("validation_episodes", static_cast<std::int64_t>(x.validation_episodes), 1, 10'000'000));
      x.max_changes = static_cast<int>(r->integer_or("max_changes", x.max_changes, 1, 1'000'000));
      x.min_t = r->number_or("min_t", x.min_t, -1e6, 1e6);
    }
    s->awr = parse_awr_section(sections("awr"));
    return s;
  }
  LearnerResult learn(const LearnerSettings& settings, const LearnerRun& run) const override {
    const auto& s = dynamic_cast<const RowSearchLearnerSettings&>(settings);
    if (run.simulator == nullptr)
      throw std::invalid_argument("rowsearch simulates: it needs an environment (a scenario or a problem)");
    for (int q : run.nodes)
      if (q != 1) throw std::invalid_argument("rowsearch learns reactive controllers: |Q| must be 1");
    const std::vector<ActionRestriction> restrictions =
        run.restrict_to_initiation_sets ? action_restrictions(*run.train) : std::vector<ActionRestriction>{};
    JointController init = init_controller(s.start, s.awr, *run.train);
    // The executor's rows: a controller file's rows projected onto the valid sets, as it runs them.
    if (run.restrict_to_initiation_sets) init = executed_controller(init, *run.train);
    const RowSearchResult r = run_row_search(init, restrictions, *run.simulator, s.search, run.seeds.simulation, *run.pool);
    LearnerResult out;
    out.controller = r.controller;
    out.simulated_episodes = r.simulated_episodes;
    json rounds = json::array();
    for (const auto& round : r.rounds) {
      out.curve.push_back({round.simulated_episodes, round.validation_after});
      json accepted = json::array();
      for (const auto& c : round.accepted) accepted.push_back(change_json(c));
      rounds.push_back({{"round", round.round},
                        {"simulated_episodes", round.simulated_episodes},
                        {"screen_value", round.screen_value},
                        {"candidates", round.candidates},
                        {"passed", round.passed},
                        {"validation_before", round.validation_before},
                        {"validation_after", round.validation_after},
                        {"accepted", std::move(accepted)}});
    }
    out.log = {{"rounds", std::move(rounds)}};
    return out;
  }
};

}  // namespace

std::unique_ptr<Learner> make_row_search_learner() { return std::make_unique<RowSearchLearner>(); }

}  // namespace learning

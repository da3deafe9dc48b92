// `mcem`, Monte-Carlo EM with the simulator (learning/mcem.hpp), as a registered learner. Not
// batch: it needs an EpisodeSource (LearnerRun::simulator). Beyond the paper.
// Section "mcem": init (frequency | awr | a controller file), iterations T (30),
// episodes_per_iteration N (200), epsilon E (0.1), em_steps (3), validation_episodes V (200),
// noise eta (0.05); |Q| is the run's. With init "awr" the "awr" section's fields apply.
#include <stdexcept>

#include "learning/awr.hpp"
#include "learning/learner_registry.hpp"
#include "learning/learners/awr_learner.hpp"
#include "learning/learners/init_choice.hpp"
#include "learning/mcem.hpp"
#include "learning/valid_sets.hpp"

namespace learning {

namespace {

using nlohmann::json;

struct McemLearnerSettings final : LearnerSettings {
  InitChoice start;
  McemSettings mcem;
  AwrSettings awr;  // init "awr"
  json to_json() const override {
    return {{"mcem",
             {{"init", start.init},
              {"iterations", mcem.iterations},
              {"episodes_per_iteration", mcem.episodes_per_iteration},
              {"epsilon", mcem.epsilon},
              {"em_steps", mcem.em_steps},
              {"validation_episodes", mcem.validation_episodes},
              {"noise", mcem.noise}}},
            {"awr", awr_section_json(awr)}};
  }
};

class McemLearner final : public Learner {
 public:
  std::string name() const override { return "mcem"; }
  std::string label() const override { return "Monte-Carlo EM"; }
  bool beyond_paper() const override { return true; }
  bool has_nodes() const override { return true; }
  bool needs_simulator() const override { return true; }
  std::vector<std::string> sections() const override { return {"mcem", "awr"}; }
  std::vector<LearnerField> fields() const override {
    using K = LearnerField::Kind;
    return {{"mcem", "init", K::text, "frequency", "the start's rows: frequency | awr | a controller file"},
            {"mcem", "iterations", K::integer, "30", "iterations T"},
            {"mcem", "episodes_per_iteration", K::integer, "200", "episodes N collected with the current controller"},
            {"mcem", "epsilon", K::number, "0.1", "share E of uniformly random decisions in the collected episodes"},
            {"mcem", "em_steps", K::integer, "3", "PoEM updates per iteration on its N episodes"},
            {"mcem", "validation_episodes", K::integer, "200", "episodes V on common seeds that accept or reject"},
            {"mcem", "noise", K::number, "0.05", "eta: the start mixes each init row with eta Dirichlet(1)"},
            {"awr", "beta", K::number, "1", "init awr: its temperature"},
            {"awr", "w_max", K::number, "20", "init awr: its weight cap"},
            {"awr", "greedy", K::boolean, "true", "init awr: greedy"}};
  }
  std::shared_ptr<const LearnerSettings> parse(const SectionLookup& sections) const override {
    auto s = std::make_shared<McemLearnerSettings>();
    if (const engine::JsonObject* m = sections("mcem")) {
      m->only({"init", "iterations", "episodes_per_iteration", "epsilon", "em_steps", "validation_episodes", "noise"});
      s->start = parse_init_choice(*m);
      s->mcem.iterations = static_cast<int>(m->integer_or("iterations", s->mcem.iterations, 1, 100'000));
      s->mcem.episodes_per_iteration = static_cast<std::size_t>(
          m->integer_or("episodes_per_iteration", static_cast<std::int64_t>(s->mcem.episodes_per_iteration), 1, 10'000'000));
      s->mcem.epsilon = m->number_or("epsilon", s->mcem.epsilon, 0.0, 1.0);
      s->mcem.em_steps = static_cast<int>(m->integer_or("em_steps", s->mcem.em_steps, 1, 100'000));
      s->mcem.validation_episodes = static_cast<std::size_t>(
          m->integer_or("validation_episodes", static_cast<std::int64_t>(s->mcem.validation_episodes), 1, 10'000'000));
      s->mcem.noise = m->number_or("noise", s->mcem.noise, 0.0, 1.0);
    }
    s->awr = parse_awr_section(sections("awr"));
    return s;
  }
  LearnerResult learn(const LearnerSettings& settings, const LearnerRun& run) const override {
    const auto& s = dynamic_cast<const McemLearnerSettings&>(settings);
    if (run.simulator == nullptr) throw std::invalid_argument("mcem simulates: it needs an environment (a scenario or a problem)");
    if (run.nodes.size() != 1) throw std::invalid_argument("mcem: one |Q| for every agent");
    McemSettings m = s.mcem;
    m.nodes = run.nodes.front();
    const std::vector<ActionRestriction> restrictions =
        run.restrict_to_initiation_sets ? action_restrictions(*run.train) : std::vector<ActionRestriction>{};
    const McemResult r = run_mcem(init_controller(s.start, s.awr, *run.train), restrictions, *run.simulator, m,
                                  run.seeds.simulation, *run.pool);
    LearnerResult out;
    out.controller = r.controller;
    out.simulated_episodes = r.simulated_episodes;
    json iterations = json::array();
    for (const auto& it : r.iterations) {
      out.curve.push_back({it.simulated_episodes, it.accepted ? it.candidate_value : it.current_value});
      iterations.push_back({{"iteration", it.iteration},
                            {"simulated_episodes", it.simulated_episodes},
                            {"current_value", it.current_value},
                            {"candidate_value", it.candidate_value},
                            {"objective_ess", it.objective_ess},
                            {"weight_ess", it.weight_ess},
                            {"accepted", it.accepted}});
    }
    out.log = {{"iterations", std::move(iterations)}, {"accepted", r.accepted}};
    return out;
  }
};

}  // namespace

std::unique_ptr<Learner> make_mcem_learner() { return std::make_unique<McemLearner>(); }

}  // namespace learning

#include "learning/learners/slot_learners.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

#include "engine/random_stream.hpp"
#include "learning/estimators.hpp"
#include "learning/learner_registry.hpp"
#include "learning/valid_sets.hpp"

namespace learning {

namespace {

using nlohmann::json;
using Kind = LearnerField::Kind;

std::vector<LearnerField> poem_fields() {
  return {
      {"poem", "tolerance", Kind::number, "1e-6", "stop when the relative gain of the objective falls below this"},
      {"poem", "max_iterations", Kind::integer, "300", "at most this many EM updates"},
      {"poem", "weights", Kind::text, "paper", "importance weights of the epoch rewards: paper | clipped | none"},
      {"poem", "weight_clip", Kind::number, "unset", "the clip c of weights = clipped (unset: the Ionides rule)"},
      {"poem", "temper", Kind::number, "1", "tempering P in (0, 1] (P0 of the geometric schedule)"},
      {"poem", "temper_schedule", Kind::text, "constant", "constant | geometric"},
      {"poem", "temper_iterations", Kind::integer, "0", "geometric only: tempered E-steps"},
      {"poem", "prior", Kind::number, "0", "MAP-EM pseudo-episodes alpha per row entry"},
      {"poem", "e_step_chunks", Kind::integer, "8", "the E-step's episode partition (results depend on it, not on threads)"},
  };
}

std::vector<LearnerField> isem_fields() {
  std::vector<LearnerField> f = poem_fields();
  f.insert(f.end(), {
      {"isem", "epsilon", Kind::number, "0.05", "resample slots this much worse than the best"},
      {"isem", "epsilon_mode", Kind::text, "absolute", "epsilon in value units (absolute) or as a fraction of |v*| (relative)"},
      {"isem", "t_max", Kind::integer, "10", "at most this many iterations T_max"},
      {"isem", "select", Kind::text, "eq1", "what a plain isem scores its slots by: eq1 | wis | wpdis | clipped | rollouts"},
      {"isem", "rollout_episodes", Kind::integer, "200", "on-policy episodes per slot score when selecting by rollouts"},
  });
  return f;
}

json poem_json(const PoemConfig& p) {
  json j = {{"tolerance", p.tolerance},
            {"max_iterations", p.max_iterations},
            {"e_step_chunks", p.e_step_chunks},
            {"weights", reward_weights_name(p.weights)},
            {"temper", p.temper},
            {"temper_schedule", temper_schedule_name(p.temper_schedule)},
            {"temper_iterations", p.temper_iterations},
            {"prior", p.prior}};
  if (p.weight_clip) j["weight_clip"] = *p.weight_clip;
  return j;
}

void read_isem_section(const engine::JsonObject& s, IsemLearnerSettings& isem) {
  s.only({"epsilon", "epsilon_mode", "t_max", "select", "rollout_episodes"});
  isem.epsilon = s.number_or("epsilon", isem.epsilon, 0.0, 1e9);
  if (s.has("epsilon_mode")) isem.epsilon_mode = parse_epsilon_mode(s.choice("epsilon_mode", {"absolute", "relative"}));
  isem.t_max = static_cast<int>(s.integer_or("t_max", isem.t_max, 1, 10'000));
  if (s.has("select")) isem.select = s.choice("select", {"eq1", "wis", "wpdis", "clipped", "rollouts"});
  isem.rollout_episodes = static_cast<int>(s.integer_or("rollout_episodes", isem.rollout_episodes, 1, 1'000'000));
}

json value_json(const OffPolicyValue& v) {
  return {{"value", v.value}, {"log_abs_value", v.log_abs_value}, {"sign", v.sign},
          {"ess", v.effective_sample_size}, {"contribution_ess", v.contribution_ess}, {"episodes", v.episodes}};
}

json iterations_json(const IsemResult& result) {
  json iterations = json::array();
  for (const auto& it : result.iterations) {
    json runs = json::array(), slot_values = json::array();
    for (const auto& v : it.slot_values) slot_values.push_back(v.value);
    for (const auto& r : it.runs)
      runs.push_back({{"slot", r.slot},
                      {"poem_iterations", r.poem.iterations},
                      {"poem_converged", r.poem.converged},
                      {"log_objective", r.poem.log_objective},
                      {"eval", value_json(r.value)}});
    iterations.push_back({{"iteration", it.iteration},
                          {"best_slot", it.best_slot},
                          {"best_value", it.best_value.value},
                          {"slot_values", std::move(slot_values)},
                          {"runs", std::move(runs)}});
  }
  return iterations;
}

// iSEM's slot score: eq. 1 on D_eval (an empty scorer: run_isem's default), another estimator
// on D_eval (of the executed controller when restricting), or simulated rollouts, slot i at
// iteration t from the stream derive_seed(seeds.rollouts, {i, t}) (independent of the pool size).
SlotScorer slot_scorer(const std::string& selection, const LearnerRun& run, std::size_t rollout_episodes) {
  if (selection == "eq1" || selection.empty()) return {};
  if (selection == "rollouts") {
    if (!run.rollout_return) throw std::invalid_argument("selection by rollouts needs a simulator");
    const RolloutReturn rollout = run.rollout_return;
    const std::uint64_t seed = run.seeds.rollouts;
    return [rollout, seed, rollout_episodes](const JointController& c, int slot, int iteration) {
      const std::uint64_t path[] = {static_cast<std::uint64_t>(slot), static_cast<std::uint64_t>(iteration)};
      return selection_score(rollout(c, engine::derive_seed(seed, path), rollout_episodes));
    };
  }
  const Estimator estimator = parse_estimator(selection);
  const LearningData* eval = run.eval;
  const bool project = run.restrict_to_initiation_sets;
  return [eval, estimator, project](const JointController& c, int, int) {
    return selection_score(estimate(*eval, project ? executed_controller(c, *eval) : c, estimator));
  };
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

LearnerResult run_slots(const IsemLearnerSettings& s, const std::string& selection, int slots, const LearnerRun& run) {
  IsemConfig config;
  config.slots = slots;
  config.epsilon = s.epsilon;
  config.epsilon_mode = s.epsilon_mode;
  config.max_iterations = s.t_max;
  config.seed = run.seeds.learning;
  config.restrict_to_initiation_sets = run.restrict_to_initiation_sets;
  config.poem = s.poem;
  config.score = slot_scorer(selection, run, static_cast<std::size_t>(s.rollout_episodes));
  config.share_run = run.share_run;
  const IsemResult result = run_isem(*run.train, *run.eval, run.nodes, config, *run.pool);

  LearnerResult out;
  out.controller = result.best;
  for (const auto& it : result.iterations) {
    for (const auto& r : it.runs) {
      out.poem_iterations += r.poem.iterations;
      ++out.poem_runs;
    }
    out.best_eval_per_iteration.push_back(it.best_value.value);
  }
  out.isem_iterations = static_cast<int>(result.iterations.size());
  out.isem_restarts = out.poem_runs - config.slots;
  out.eval_value = result.best_value.value;
  if (selection == "rollouts")
    out.simulated_episodes = static_cast<std::uint64_t>(out.poem_runs) * static_cast<std::uint64_t>(s.rollout_episodes);
  out.log = {{"M", config.slots},
             {"select", selection.empty() ? "eq1" : selection},
             {"iterations", iterations_json(result)},
             {"converged", result.converged},
             {"best", {{"slot", result.best_slot}, {"eval", value_json(result.best_value)}}}};
  return out;
}

// PoEM is iSEM with M = 1 (defaults.hpp) and reads both sections as iSEM does: one slot still
// follows iSEM's rule (with epsilon = 0 it is resampled until T_max), as in the paper's Algorithm 1.
IsemLearnerSettings parse_slot_sections(const SectionLookup& sections) {
  IsemLearnerSettings s;
  // The order decides which error is reported first: the sweep config reads isem first.
  if (const engine::JsonObject* isem = sections("isem")) read_isem_section(*isem, s);
  s.poem = parse_poem_section(sections("poem"));
  return s;
}

class PoemLearner final : public Learner {
 public:
  std::string name() const override { return "poem"; }
  std::string label() const override { return "PoEM"; }
  bool has_nodes() const override { return true; }
  std::vector<std::string> sections() const override { return {"poem", "isem"}; }
  std::vector<LearnerField> fields() const override { return isem_fields(); }
  std::shared_ptr<const LearnerSettings> parse(const SectionLookup& sections) const override {
    return std::make_shared<IsemLearnerSettings>(parse_slot_sections(sections));
  }
  LearnerResult learn(const LearnerSettings& settings, const LearnerRun& run) const override {
    return run_slots(dynamic_cast<const IsemLearnerSettings&>(settings), "eq1", poem_slots, run);
  }
};

class IsemLearner final : public Learner {
 public:
  std::string name() const override { return "isem"; }
  std::string label() const override { return "iSEM"; }
  bool has_nodes() const override { return true; }
  bool has_slots() const override { return true; }
  std::vector<std::string> selections() const override {
    std::vector<std::string> s;
    for (Estimator e : all_estimators()) s.emplace_back(estimator_name(e));
    s.emplace_back("rollouts");
    return s;
  }
  std::string label_with(const std::string& selection) const override {
    const std::string shown = selection == "eq1"        ? "eq. 1"
                              : selection == "clipped"  ? "clipped IS"
                              : selection == "rollouts" ? "rollouts, not batch"
                                                        : upper(selection);
    return "iSEM (select by " + shown + ")";
  }
  std::string default_selection(const LearnerSettings& settings) const override {
    return dynamic_cast<const IsemLearnerSettings&>(settings).select;
  }
  std::vector<std::string> sections() const override { return {"poem", "isem"}; }
  std::vector<LearnerField> fields() const override { return isem_fields(); }
  std::shared_ptr<const LearnerSettings> parse(const SectionLookup& sections) const override {
    return std::make_shared<IsemLearnerSettings>(parse_slot_sections(sections));
  }
  LearnerResult learn(const LearnerSettings& settings, const LearnerRun& run) const override {
    const auto& s = dynamic_cast<const IsemLearnerSettings&>(settings);
    return run_slots(s, run.selection.empty() ? s.select : run.selection, run.slots, run);
  }
};

}  // namespace

json PoemLearnerSettings::to_json() const { return {{"poem", poem_json(poem)}}; }

json IsemLearnerSettings::to_json() const {
  json j = PoemLearnerSettings::to_json();
  j["isem"] = {{"epsilon", epsilon},
               {"epsilon_mode", epsilon_mode_name(epsilon_mode)},
               {"t_max", t_max},
               {"select", select},
               {"rollout_episodes", rollout_episodes}};
  return j;
}

PoemConfig parse_poem_section(const engine::JsonObject* section) {
  PoemConfig poem;
  if (section == nullptr) return poem;
  const engine::JsonObject& p = *section;
  p.only({"tolerance", "max_iterations", "weights", "weight_clip", "temper", "temper_schedule", "temper_iterations",
          "prior", "e_step_chunks"});
  poem.tolerance = p.number_or("tolerance", poem.tolerance, 0.0, 1.0);
  if (!(poem.tolerance > 0.0)) p.fail("tolerance", "expected a positive number");
  poem.max_iterations = static_cast<int>(p.integer_or("max_iterations", poem.max_iterations, 1, 100'000));
  if (p.has("weights")) poem.weights = parse_reward_weights(p.choice("weights", {"paper", "clipped", "none"}));
  if (p.has("weight_clip")) {
    if (poem.weights != RewardWeights::clipped) p.fail("weight_clip", "expected only with \"weights\": \"clipped\"");
    poem.weight_clip = p.number("weight_clip", 0.0, 1e308);
    if (!(*poem.weight_clip > 0.0)) p.fail("weight_clip", "expected a positive number");
  }
  poem.temper = p.number_or("temper", poem.temper, 0.0, 1.0);
  if (!(poem.temper > 0.0)) p.fail("temper", "expected a number in (0, 1]");
  if (p.has("temper_schedule"))
    poem.temper_schedule = parse_temper_schedule(p.choice("temper_schedule", {"constant", "geometric"}));
  poem.temper_iterations =
      static_cast<int>(p.integer_or("temper_iterations", poem.temper_iterations, 0, poem.max_iterations - 1));
  if ((poem.temper_schedule == TemperSchedule::geometric) != (poem.temper_iterations > 0))
    p.fail("temper_iterations", "expected >= 1 with \"temper_schedule\": \"geometric\" and 0 (or absent) otherwise");
  poem.prior = p.number_or("prior", poem.prior, 0.0, 1e9);
  poem.e_step_chunks = static_cast<int>(p.integer_or("e_step_chunks", poem.e_step_chunks, 1, 1'000'000));
  try {
    validate(poem);
  } catch (const std::invalid_argument& e) {
    p.fail_here(e.what());
  }
  return poem;
}

std::unique_ptr<Learner> make_poem_learner() { return std::make_unique<PoemLearner>(); }
std::unique_ptr<Learner> make_isem_learner() { return std::make_unique<IsemLearner>(); }

}  // namespace learning

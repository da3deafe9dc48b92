// `awr`, advantage-weighted cloning (learning/awr.hpp), as a registered learner: the worked
// example of README's "Adding a learner". Batch, reactive (|Q| = 1), beyond the paper.
// Section "awr": beta (1), w_max (20), greedy (true).
#include <limits>
#include <stdexcept>

#include "learning/learners/awr_learner.hpp"

#include "learning/awr.hpp"
#include "learning/learner_registry.hpp"

namespace learning {

namespace {

struct AwrLearnerSettings final : LearnerSettings {
  AwrSettings awr;
  nlohmann::json to_json() const override {
    return {{"awr", awr_section_json(awr)}};
  }
};

class AwrLearner final : public Learner {
 public:
  std::string name() const override { return "awr"; }
  std::string label() const override { return "advantage-weighted cloning"; }
  bool beyond_paper() const override { return true; }
  std::vector<std::string> sections() const override { return {"awr"}; }
  std::vector<LearnerField> fields() const override {
    return {{"awr", "beta", LearnerField::Kind::number, "1", "temperature of exp(A / (beta s)), > 0"},
            {"awr", "w_max", LearnerField::Kind::number, "20", "cap of each decision's weight, > 0"},
            {"awr", "greedy", LearnerField::Kind::boolean, "true", "the macro-action of largest weight (else the weights normalized)"}};
  }
  std::shared_ptr<const LearnerSettings> parse(const SectionLookup& sections) const override {
    auto s = std::make_shared<AwrLearnerSettings>();
    s->awr = parse_awr_section(sections("awr"));
    return s;
  }
  LearnerResult learn(const LearnerSettings& settings, const LearnerRun& run) const override {
    LearnerResult out;
    out.controller = awr_controller(*run.train, dynamic_cast<const AwrLearnerSettings&>(settings).awr);
    return out;
  }
};

}  // namespace

AwrSettings parse_awr_section(const engine::JsonObject* a) {
  AwrSettings s;
  if (a == nullptr) return s;
  a->only({"beta", "w_max", "greedy"});
  s.beta = a->number_or("beta", s.beta, engine::Interval::positive());
  s.w_max = a->number_or("w_max", s.w_max, engine::Interval::positive(1e300));
  s.greedy = a->boolean_or("greedy", s.greedy);
  return s;
}

nlohmann::json awr_section_json(const AwrSettings& s) {
  return {{"beta", s.beta}, {"w_max", s.w_max}, {"greedy", s.greedy}};
}

std::unique_ptr<Learner> make_awr_learner() { return std::make_unique<AwrLearner>(); }

}  // namespace learning

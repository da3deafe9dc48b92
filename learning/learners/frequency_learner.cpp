// The `frequency` baseline as a registered learner (learning/frequency_baseline.hpp): no fields,
// reactive (|Q| = 1), batch.
#include "learning/frequency_baseline.hpp"
#include "learning/learner_registry.hpp"

namespace learning {

namespace {

struct NoSettings final : LearnerSettings {
  nlohmann::json to_json() const override { return nlohmann::json::object(); }
};

class FrequencyLearner final : public Learner {
 public:
  std::string name() const override { return "frequency"; }
  std::string label() const override { return "frequency baseline"; }
  std::vector<std::string> sections() const override { return {}; }
  std::vector<LearnerField> fields() const override { return {}; }
  std::shared_ptr<const LearnerSettings> parse(const SectionLookup&) const override {
    return std::make_shared<NoSettings>();
  }
  LearnerResult learn(const LearnerSettings&, const LearnerRun& run) const override {
    LearnerResult out;
    out.controller = frequency_controller(*run.train, run.train->valid);
    return out;
  }
};

}  // namespace

std::unique_ptr<Learner> make_frequency_learner() { return std::make_unique<FrequencyLearner>(); }

}  // namespace learning

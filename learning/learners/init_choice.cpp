#include "learning/learners/init_choice.hpp"

#include <exception>

#include "learning/controller_io.hpp"
#include "learning/frequency_baseline.hpp"

namespace learning {

InitChoice parse_init_choice(const engine::JsonObject& section) {
  InitChoice c;
  c.init = section.string_or("init", c.init, 1);
  if (c.init == "frequency" || c.init == "awr") return c;
  const std::filesystem::path file(c.init);
  const std::filesystem::path base = std::filesystem::path(section.source().file).parent_path();
  c.init_file = file.is_absolute() || base.empty() ? file : base / file;
  try {
    load_controller(c.init_file);
  } catch (const std::exception& e) {
    section.fail("init", std::string("expected \"frequency\", \"awr\" or a controller file: ") + e.what());
  }
  return c;
}

JointController init_controller(const InitChoice& choice, const AwrSettings& awr, const LearningData& train) {
  if (choice.init == "frequency") return frequency_controller(train, train.valid);
  if (choice.init == "awr") return awr_controller(train, awr);
  return load_controller(choice.init_file);
}

}  // namespace learning

#pragma once
// The start of the learners that improve a controller with the simulator (mcem, rowsearch;
// docs/learning.md): the field `init` of their section, "frequency" (the default), "awr" (with
// the "awr" section's fields) or a controller file, resolved against the config's folder and
// read when parsed, so a bad file fails before any work.
#include <filesystem>
#include <string>

#include "engine/json_input.hpp"
#include "learning/awr.hpp"
#include "learning/controller.hpp"
#include "learning/learning_data.hpp"

namespace learning {

struct InitChoice {
  std::string init = "frequency";   // "frequency", "awr", or the controller file as written
  std::filesystem::path init_file;  // the file resolved against the config's folder
};

// Reads `section`'s "init" (absent: the default). Throws engine::InputError naming the field.
InitChoice parse_init_choice(const engine::JsonObject& section);

// The start controller on the training data.
JointController init_controller(const InitChoice& choice, const AwrSettings& awr, const LearningData& train);

}  // namespace learning

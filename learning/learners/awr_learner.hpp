#pragma once
// The "awr" section (learning/awr.hpp's AwrSettings) as the awr learner reads it, shared with mcem,
// whose init "awr" takes the same fields.
#include <nlohmann/json.hpp>

#include "engine/json_input.hpp"
#include "learning/awr.hpp"

namespace learning {

// nullptr: the defaults. Throws engine::InputError naming the field.
AwrSettings parse_awr_section(const engine::JsonObject* section);
nlohmann::json awr_section_json(const AwrSettings& settings);

}  // namespace learning

#pragma once
// The registered learners (learning/learner.hpp), in registration order: that order sorts a
// sweep's records and lists the learners in help texts, tables and figures. To add a learner,
// write its files and add one line to learners() in learner_registry.cpp.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/json_input.hpp"
#include "learning/learner.hpp"

namespace learning {

const std::vector<const Learner*>& learners();
// nullptr when no learner has that name.
const Learner* find_learner(std::string_view name);
// "poem, isem, frequency, ..." for messages.
std::string learner_names();

// Parses `learner`'s fields from a JSON object whose members are its sections, e.g.
// {"awr": {"beta": 2}} (the form of `macdec learn --set awr.beta=2` and of the Python
// bindings); a section the learner does not read is an error. Throws engine::InputError
// naming `source`.
std::shared_ptr<const LearnerSettings> parse_learner_settings(const Learner& learner, const nlohmann::json& sections,
                                                              const engine::JsonSource& source);

// Parses each of `learners`, in order, from the top-level objects of a config that are their
// sections (a sweep config: "poem", "isem", "awr", ...); a section absent is all defaults. Keys of
// `top` that are no section are left to the caller. Throws engine::InputError naming the field.
std::vector<std::shared_ptr<const LearnerSettings>> parse_learners_from(const engine::JsonObject& top,
                                                                         const std::vector<const Learner*>& learners);

// The factories of the built-in learners (each in its own file under learning/learners/).
std::unique_ptr<Learner> make_poem_learner();
std::unique_ptr<Learner> make_isem_learner();
std::unique_ptr<Learner> make_frequency_learner();
std::unique_ptr<Learner> make_awr_learner();   // beyond the paper: advantage-weighted cloning
std::unique_ptr<Learner> make_mcem_learner();  // beyond the paper: Monte-Carlo EM with the simulator
std::unique_ptr<Learner> make_row_search_learner();  // beyond the paper: row changes scored by simulation

}  // namespace learning

#pragma once
// The "heavy" robot and the "wait" macro-action, written from the installed macdec headers
// alone, as README "Adding a robot type" and "Adding a macro-action" tell a user to. Like the
// rover (rover.hpp), one definition serves the consumer project (built against the installed
// package) and the repository's tests (tests/models/test_robot_registry.cpp).
//
// The heavy robot is a UGV in everything but its macro-actions: it reuses the UGV's parameter
// reader and body (models/robots/ugv.hpp), so its capacity and speed are the JSON's
// (carry_capacity 2, max_speed 0.5 in the tests). To the paper's carrier macro-actions it adds
// "wait" (the last index): stand still for `wait_seconds`, then end with EndReason::completed.
// Registered as model "heavy" and macro-action "wait".
#include <memory>
#include <string>

#include "engine/json_input.hpp"
#include "models/robot_type.hpp"

namespace heavy {

inline constexpr const char* kModel = "heavy";
inline constexpr const char* kWait = "wait";

// The registered factory: every key of a "ugv" entry, plus wait_seconds (an integer >= 1).
std::shared_ptr<const models::RobotType> make_heavy_type(const std::string& name, const engine::JsonObject& params,
                                                         const models::TypeBuildContext& context);

}  // namespace heavy

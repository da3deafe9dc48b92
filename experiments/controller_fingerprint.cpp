#include "experiments/controller_fingerprint.hpp"

#include <cstdio>

#include "experiments/sweep/on_policy_memo.hpp"

namespace experiments {

std::string controller_fingerprint(const learning::JointController& controller) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(controller_digest(controller)));
  return text;
}

}  // namespace experiments

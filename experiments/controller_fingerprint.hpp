#pragma once
// The fingerprint a dataset header records for the controller it was collected with
// (behaviour.controller, learning/DATASET_FORMAT.md): the sweep's controller digest
// (experiments/sweep/on_policy_memo.hpp: FNV-1a 64 of the shapes and every coefficient's bits)
// as 16 lowercase hex digits. Equal controllers, bit for bit, have equal fingerprints.
#include <string>

#include "learning/controller.hpp"

namespace experiments {

std::string controller_fingerprint(const learning::JointController& controller);

}  // namespace experiments

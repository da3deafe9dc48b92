#pragma once
// A controller's fingerprint: FNV-1a 64 (engine/hash.hpp) of its shapes and every coefficient's
// bits. The sweep's on-policy memo buckets controllers by the digest
// (experiments/sweep/on_policy_memo.hpp), and a dataset header records the fingerprint of the
// controller it was collected with (behaviour.controller, learning/DATASET_FORMAT.md) as 16
// lowercase hex digits. Equal controllers, bit for bit, have equal fingerprints.
#include <cstdint>
#include <string>

#include "learning/controller.hpp"

namespace experiments {

std::uint64_t controller_digest(const learning::JointController& controller);
std::string controller_fingerprint(const learning::JointController& controller);

}  // namespace experiments

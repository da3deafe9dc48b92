#pragma once
// Saving and loading joint controllers as JSON (format "macdec-controller", version 1):
//   {"format": "macdec-controller", "version": 1, "scenario_hash": "...",
//    "agents": [{"type": "...", "nodes": Q, "observations": O, "actions": M,
//                "mu": [Q], "lambda0": [Q][M], "delta": [Q][O][Q], "lambda": [Q][O][M]}]}
// indexed as in docs/learning.md: delta[q][o][q'], lambda[q'][o][m]. Doubles round-trip exactly.
// Loading checks every key, size and row, and rejects unknown keys.
#include <filesystem>
#include <stdexcept>
#include <string>

#include "engine/json_input.hpp"
#include "learning/controller.hpp"

namespace learning {

std::string controller_to_json(const JointController& controller);
// `source` names the text in error messages (a file name). A file that cannot be read or is not
// a valid controller is an engine::InputError naming the file and the key path.
JointController controller_from_json(const std::string& text, const std::string& source);

// Validates, writes a temporary "<path>.tmp.<pid>.<n>" (engine/io/atomic_file.hpp) and renames it
// to `path` when complete.
void save_controller(const JointController& controller, const std::filesystem::path& path);
JointController load_controller(const std::filesystem::path& path);

}  // namespace learning

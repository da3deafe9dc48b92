#pragma once
// Where the files a command line or a config names are found.
//
// A scenario on the command line (--scenario): the path as given when it exists; for a bare
// name (sar, sar-obstacles) or a path under configs/scenarios/ that does not exist here, the
// same file in $MACDEC_SCENARIO_DIR, then in the installed share folder
// (<prefix>/share/macdec/scenarios, found beside the running program and at the configured
// install prefix). When none exists, the error lists every place it looked.
//
// A path inside a config file (a sweep's `scenario`, a Dec-POMDP sweep's `problems[i].file`):
// absolute as written; else relative to the config file's folder, then to each folder above
// it, nearest first (so the committed configs' paths, written from the repository root, are
// found whatever the working folder); a scenario may also be a built-in scenario as above.
// Never relative to the working folder. The config's text is not changed: its stored copy
// says what it said.
#include <string>

namespace experiments {

std::string resolve_scenario_path(const std::string& arg);

// Throws engine::InputError "<config_file>: <field>: ... not found; looked in ...".
// `scenario`: also a built-in scenario name.
std::string resolve_config_path(const std::string& config_file, const std::string& field, const std::string& value,
                                bool scenario);

}  // namespace experiments

#pragma once
// Loads a scenario file (JSON with comments; every key, unit, default and range
// in docs/scenarios.md, the same as JSON Schema in
// assets/scenarios/scenario.schema.json) into a Scenario: parses the text,
// applies `--set path=value` overrides to the document, checks every key and
// value, and converts to the structs' units (degrees to radians, position and
// roll-pitch-yaw to a pose). The robot description is loaded to check the
// joint count, joint limits and link names against it.
//
// Relative paths (robot, meshes) resolve against the scenario file's folder
// first, then the project root (SEABED_SOURCE_ROOT).
//
// Every problem throws InputError(file, JSON pointer of the field, what was
// expected and what was found); a syntax error names "line L, column C", a bad
// override names the override ("--set control.treshold_N=5").

#include <filesystem>
#include <string>
#include <vector>

#include "app/scenario.h"

namespace seabed {

// Reads `file`, applies the overrides (each "path=value", path dotted as in
// control.contact_threshold_N or trajectory.waypoints.1.duration_s), validates
// and converts. Throws InputError.
Scenario load_scenario(const std::filesystem::path& file,
                       const std::vector<std::string>& overrides = {});

// The same from text; `file` names the source in messages and anchors relative paths.
Scenario parse_scenario(const std::string& text, const std::filesystem::path& file,
                        const std::vector<std::string>& overrides = {});

}  // namespace seabed

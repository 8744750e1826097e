#pragma once
// The Monte Carlo robustness study of docs/paper-reproduction.md: the random
// model-error samples of a sweep file, each run on pick and inch_foot_inch
// with both controllers, with the paper's friction compensation and with the
// settling options; the pass rates against claim 4's criteria and a limit
// cycle check. Writes the plot to `figure`; returns the section's Markdown.

#include <filesystem>
#include <string>

namespace seabed {

std::string robustness_study(const std::filesystem::path& sweep_file, const std::filesystem::path& figure);

}  // namespace seabed

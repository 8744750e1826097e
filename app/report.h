#pragma once
// report.html of a headless run: one self-contained page (uPlot and the plot
// script inlined, the data embedded as JSON; opens from the file system with no
// network) with the plots of the paper's Figs. 5-8 (joint errors with the
// planned times of the waypoints, Cartesian error with the stop points, control,
// elastic and external torques, estimated vs true contact force with the
// threshold and the contact-mode band) and the verdicts and metrics as tables.

#include <string>

#include "app/recorder.h"

namespace seabed {

// The plots take every k-th control period, k the smallest that keeps each
// series at or below this many points.
inline constexpr std::size_t kReportMaxPoints = 5000;

std::string report_html(const RunRecord& record);

// `json` made safe inside a <script> element: every '<' written as \u003c
// (it can occur only inside JSON strings), so no "</script>" can end it.
std::string json_for_script(const std::string& json);

}  // namespace seabed

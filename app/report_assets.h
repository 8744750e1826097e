#pragma once
// Browser files compiled into the binary by app/cmake/embed_files.cmake, so
// that `seabed run` and `seabed sweep` write HTML that opens from the file
// system with no network. uPlot comes from npm (web/package.json, installed
// into web/node_modules by scripts/bootstrap.sh); the report scripts are ours,
// in app/report_assets/.

#include <string_view>

namespace seabed::report_assets {

std::string_view uplot_js();       // uplot/dist/uPlot.iife.min.js (defines the global uPlot)
std::string_view uplot_css();      // uplot/dist/uPlot.min.css
std::string_view uplot_license();  // uplot/LICENSE (MIT), kept beside the inlined copy
std::string_view report_js();      // app/report_assets/report.js: the plots of report.html
std::string_view sweep_js();       // app/report_assets/sweep.js: the plots of sweep.html
std::string_view report_css();     // app/report_assets/report.css: both pages

}  // namespace seabed::report_assets

#include <sstream>

#include "app/recorder.h"
#include "app/report.h"
#include "app/sweep_internal.h"
#include "app/report_assets.h"

namespace seabed::sweep_detail {
using nlohmann::json;

std::string sweep_html(const CsvTable& table, const std::string& title) {
  // The parameters are the columns between "run" and the metrics.
  const std::size_t parameters = table.header.size() - 1 - std::size(kMetricColumns);
  json rows = json::array();
  for (const auto& [index, fields] : table.rows) rows.push_back(fields);
  const json data = {{"title", title},
                     {"columns", table.header},
                     {"parameters", parameters},
                     {"rows", rows}};
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>" << escape_markup("seabed sweep: " + title) << "</title>\n"
    << "<!-- uPlot, inlined below:\n" << report_assets::uplot_license() << "-->\n"
    << "<style>\n" << report_assets::uplot_css() << "\n</style>\n"
    << "<style>\n" << report_assets::report_css() << "\n</style>\n</head>\n<body>\n"
    << "<header><h1>" << escape_markup(title) << " <small>sweep of " << table.rows.size()
    << " runs</small></h1></header>\n"
    << "<section><h2>Metrics against " << escape_markup(parameters > 0 ? table.header[1] : "run")
    << "</h2><div id=\"sweep-plots\" class=\"plots\"></div></section>\n"
    << "<section><h2>Runs</h2><table><thead><tr>";
  for (const std::string& c : table.header) h << "<th>" << escape_markup(c) << "</th>";
  h << "</tr></thead><tbody>\n";
  const std::size_t first_metric = table.header.size() - std::size(kMetricColumns);
  const std::size_t verdict_column = first_metric + metric_column("verdict");
  const std::size_t iso_column = first_metric + metric_column("iso_verdict");
  for (const auto& [index, fields] : table.rows) {
    h << "<tr>";
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const bool verdict = i == verdict_column || (i == iso_column && (fields[i] == "pass" || fields[i] == "fail"));
      h << (verdict ? (fields[i] == "pass" ? "<td class=\"pass\">" : "<td class=\"fail\">") : "<td>")
        << escape_markup(fields[i]) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</tbody></table></section>\n"
    << "<script type=\"application/json\" id=\"seabed-sweep\">" << json_for_script(data.dump())
    << "</script>\n<script>\n" << report_assets::uplot_js() << "\n</script>\n<script>\n"
    << report_assets::sweep_js() << "\n</script>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace seabed::sweep_detail

// The Python module seabed._core (python/seabed/__init__.py re-exports it as
// `seabed`): a thin layer over what the CLI runs. A scenario goes through the
// same loader and its errors (InputError becomes seabed.InputError, with the
// file, field and problem); a Session is the C++ Session; metrics are
// metrics.json's document; the time series has timeseries.csv's columns
// (app/recorder.h: visit_timeseries_row); live parameters are the server's
// (web/params.h) applied as the server applies them; a sweep is
// `seabed sweep`. The GIL is released while a session steps, so Python
// threads run sessions in parallel.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/output_file.h"
#include "app/recorder.h"
#include "app/run_command.h"
#include "app/scenario_loader.h"
#include "app/session.h"
#include "app/sweep.h"
#include "description/input_error.h"
#include "description/user_file.h"
#include "web/params.h"

namespace py = pybind11;
namespace fs = std::filesystem;
using nlohmann::json;

namespace seabed::python {
namespace {

// --- JSON <-> Python ---------------------------------------------------------------

py::object to_python(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return py::none();
    case json::value_t::boolean: return py::bool_(j.get<bool>());
    case json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case json::value_t::number_float: return py::float_(j.get<double>());
    case json::value_t::string: return py::str(j.get<std::string>());
    case json::value_t::array: {
      py::list list;
      for (const json& v : j) list.append(to_python(v));
      return list;
    }
    case json::value_t::object: {
      py::dict dict;
      for (const auto& [key, v] : j.items()) dict[py::str(key)] = to_python(v);
      return dict;
    }
    default: return py::none();
  }
}

// Python's own json.dumps, so every value a scenario file could hold converts,
// and anything else (a set, an object) is Python's TypeError.
std::string json_text(const py::handle& value) {
  return py::module_::import("json").attr("dumps")(value, py::arg("allow_nan") = false).cast<std::string>();
}

// `set=` as the CLI's --set list: a dict {path: value} or a list of "path=value".
std::vector<std::string> overrides_of(const py::object& set) {
  std::vector<std::string> overrides;
  if (set.is_none()) return overrides;
  if (py::isinstance<py::dict>(set)) {
    for (const auto& [path, value] : set.cast<py::dict>())
      overrides.push_back(py::str(path).cast<std::string>() + "=" + json_text(value));
    return overrides;
  }
  if (py::isinstance<py::str>(set))
    throw py::type_error("set: expected a dict {path: value} or a list of \"path=value\" strings, got a str");
  for (const py::handle& item : set) {
    if (!py::isinstance<py::str>(item))
      throw py::type_error("set: expected a dict {path: value} or a list of \"path=value\" strings");
    overrides.push_back(item.cast<std::string>());
  }
  return overrides;
}

// --- scenarios -----------------------------------------------------------------

// A scenario and where it came from, so that live parameters reload it with
// one more override, as the server does.
struct LoadedScenario {
  Scenario scenario;
  std::string text;        // the source: the file's text, or the dict as JSON
  fs::path file;           // names it in messages and anchors relative paths
  std::vector<std::string> overrides;
};

LoadedScenario load(const py::object& source, const py::object& set) {
  LoadedScenario loaded;
  loaded.overrides = overrides_of(set);
  if (py::isinstance<py::dict>(source)) {
    loaded.text = json_text(source);
    loaded.file = fs::current_path() / "<dict>";  // relative paths from the working folder
    loaded.scenario = parse_scenario(loaded.text, loaded.file, loaded.overrides);
    return loaded;
  }
  loaded.file = py::module_::import("os").attr("fspath")(source).cast<std::string>();
  loaded.scenario = load_scenario(loaded.file, loaded.overrides);  // checks the file, names its errors
  loaded.text = read_user_text_file(loaded.file);
  return loaded;
}

// --- the session -------------------------------------------------------------------

// A joint vector or a 3-vector as a numpy array.
template <typename Vector>
py::array_t<double> array_of(const Vector& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) a.mutable_at(i) = v(i);
  return a;
}

// Columns of numbers (and two of text) filled period by period.
class ColumnSink : public TimeseriesSink {
 public:
  ColumnSink(const std::vector<std::string>& names, std::size_t rows) : names_(names) {
    for (const std::string& name : names) {
      const bool text = timeseries_column_is_text(name);
      text_.push_back(text);
      numbers_.emplace_back();
      texts_.emplace_back();
      if (text)
        texts_.back().reserve(rows);
      else
        numbers_.back().reserve(rows);
    }
  }
  void start_row() { column_ = 0; }
  void number(double value) override { numbers_[column_++].push_back(value); }
  void text(const std::string& value) override { texts_[column_++].push_back(value); }

  py::dict result() const {
    py::dict d;
    for (std::size_t c = 0; c < names_.size(); ++c) {
      if (text_[c]) {
        py::list values;
        for (const std::string& v : texts_[c]) values.append(py::str(v));
        d[py::str(names_[c])] = py::module_::import("numpy").attr("array")(values, py::arg("dtype") = "U");
      } else {
        py::array_t<double> a(static_cast<py::ssize_t>(numbers_[c].size()));
        std::copy(numbers_[c].begin(), numbers_[c].end(), a.mutable_data());
        d[py::str(names_[c])] = a;
      }
    }
    return d;
  }

 private:
  const std::vector<std::string>& names_;
  std::vector<bool> text_;
  std::vector<std::vector<double>> numbers_;
  std::vector<std::vector<std::string>> texts_;
  std::size_t column_ = 0;
};

std::string body_name(const World& world, BodyId id) {
  const std::vector<BodyInfo>& bodies = world.bodies();
  return id >= 0 && static_cast<std::size_t>(id) < bodies.size() ? bodies[static_cast<std::size_t>(id)].name : "";
}

class PySession {
 public:
  PySession(const py::object& source, const py::object& set) : loaded_(load(source, set)) {
    try {
      session_ = std::make_unique<Session>(loaded_.scenario);
    } catch (const InputError& error) {
      if (!error.file().empty()) throw;
      throw InputError(loaded_.file.string(), error.field(), error.problem());
    }
  }

  long step(long periods) {
    if (periods < 1) throw py::value_error("step: periods must be >= 1, got " + std::to_string(periods));
    // Session::step() says false on the period that ends the run, which ran;
    // so count the periods, not the trues.
    const long before = session_->periods_done();
    {
      py::gil_scoped_release release;
      while (session_->periods_done() - before < periods && !session_->over() && session_->step()) {
      }
    }
    return session_->periods_done() - before;
  }

  py::dict run() {
    {
      py::gil_scoped_release release;
      while (session_->step()) {
      }
    }
    return metrics();
  }

  py::dict metrics() {
    const Metrics& m = session_->finish();
    return to_python(metrics_file_document(m, session_->scenario())).cast<py::dict>();
  }

  py::dict state() const {
    const Sample& s = session_->last_sample();
    const GroundTruth& truth = session_->plant().truth();
    py::dict d;
    d["t_s"] = s.t_s;
    d["q_rad"] = array_of(s.q_rad);
    d["q_dot_rad_per_s"] = array_of(s.q_dot_rad_per_s);
    d["q_d_rad"] = array_of(s.q_d_rad);
    d["theta_j_rad"] = array_of(s.theta_j_rad);
    d["tau_m_Nm"] = array_of(s.tau_m_Nm);
    d["tau_c_Nm"] = array_of(s.tau_c_Nm);
    d["tau_el_hat_Nm"] = array_of(s.tau_el_hat_Nm);
    d["tau_el_true_Nm"] = array_of(s.tau_el_true_Nm);
    d["tau_ext_hat_Nm"] = array_of(s.tau_ext_hat_Nm);
    d["f_ext_hat_N"] = array_of(s.f_ext_hat_N);
    d["f_ext_valid"] = s.f_ext_valid;
    d["f_contact_true_N"] = array_of(s.f_contact_true_N);
    d["tool_m"] = array_of(s.tool_m);
    d["tool_d_m"] = array_of(s.tool_d_m);
    d["contact_mode"] = s.contact_mode;
    d["in_contact"] = s.in_contact;
    d["supervisor_mode"] = to_string(s.supervisor_mode);
    d["disarm_reason"] = to_string(s.disarm_reason);
    d["trajectory_finished"] = s.trajectory_finished;
    const World& world = session_->plant().world();
    py::list contacts;
    for (const ContactPoint& c : truth.contacts) {
      py::dict contact;
      contact["body_a"] = body_name(world, c.body_a);
      contact["body_b"] = body_name(world, c.body_b);
      contact["position_m"] = array_of(c.position_m);
      contact["normal"] = array_of(c.normal);
      contact["force_on_a_N"] = array_of(c.force_on_a_N);
      contact["normal_force_N"] = c.normal_force_N;
      contacts.append(contact);
    }
    d["contacts"] = contacts;
    // The phantoms: each one's newest force [N] (the safety record's).
    py::dict phantoms;
    for (const PhantomTrack& p : session_->safety_record().phantoms())
      phantoms[py::str(p.name)] = p.force_N.empty() ? 0.0 : p.force_N.back();
    d["phantoms"] = phantoms;
    return d;
  }

  py::dict timeseries() const {
    const std::vector<Sample>& samples = session_->samples();
    const SafetyRecorder* tracks = &session_->safety_record();
    const std::vector<std::string> names = timeseries_column_names(session_->plant().dof(), tracks);
    ColumnSink sink(names, samples.size());
    for (std::size_t k = 0; k < samples.size(); ++k) {
      sink.start_row();
      visit_timeseries_row(samples, k, tracks, &sink);
    }
    return sink.result();
  }

  // Live parameters, as `set` on the server: the scenario reloaded with the
  // new values (the loader checks them), then the supervisor's thresholds and
  // the controller's gains applied at the next period. A path that would
  // restart the scenario on the server is refused here: make a new Session.
  py::dict set(const py::dict& changes) {
    std::vector<std::string> next = loaded_.overrides;
    for (const auto& [key, value] : changes) {
      const std::string path = py::str(key).cast<std::string>();
      const web::ParamKind kind = web::param_kind(path);
      if (kind != web::ParamKind::kLive)
        throw py::value_error(path + ": not a live parameter" +
                              (kind == web::ParamKind::kServer
                                   ? std::string(" (a server's own setting)")
                                   : std::string(": it needs a new Session (Session(source, set={...}))")));
      web::set_override(&next, path, json::parse(json_text(value)));
    }
    const Scenario validated = parse_scenario(loaded_.text, loaded_.file, next);
    const std::string refused = session_->apply_live_params(validated.supervisor, validated.controller.gains);
    if (!refused.empty()) throw py::value_error(refused);
    loaded_.overrides = next;
    const json document = web::params_document(validated, web::ServerParams{});
    py::dict applied;
    for (const auto& [key, value] : changes) {
      const std::string path = py::str(key).cast<std::string>();
      applied[py::str(path)] = to_python(web::lookup_param(document, path));
    }
    return applied;
  }

  void push(const std::string& body, const std::vector<double>& force_N, const std::vector<double>& point_m) {
    if (force_N.size() != 3 || point_m.size() != 3)
      throw py::value_error("push: force_N and point_m are 3-vectors [x, y, z]");
    const BodyId id = session_->plant().world().find_body(body);
    if (id < 0) throw py::value_error("push: no body \"" + body + "\" in the world");
    if (!session_->set_user_push(id, Eigen::Vector3d(force_N[0], force_N[1], force_N[2]),
                                 Eigen::Vector3d(point_m[0], point_m[1], point_m[2])))
      throw py::value_error("push: body \"" + body + "\" cannot be pushed");
  }

  // At the tool centre point (in the last link), where F_ext is estimated.
  void push_tool(const std::vector<double>& force_N) {
    if (force_N.size() != 3) throw py::value_error("push_tool: force_N is a 3-vector [x, y, z]");
    const World& world = session_->plant().world();
    const Eigen::Vector3d point = world.description().tool_in_last_link.translation();
    session_->set_user_push(world.link_body(session_->plant().dof() - 1),
                            Eigen::Vector3d(force_N[0], force_N[1], force_N[2]), point);
  }

  void clear_push() { session_->clear_user_push(); }
  bool over() const { return session_->over(); }
  double time_s() const { return session_->time_s(); }
  long periods() const { return session_->periods_done(); }
  std::string name() const { return loaded_.scenario.name; }
  double duration_s() const { return loaded_.scenario.duration_s; }
  double control_period_s() const { return loaded_.scenario.control_period_s; }
  std::vector<std::string> overrides() const { return loaded_.overrides; }

 private:
  LoadedScenario loaded_;
  std::unique_ptr<Session> session_;
};

// --- sweeps ----------------------------------------------------------------------

py::object cell(const std::string& text) {
  if (text.empty()) return py::str(text);
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) {
      if (text.find_first_of(".eEn") == std::string::npos) return py::int_(std::stoll(text));
      return py::float_(v);
    }
  } catch (const std::exception&) {
  }
  return py::str(text);
}

py::tuple sweep(const py::object& file, int jobs, const std::string& shard, int shard_count, const py::object& out) {
  SweepOptions options;
  options.sweep = py::module_::import("os").attr("fspath")(file).cast<std::string>();
  options.jobs = jobs;
  options.shard = shard;
  options.shard_count = shard_count;
  options.out_dir = out.is_none() ? fs::path("out") / folder_name(options.sweep.stem().string())
                                  : fs::path(py::module_::import("os").attr("fspath")(out).cast<std::string>());
  int code = 0;
  {
    py::gil_scoped_release release;
    code = sweep_command(options);
  }
  const std::vector<std::vector<std::string>> table = read_sweep_result(options);
  const std::vector<std::string>& header = table.front();
  py::list rows;
  for (std::size_t r = 1; r < table.size(); ++r) {
    py::dict row;
    for (std::size_t c = 0; c < header.size(); ++c) row[py::str(header[c])] = cell(table[r][c]);
    rows.append(row);
  }
  return py::make_tuple(code, rows);
}

}  // namespace
}  // namespace seabed::python

PYBIND11_MODULE(_core, m) {
  using seabed::python::PySession;
  m.doc() = "seabed: the series-elastic arm testbed, from Python (docs/python.md).";

  static py::exception<seabed::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const seabed::InputError& e) {
      py::object error = py::handle(input_error.ptr())(e.what());
      error.attr("file") = e.file();
      error.attr("field") = e.field();
      error.attr("problem") = e.problem();
      PyErr_SetObject(input_error.ptr(), error.ptr());
    } catch (const seabed::OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  py::class_<PySession>(m, "Session", R"doc(One run of a scenario, stepped from Python.

Session(source, set=None)
  source: a scenario file (str or path) or a dict in the scenario format
          (docs/scenarios.md); relative paths in a dict are taken from the
          working folder.
  set:    overrides as `seabed run --set` takes them: a dict {path: value}
          or a list of "path=value" strings.
Raises seabed.InputError (a ValueError with .file, .field and .problem) for
a bad scenario or override, as the CLI names them.)doc")
      .def(py::init<const py::object&, const py::object&>(), py::arg("source"), py::arg("set") = py::none())
      .def("step", &PySession::step, py::arg("periods") = 1,
           "Steps `periods` control periods (1 ms each by default); returns how many ran (fewer once the run is "
           "over: its duration reached or diverged). Releases the GIL while stepping.")
      .def("run", &PySession::run, "Steps to the end and returns the metrics (metrics.json's document, a dict).")
      .def("metrics", &PySession::metrics,
           "The metrics of what ran so far, as metrics.json holds them (\"incomplete\": True before the end).")
      .def("state", &PySession::state,
           "The newest control period: t_s [s]; q_rad, q_dot_rad_per_s, q_d_rad, theta_j_rad [rad, rad/s]; "
           "tau_m_Nm, tau_c_Nm, tau_el_hat_Nm, tau_el_true_Nm, tau_ext_hat_Nm [Nm] (numpy arrays per joint); "
           "f_ext_hat_N, f_contact_true_N [N], tool_m, tool_d_m [m] (3-vectors, world frame); f_ext_valid, "
           "contact_mode, in_contact, trajectory_finished (bool); supervisor_mode, disarm_reason (str); contacts "
           "(list of dicts: body_a, body_b, position_m, normal, force_on_a_N, normal_force_N); phantoms "
           "({name: force_N}).")
      .def("timeseries", &PySession::timeseries,
           "Every recorded period as numpy arrays, one per timeseries.csv column (same names and units, e.g. "
           "t_s, q1_rad, tau_m2_Nm, f_ext_hat_x_N, phantom_hand_force_N); supervisor_mode and disarm_reason "
           "as str arrays, flags as 0.0/1.0.")
      .def("set", &PySession::set, py::arg("changes"),
           "Changes live parameters ({path: value}, the paths of the server's `set`, docs/protocol.md: "
           "control.contact_threshold_N, control.gains.k_q_Nm_per_rad, ...) from the next control period. The "
           "scenario is checked with them (InputError when a value is bad; nothing changes then). Returns the "
           "values as applied. Paths that restart a run on the server are refused: make a new Session.")
      .def("push", &PySession::push, py::arg("body"), py::arg("force_N"), py::arg("point_m") = std::vector<double>{0, 0, 0},
           "Pushes `body` (a link or an obstacle by name) with force_N [N, world frame] at point_m [m, in the "
           "body's frame], on top of the scenario's disturbances, until clear_push().")
      .def("push_tool", &PySession::push_tool, py::arg("force_N"),
           "Pushes the tool centre point (the point f_ext_hat_N estimates the force at) with force_N [N, world "
           "frame], until clear_push().")
      .def("clear_push", &PySession::clear_push, "Ends the push.")
      .def_property_readonly("over", &PySession::over, "True once the run's duration is reached or it diverged.")
      .def_property_readonly("time_s", &PySession::time_s, "Simulated time [s].")
      .def_property_readonly("periods", &PySession::periods, "Control periods stepped.")
      .def_property_readonly("name", &PySession::name, "The scenario's name.")
      .def_property_readonly("duration_s", &PySession::duration_s, "The scenario's duration [s].")
      .def_property_readonly("control_period_s", &PySession::control_period_s, "The control period [s].")
      .def_property_readonly("overrides", &PySession::overrides,
                             "The overrides it runs with, as \"path=value\" (set= and live changes).");

  m.def(
      "validate",
      [](const py::object& source, const py::object& set) {
        const seabed::python::LoadedScenario loaded = seabed::python::load(source, set);
        py::dict d;
        d["name"] = loaded.scenario.name;
        d["duration_s"] = loaded.scenario.duration_s;
        d["control_period_s"] = loaded.scenario.control_period_s;
        d["robot"] = loaded.scenario.robot.string();
        return d;
      },
      py::arg("source"), py::arg("set") = py::none(),
      "Loads and checks a scenario (a file or a dict) with overrides, as `seabed validate`, without running it; "
      "returns its name, duration_s, control_period_s and robot. Raises InputError.");

  m.def("sweep", &seabed::python::sweep, py::arg("file"), py::arg("jobs") = 1, py::arg("shard") = "",
        py::arg("shard_count") = 0, py::arg("out") = py::none(),
        "Runs a sweep file as `seabed sweep` does (docs/sweeps.md): jobs worker threads, shard \"K/M\" (or "
        "shard_count with a batch index in the environment), out the output folder (default out/<name>). "
        "Returns (exit_code, rows): the CSV's rows of this shard as dicts, numbers as int or float. "
        "Releases the GIL while it runs.");
}

#include "view_page.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string_view>
#include <utility>

#include "hitask/core/error.hpp"
#include "view_assets.hpp"

namespace hitask::app {

namespace {

// JSON text, written by hand: the page holds tens of thousands of numbers, and 5 significant
// digits (0.01 mm on a 1 m arm) keep it small where a JSON library would print 17.
void number(std::string& out, double v, const char* format = "%.5g") {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, format, v == 0.0 ? 0.0 : v);  // no "-0"
  out += buffer;
}

// A JSON string that is also safe inside <script>: "</" is written "<\/".
void string(std::string& out, std::string_view text) {
  out += '"';
  char previous = 0;
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
      out += buffer;
    } else if (c == '/' && previous == '<') {
      out += "\\/";
    } else {
      out += c;
    }
    previous = c;
  }
  out += '"';
}

template <typename Vector>
void array(std::string& out, const Vector& v, const char* format = "%.5g") {
  out += '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0)
      out += ',';
    number(out, v(i), format);
  }
  out += ']';
}

void key(std::string& out, std::string_view name) {
  if (out.back() != '{')
    out += ',';
  string(out, name);
  out += ':';
}

// Position and quaternion (x, y, z, w) of a pose: 7 numbers, appended without brackets.
// Writes [{"first": [...], "second": [...]}, ...], one object per item, for shapes given by two
// vectors (a plane's point and normal, a box's corners).
template <typename Items, typename Split>
void vector_pairs(std::string& out, const Items& items, const char* first, const char* second,
                  Split split) {
  out += '[';
  for (const auto& item : items) {
    const auto [a, b] = split(item);
    if (out.back() != '[')
      out += ',';
    out += "{\"";
    out += first;
    out += "\":";
    array(out, a);
    out += ",\"";
    out += second;
    out += "\":";
    array(out, b);
    out += '}';
  }
  out += ']';
}

void pose_numbers(std::string& out, const Pose& pose) {
  const Eigen::Quaterniond r(pose.rotation);
  const double values[7] = {
      pose.position.x(), pose.position.y(), pose.position.z(), r.x(), r.y(), r.z(), r.w()};
  for (int i = 0; i < 7; ++i) {
    if (i > 0)
      out += ',';
    number(out, values[i]);
  }
}

// One plot series reduced to `buckets` samples that keep each bucket's extremes, so that a
// spike of one cycle still shows. A series that never changes is one value.
void series(std::string& out, const std::vector<double>& v, int buckets) {
  const bool constant = std::all_of(v.begin(), v.end(), [&](double x) {
    return x == v.front() || (std::isnan(x) && std::isnan(v.front()));
  });
  if (constant) {
    key(out, "value");
    number(out, v.empty() ? std::nan("") : v.front());
    return;
  }
  const std::size_t n = v.size();
  const auto b = static_cast<std::size_t>(buckets);
  std::string hi = "[";
  key(out, "lo");
  out += '[';
  for (std::size_t k = 0; k < b; ++k) {
    const std::size_t first = k * n / b;
    const std::size_t last = std::max(first + 1, (k + 1) * n / b);
    double lo_v = INFINITY, hi_v = -INFINITY;
    for (std::size_t i = first; i < last; ++i) {
      if (std::isfinite(v[i])) {
        lo_v = std::min(lo_v, v[i]);
        hi_v = std::max(hi_v, v[i]);
      }
    }
    if (k > 0) {
      out += ',';
      hi += ',';
    }
    number(out, lo_v);
    number(hi, hi_v);
  }
  out += ']';
  key(out, "hi");
  out += hi + ']';
}

struct Series {
  std::string name;
  std::vector<double> values;
  bool bound = false;
  int color = 0;
};

struct Panel {
  std::string title;
  std::string unit;
  std::vector<Series> series;
};

std::vector<Panel> panels_of(const RunLog& log) {
  std::vector<Panel> panels;
  for (std::size_t l = 0; l < log.levels.size(); ++l) {
    const std::string level = std::to_string(l + 1);
    for (const LevelTaskInfo& task : log.levels[l].tasks) {
      Panel panel{level + ". " + task.name + " (" + task.type + ")", task_units(log, task), {}};
      for (int r = 0; r < task.rows; ++r) {
        const LevelInfo& info = log.levels[l];
        const int row = task.first_row + r;
        const std::string axis = row_legend(log, task, r);
        panel.series.push_back({axis, log.series(sigma_column(info, row)), false, r});
        panel.series.push_back(
            {axis + " min", log.series(sigma_column(info, row, "min")), true, r});
        panel.series.push_back(
            {axis + " max", log.series(sigma_column(info, row, "max")), true, r});
      }
      panels.push_back(std::move(panel));
    }
  }
  const auto joints = [&](const std::string& title, const std::string& unit,
                          const std::string& prefix, const Eigen::VectorXd* limit) {
    Panel panel{title, unit, {}};
    for (int j = 0; j < log.dof; ++j) {
      const std::string& name = log.joint_names[static_cast<std::size_t>(j)];
      panel.series.push_back({name, log.series(prefix + std::to_string(j + 1)), false, j});
    }
    const std::size_t cycles = log.rows.size();
    // Limits that are the same for every joint are drawn once, in the bounds' colour.
    const bool shared = limit == nullptr || (limit->array() == (*limit)(0)).all();
    for (int j = 0; j < (shared ? 1 : log.dof); ++j) {
      const double m = limit == nullptr ? 1.0 : (*limit)(j);
      if (!std::isfinite(m))
        continue;
      const std::string name = shared ? "limit" : log.joint_names[static_cast<std::size_t>(j)];
      panel.series.push_back(
          {name + " max", std::vector<double>(cycles, m), true, shared ? -1 : j});
      panel.series.push_back(
          {name + " min", std::vector<double>(cycles, -m), true, shared ? -1 : j});
    }
    panels.push_back(std::move(panel));
  };
  joints("joint positions, normalized to their limits", "-", "q_norm_", nullptr);
  joints("joint velocity commands qd_v", joint_units_label(log, &JointUnits::velocity), "qd_v_",
         &log.limits.velocity_max);
  joints("joint torques tau = K (q_v - q)", joint_units_label(log, &JointUnits::effort), "tau_",
         &log.limits.torque_max);
  return panels;
}

const char* kind_name(VisualShape::Kind kind) {
  switch (kind) {
    case VisualShape::Kind::box:
      return "box";
    case VisualShape::Kind::cylinder:
      return "cylinder";
    case VisualShape::Kind::sphere:
      return "sphere";
  }
  return "box";
}

std::string file_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

bool view_available() {
  return view_assets::available;
}

std::string view_data_json(const RunLog& log, const ViewOptions& options) {
  if (!log.model)
    throw InvalidArgument("view.html: the run log has no robot model");
  if (!(options.frame_rate > 0.0) || options.plot_buckets < 1)
    throw InvalidArgument("view.html: frame rate and plot buckets must be positive");
  const KdlRobot& robot = *log.model;
  const int bodies = static_cast<int>(robot.bodies().size());
  std::string out = "{";
  key(out, "title");
  string(out, file_name(log.stack_path));
  key(out, "robot");
  string(out, log.robot);
  key(out, "solver");
  string(out, log.solver);
  key(out, "period");
  number(out, log.period, "%.9g");

  // Links: 0 is the base link, link b + 1 is body b. Each names its parent, so that a tree of
  // links (not only a serial chain) fits the same format.
  key(out, "links");
  out += "[{\"name\":";
  string(out, robot.base_link());
  out += ",\"parent\":-1}";
  int tool = -1;  // the link whose frame is the tool pose of the RobotModel
  for (int b = 0; b < bodies; ++b) {
    const BodyInertial& body = robot.bodies()[static_cast<std::size_t>(b)];
    out += ",{\"name\":";
    string(out, body.name);
    out += ",\"parent\":" + std::to_string(body.parent + 1) + "}";
    if (robot.has_tool_frame() && (body.name == robot.tip_link() || body.name == "tool"))
      tool = b + 1;  // the tool offset's segment, if any, comes after its tip link
  }
  out += "]";
  key(out, "tools");
  out += tool >= 0 ? "[" + std::to_string(tool) + "]" : std::string("[]");
  key(out, "visuals");
  out += '[';
  for (const VisualShape& v : robot.visuals()) {
    if (out.back() != '[')
      out += ',';
    out += "{\"link\":" + std::to_string(v.body + 1) + ",\"kind\":\"" + kind_name(v.kind) +
           "\",\"size\":";
    array(out, v.size);
    out += ",\"pose\":[";
    pose_numbers(out, v.origin);
    out += "]}";
  }
  out += ']';

  // The environment and the task bands on the tool point (Table III's box).
  key(out, "planes");
  vector_pairs(out, log.environment.planes, "point", "normal", [](const ContactPlane& p) {
    return std::pair{p.point, p.normal};
  });
  key(out, "boxes");
  vector_pairs(out, log.environment.boxes, "min", "max", [](const ContactBox& b) {
    return std::pair{b.min, b.max};
  });
  key(out, "regions");
  out += '[';
  for (const LevelInfo& level : log.levels) {
    for (const LevelTaskInfo& task : level.tasks) {
      if (!task.position_only)
        continue;
      // Unbounded or unselected axes stay NaN (null): the page extends the box along them.
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::nan(""));
      Eigen::Vector3d hi = lo;
      bool band = false;
      for (int r = 0; r < task.rows; ++r) {
        const std::string& axis = task.axes[static_cast<std::size_t>(r)];
        if (axis.size() != 1 || axis[0] < 'x' || axis[0] > 'z')
          continue;
        const int a = axis[0] - 'x';
        lo(a) = level.sigma_min(task.first_row + r);
        hi(a) = level.sigma_max(task.first_row + r);
        band = band || lo(a) < hi(a);
      }
      out += out.back() == '[' ? "{\"name\":" : ",{\"name\":";
      string(out, task.name);
      out += band ? ",\"band\":true,\"min\":" : ",\"band\":false,\"min\":";
      array(out, lo);
      out += ",\"max\":";
      array(out, hi);
      out += '}';
    }
  }
  out += ']';

  // Animation frames: every link pose of q and of q_v, at about frame_rate.
  const std::size_t cycles = log.rows.size();
  const std::size_t step = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(1.0 / (options.frame_rate * log.period))));
  std::vector<std::size_t> picked;
  for (std::size_t k = 0; k < cycles; k += step)
    picked.push_back(k);
  if (cycles > 0 && picked.back() != cycles - 1)
    picked.push_back(cycles - 1);
  const int t_col = log.column("t");
  const int q_col = log.column("q_1");
  const int qv_col = log.column("q_v_1");
  key(out, "frames");
  out += "{\"t\":[";
  for (std::size_t i = 0; i < picked.size(); ++i) {
    if (i > 0)
      out += ',';
    number(out, log.rows[picked[i]][static_cast<std::size_t>(t_col)], "%.6g");
  }
  out += ']';
  Eigen::VectorXd q(log.dof);
  Pose pose;
  for (const auto& [name, column] : {std::pair{"q", q_col}, std::pair{"q_v", qv_col}}) {
    key(out, name);
    out += '[';
    for (std::size_t i = 0; i < picked.size(); ++i) {
      const std::vector<double>& row = log.rows[picked[i]];
      for (int j = 0; j < log.dof; ++j)
        q(j) = row[static_cast<std::size_t>(column + j)];
      out += i > 0 ? ",[" : "[";
      for (int b = 0; b < bodies; ++b) {
        if (b > 0)
          out += ',';
        robot.body_pose(q, b, pose);
        pose_numbers(out, pose);
      }
      out += ']';
    }
    out += ']';
  }
  key(out, "push");  // the scripted force on the tool, N, null while none acts
  out += '[';
  for (std::size_t i = 0; i < picked.size(); ++i) {
    if (i > 0)
      out += ',';
    const Eigen::Vector3d f =
        log.environment.push_force(0, log.rows[picked[i]][static_cast<std::size_t>(t_col)]);
    if (f.norm() > 1e-9)
      array(out, f);
    else
      out += "null";
  }
  out += "]}";

  // Plots: per bucket of cycles the time of its first cycle and each series' extremes.
  const int buckets = static_cast<int>(std::min<std::size_t>(
      static_cast<std::size_t>(options.plot_buckets), std::max<std::size_t>(cycles, 1)));
  key(out, "plots");
  out += "{\"t\":[";
  for (int k = 0; k < buckets; ++k) {
    if (k > 0)
      out += ',';
    const std::size_t first =
        static_cast<std::size_t>(k) * cycles / static_cast<std::size_t>(buckets);
    number(out, cycles > 0 ? log.rows[first][static_cast<std::size_t>(t_col)] : 0.0, "%.6g");
  }
  out += "]";
  key(out, "end");
  number(out, cycles > 0 ? log.rows.back()[static_cast<std::size_t>(t_col)] + log.period : 0.0,
         "%.6g");
  key(out, "panels");
  out += '[';
  for (const Panel& panel : panels_of(log)) {
    out += out.back() == '[' ? "{\"title\":" : ",{\"title\":";
    string(out, panel.title);
    out += ",\"unit\":";
    string(out, panel.unit);
    out += ",\"series\":[";
    for (const Series& s : panel.series) {
      out += out.back() == '[' ? "{\"name\":" : ",{\"name\":";
      string(out, s.name);
      out += s.bound ? ",\"bound\":true" : ",\"bound\":false";
      out += ",\"color\":" + std::to_string(s.color);
      series(out, s.values, buckets);
      out += '}';
    }
    out += "]}";
  }
  out += "]}}";
  return out;
}

std::string view_page(const RunLog& log, const ViewOptions& options) {
  if (!view_available()) {
    throw InvalidArgument(
        "view.html: this hitask was built without three.js (install libjs-three and "
        "reconfigure, or set HITASK_THREE_JS_DIR); use --no-view");
  }
  using view_assets::view;
  const std::string_view page = view(view_assets::page, view_assets::page_size);
  const std::pair<std::string_view, std::string> parts[] = {
      {"@STYLE@", std::string(view(view_assets::style, view_assets::style_size))},
      {"@DATA@", view_data_json(log, options)},
      {"@THREE@", std::string(view(view_assets::three, view_assets::three_size))},
      {"@ORBIT_CONTROLS@",
       std::string(view(view_assets::orbit_controls, view_assets::orbit_controls_size))},
      {"@SCRIPT@", std::string(view(view_assets::script, view_assets::script_size))},
  };
  // Each marker once, in order; the inserted text is not searched again, so a marker inside
  // three.js or the data cannot be replaced by accident.
  std::string out;
  std::size_t at = 0;
  for (const auto& [marker, text] : parts) {
    const std::size_t found = page.find(marker, at);
    if (found == std::string_view::npos)
      throw InvalidArgument("view.html template has no " + std::string(marker));
    out.append(page.substr(at, found - at));
    out += text;
    at = found + marker.size();
  }
  out.append(page.substr(at));
  return out;
}

void write_view_page(const RunLog& log, const std::string& path, const ViewOptions& options) {
  const std::string page = view_page(log, options);
  std::ofstream file(path, std::ios::binary);
  if (!file)
    throw InvalidArgument("cannot write the view page '" + path + "'");
  file << page;
  file.close();
  if (!file)
    throw InvalidArgument("writing the view page '" + path + "' failed");
}

}  // namespace hitask::app

#include "plots.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "hitask/core/error.hpp"

namespace hitask::app {

namespace {
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\')
      out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

void plot_panels(const std::string& csv_path, const std::string& png_path, const std::string& title,
                 const std::vector<PlotPanel>& panels, bool keep_script) {
  const std::string script_path = png_path + ".gp";
  {
    std::ofstream gp(script_path);
    if (!gp)
      throw InvalidArgument("cannot write the gnuplot script '" + script_path + "'");
    const int columns = 2;
    const int rows = static_cast<int>((panels.size() + 1) / 2);
    gp << "set terminal pngcairo noenhanced size 1400," << 300 * rows << " font \"Sans,9\"\n";
    gp << "set output " << quoted(png_path) << "\n";
    gp << "set datafile separator ','\n";
    gp << "set datafile missing ''\n";
    gp << "set key outside right top samplen 2\n";
    gp << "set grid\n";
    // Room above and below the data, so that a series at a bound or limit stays visible.
    gp << "set offsets 0, 0, graph 0.05, graph 0.05\n";
    gp << "set multiplot layout " << rows << "," << columns << " title " << quoted(title) << "\n";
    for (const PlotPanel& panel : panels) {
      gp << "set title " << quoted(panel.title) << "\n";
      gp << "set xlabel \"t [s]\"\n";
      gp << "set ylabel " << quoted(panel.ylabel) << "\n";
      const bool shares = std::any_of(panel.series.begin(), panel.series.end(),
                                      [](const PlotSeries& s) { return s.share_axis; });
      if (shares) {
        gp << "set y2range [0:1.05]\nset y2tics 0, 0.25\nset y2label \"share of the error\"\n";
      } else {
        gp << "unset y2tics\nunset y2label\n";
      }
      gp << "plot ";
      for (std::size_t i = 0; i < panel.series.size(); ++i) {
        const PlotSeries& s = panel.series[i];
        if (i)
          gp << ", \\\n     ";
        if (!s.label_column.empty()) {
          gp << quoted(csv_path) << " using \"t\":(strcol(" << quoted(s.label_column) << ") eq "
             << quoted(s.label) << " ? column(" << quoted(s.column) << ") : NaN)"
             << (s.share_axis ? " axes x1y2" : "") << " with points pt 7 ps 0.3 lt ";
        } else if (s.column.empty()) {
          gp << quoted(csv_path) << " using \"t\":(" << s.constant << ") with lines lt ";
        } else if (s.error_from_constant) {
          gp << quoted(csv_path) << " using \"t\":(" << s.constant << " - column("
             << quoted(s.column) << ")) with lines lt ";
        } else {
          gp << quoted(csv_path) << " using \"t\":" << quoted(s.column) << " with lines lt ";
        }
        gp << (s.color + 1)
           << (!s.label_column.empty() ? ""
               : s.bound               ? " dt 3 lw 1"
                                       : " dt 1 lw 1.5")
           << (s.title.empty() ? " notitle" : " title " + quoted(s.title));
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
  }
  const std::string command =
      "gnuplot " + quoted(script_path) + " 2>" + quoted(script_path + ".log");
  if (std::system(command.c_str()) != 0) {
    throw InvalidArgument("gnuplot failed on '" + script_path + "' (see " + script_path +
                          ".log); is gnuplot installed?");
  }
  if (!keep_script) {
    std::error_code ignored;  // a leftover script is harmless; the plot is written
    std::filesystem::remove(script_path, ignored);
    std::filesystem::remove(script_path + ".log", ignored);
  }
}

}  // namespace hitask::app

#include "io/figures.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/files.h"

namespace fassmc {

std::string FindGnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::istringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

std::string GnuplotQuote(const std::string& path) {
  std::string out = "'";
  for (char c : path) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

bool RenderFigures(const std::vector<FigureSpec>& figures, std::string* error) {
  const std::string gnuplot = FindGnuplot();
  if (gnuplot.empty()) {
    *error = "gnuplot is not installed (apt-get install gnuplot-nox); figures skipped";
    return false;
  }
  if (figures.empty()) return true;
  // One script for all figures and both formats; `reset` between figures.
  std::vector<std::pair<std::string, std::string>> renames;  // temporary -> final
  std::string script;
  for (const FigureSpec& f : figures) {
    const std::string size = " size " + std::to_string(f.width) + "," + std::to_string(f.height);
    const std::pair<std::string, std::string> terms[] = {
        {"png", "pngcairo" + size + " font 'Sans,10'"},
        {"svg", "svg" + size + " font 'Sans,10' background rgb 'white'"}};
    for (const auto& [ext, terminal] : terms) {
      const std::string out = f.base + "." + ext;
      const std::string tmp = TemporaryNameFor(out);
      renames.emplace_back(tmp, out);
      script += "reset\nset terminal " + terminal + "\nset output " + GnuplotQuote(tmp) + "\n" + f.body +
                "\nunset output\n";
    }
  }
  const std::string script_path = TemporaryNameFor(figures.front().base + ".gp");
  WriteFileAtomic(script_path, script);
  const std::string cmd = "'" + gnuplot + "' " + GnuplotQuote(script_path) + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string said;
  if (pipe) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, pipe)) said += buf;
  }
  const int status = pipe ? ::pclose(pipe) : -1;
  std::remove(script_path.c_str());
  bool ok = status == 0;
  for (const auto& [tmp, out] : renames) ok = ok && std::filesystem::exists(tmp);
  if (!ok) {
    for (const auto& [tmp, out] : renames) std::remove(tmp.c_str());
    *error = "gnuplot failed" + (said.empty() ? std::string() : ": " + said.substr(0, said.find('\n')));
    return false;
  }
  for (const auto& [tmp, out] : renames) std::filesystem::rename(tmp, out);
  return true;
}

namespace {

std::string Number(const char* format, double v) {
  char b[48];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

// The settings every runs' figure starts with: grid, key, title and axes.
std::string Axes(const std::string& title, const std::string& xlabel, const std::string& ylabel) {
  return "set title '" + title + "' noenhanced\nset xlabel '" + xlabel + "' noenhanced\nset ylabel '" + ylabel +
         "' noenhanced\n";
}

// `plot` of one line per run: `series` is the gnuplot `using` expression into
// the figure data, `label` what the legend adds to the run's name.
std::string PlotRuns(const std::vector<FigureRun>& runs, const std::string& series, const std::string& label = "") {
  std::string plot = "plot ";
  for (size_t i = 0; i < runs.size(); ++i) {
    plot += std::string(i ? ", " : "") + GnuplotQuote(runs[i].data) + " using " + series +
            " with lines lw 1.5 lc rgb '" + kColours[i % 6] + "' title '" + runs[i].name + label + "'";
  }
  return plot;
}

// The desired path, dashed, from the first run's data (`series`: its columns).
std::string Desired(const std::vector<FigureRun>& runs, const std::string& series) {
  return ", " + GnuplotQuote(runs.front().data) + " using " + series +
         " with lines dt 2 lw 1.5 lc rgb '#000000' title 'desired'";
}

const char* kHead = "set grid\nset key outside right top noenhanced\n";

// A figure of one series per run against time, or of one path (`square`).
FigureSpec SeriesFigure(const std::vector<FigureRun>& runs, const std::string& dir, const std::string& base,
                        const std::string& title, const std::string& xlabel, const std::string& ylabel,
                        const std::string& series, const std::string& extra = "") {
  return {kHead + Axes(title, xlabel, ylabel) + PlotRuns(runs, series) + extra + "\n", dir + "/" + base, 900, 600};
}

// An error against time (column `column` of the figure data) in two panels:
// the whole run, and from scale.after on, scaled to that part (the first
// transient no longer sets the axis).
FigureSpec ErrorFigure(const std::vector<FigureRun>& runs, const FigureScale& scale, const std::string& dir,
                       const std::string& base, const std::string& title, const std::string& ylabel, int column) {
  const std::string c = std::to_string(column), after = Number("%g", scale.after);
  std::string body = std::string(kHead) + "set multiplot layout 2,1\n" + Axes(title, "t [s]", ylabel) +
                     PlotRuns(runs, "1:" + c) + "\n";
  body += Axes(title + ", after the transient (t >= " + after + " s)", "t [s]", ylabel) + "set xrange [" + after +
          ":*]\n" + PlotRuns(runs, "1:($1 >= " + after + " ? $" + c + " : 1/0)") + "\nunset multiplot\n";
  return {body, dir + "/" + base, 900, 800};
}

// The path from above: each run's x_d + k (x - x_d) from scale.after on, over
// the desired path; with k = 1, the runs' paths as they are.
FigureSpec PathFigure(const std::vector<FigureRun>& runs, const FigureScale& scale, int space_dim,
                      const std::string& dir) {
  std::string title = space_dim == 3 ? "Platform path seen from above (x, y)" : "Platform path";
  std::string series = "2:3", label;
  const double k = scale.magnification;
  if (k > 1) {
    const std::string ks = Number("%.0f", k), after = Number("%g", scale.after);
    title += ": the tracking error magnified " + ks + " times, x_d + " + ks + " (x - x_d), from t = " + after + " s on";
    series = "($1 >= " + after + " ? $4 + " + ks + "*($2 - $4) : 1/0):($5 + " + ks + "*($3 - $5))";
    label = " (error x " + ks + ")";
  }
  const std::string body = std::string(kHead) + "set size ratio -1\n" + Axes(title, "x [m]", "y [m]") +
                           PlotRuns(runs, series, label) + Desired(runs, "4:5") + "\n";
  return {body, dir + "/xy", 800, 700};
}

}  // namespace

double Magnification(double max_error, double path_size) {
  if (!(max_error > 0) || !(path_size > 0)) return 1.0;
  const double target = 0.1 * path_size / max_error;
  if (target < 1) return 1.0;
  const double decade = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * decade <= target) return m * decade;
  }
  return decade;
}

FigureScale ScaleFigures(const std::vector<FigureRun>& runs, double after) {
  FigureScale scale;
  scale.after = after;
  double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
  for (size_t r = 0; r < runs.size(); ++r) {
    std::ifstream in(runs[r].data);
    std::string line;
    while (std::getline(in, line)) {
      double v[7];
      std::istringstream row(line);
      int n = 0;
      while (n < 7 && row >> v[n]) ++n;
      if (n < 7) continue;
      for (int j = 0; j < 2 && r == 0; ++j) {  // the desired path, the same for every run
        lo[j] = std::min(lo[j], v[3 + j]);
        hi[j] = std::max(hi[j], v[3 + j]);
      }
      if (v[0] >= after) scale.max_error = std::max(scale.max_error, 1e-3 * std::hypot(v[5], v[6]));
    }
  }
  if (hi[0] >= lo[0]) scale.path_size = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  scale.magnification = Magnification(scale.max_error, scale.path_size);
  return scale;
}

std::vector<FigureSpec> RunFigures(const std::vector<FigureRun>& runs, const FigureScale& scale, int num_joints,
                                   int space_dim, const std::string& dir) {
  std::vector<FigureSpec> figs{PathFigure(runs, scale, space_dim, dir)};
  for (int j = 0; j < num_joints; ++j) {
    const std::string n = std::to_string(j + 1);
    figs.push_back(ErrorFigure(runs, scale, dir, "joint" + n + "_error", "Tracking error of active joint " + n,
                               "theta - theta_d [mrad]", 9 + j));
  }
  figs.push_back(ErrorFigure(runs, scale, dir, "x_error", "Tracking error in X", "x - x_d [mm]", 6));
  figs.push_back(ErrorFigure(runs, scale, dir, "y_error", "Tracking error in Y", "y - y_d [mm]", 7));
  figs.push_back(SeriesFigure(runs, dir, "torque1", "Torque of active joint 1 (chattering)", "t [s]", "tau1 [N m]", "1:8"));
  if (space_dim == 3) {
    // The other projections of the path in space (not to scale: a lift is
    // small beside a move across), and the error in height.
    const int z = 9 + num_joints;
    const std::string zc = std::to_string(z), zd = std::to_string(z + 1);
    figs.push_back(SeriesFigure(runs, dir, "xz", "Platform path seen from the side (x, z)", "x [m]", "z [m]",
                                "2:" + zc, Desired(runs, "4:" + zd)));
    figs.push_back(SeriesFigure(runs, dir, "yz", "Platform path seen from the front (y, z)", "y [m]", "z [m]",
                                "3:" + zc, Desired(runs, "5:" + zd)));
    figs.push_back(ErrorFigure(runs, scale, dir, "z_error", "Tracking error in Z", "z - z_d [mm]", z + 2));
  }
  return figs;
}

FigureSpec TorqueFigure(const std::vector<TorquePanel>& panels, int joints, const std::string& base) {
  std::string body = "set datafile separator ','\nset grid\nset key top right noenhanced\nset xlabel 't [s]'\n"
                     "set multiplot layout " + std::to_string(joints) + "," + std::to_string(panels.size()) + "\n";
  for (int i = 0; i < joints; ++i) {
    for (const TorquePanel& p : panels) {
      const std::string f = GnuplotQuote(p.csv), m = std::to_string(2 + 2 * i), q = std::to_string(3 + 2 * i);
      body += "set title '" + p.title + ", joint " + std::to_string(i + 1) + "' noenhanced\nset ylabel 'tau [N m]'\n"
              "plot " + f + " skip 1 using 1:" + m + " with lines lw 2 lc rgb '#1f77b4' title 'measured', " + f +
              " skip 1 using 1:" + q + " with lines dt 2 lw 1.5 lc rgb '#d62728' title 'model', " + f +
              " skip 1 using 1:(10*($" + m + "-$" + q + ")) with lines lw 1 lc rgb '#2ca02c' title '10 x (measured - model)'\n";
    }
  }
  body += "unset multiplot\n";
  return {body, base, 700 * static_cast<int>(panels.size()), 300 * joints};
}

}  // namespace fassmc

// Figures drawn by gnuplot, which the program drives itself: a script is
// written to a temporary file, gnuplot renders PNG (pngcairo) and SVG to
// temporary names, and both are renamed into place. The figures of runs and
// of identification are made here, from the files the runs write
// (docs/comparison.md, docs/identification.md).
#pragma once

#include <string>
#include <vector>

namespace fassmc {

// The gnuplot executable on PATH, or "" when there is none.
std::string FindGnuplot();

struct FigureSpec {
  std::string body;   // gnuplot commands after `set terminal` and `set output`
  std::string base;   // output path without extension
  int width = 900, height = 600;
};

// Renders every figure to BASE.png and BASE.svg with one gnuplot process.
// Returns false with *error set when gnuplot is missing or fails; never
// leaves a partial file (outputs are renamed into place at the end).
bool RenderFigures(const std::vector<FigureSpec>& figures, std::string* error);

// A path quoted for a gnuplot script.
std::string GnuplotQuote(const std::string& path);

// The colours of the lines of a figure over several runs, in turn.
inline const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};

// ------------------------------------------------------------ runs' figures

// One run's figure data (RunFileOptions::figure_data: t, x, y, x_d, y_d,
// x - x_d [mm], y - y_d [mm], tau1, e_i [mrad], and for a spatial robot z,
// z_d, z - z_d [mm]) and what the figures call it.
struct FigureRun {
  std::string name;
  std::string data;
};

// What the figures of a set of runs are scaled by.
struct FigureScale {
  double after = 1.0;           // the transient's end [s] (TrackingMetrics::after_time)
  double path_size = 0.0;       // the desired path's extent in x and y [m]
  double max_error = 0.0;       // the largest position error (x, y) of any run from `after` on [m]
  double magnification = 1.0;   // k of the path figure: Magnification(max_error, path_size)
};

// k >= 1 for the path figure, x_d + k (x - x_d): the largest round number (1,
// 2 or 5 times a power of ten) with k max_error at most a tenth of
// path_size, so that the error is seen beside the path; 1 when the error
// already is (or is zero).
double Magnification(double max_error, double path_size);

// The scale of the runs' figures from their figure data, from `after` on.
FigureScale ScaleFigures(const std::vector<FigureRun>& runs, double after);

// The figures of a set of runs on one path into `dir` (the paper's Figures
// 3-7): xy, the path with each run's error magnified k times about the
// desired one (from `after` on, k in the title and the legend); each joint's
// error, the x and y (and z) errors, each with a second panel from `after`
// on scaled to that part; the torque of joint 1; for a spatial robot the
// path seen from the side (xz) and the front (yz).
std::vector<FigureSpec> RunFigures(const std::vector<FigureRun>& runs, const FigureScale& scale, int num_joints,
                                   int space_dim, const std::string& dir);

// ------------------------------------------------- identification's figure

// One log's compared torques: a title and its CSV (t, then measured and
// model torque per joint, as identify writes BASE.fit.csv).
struct TorquePanel {
  std::string title;
  std::string csv;
};

// One panel per joint and log: measured against model torque, and 10 times
// their difference; to BASE.{png,svg}.
FigureSpec TorqueFigure(const std::vector<TorquePanel>& panels, int joints, const std::string& base);

}  // namespace fassmc

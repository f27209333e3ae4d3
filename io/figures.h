// Figures drawn by gnuplot, which the program drives itself: a script is
// written to a temporary file, gnuplot renders PNG (pngcairo) and SVG to
// temporary names, and both are renamed into place.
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

}  // namespace fassmc

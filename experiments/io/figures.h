// Figures drawn by gnuplot, which the program drives itself: a script is
// written to a temporary file, gnuplot renders PNG (pngcairo) and SVG to
// temporary names, and both are renamed into place.
#pragma once

#include <string>

namespace fassmc {

// The gnuplot executable on PATH, or "" when there is none.
std::string FindGnuplot();

// Renders `body` (gnuplot commands after `set terminal` and `set output`)
// to BASE.png and BASE.svg. Returns false with *error set when gnuplot is
// missing or fails; never leaves a partial file.
bool RenderFigure(const std::string& body, const std::string& base, int width, int height,
                  std::string* error);

// A path quoted for a gnuplot script.
std::string GnuplotQuote(const std::string& path);

}  // namespace fassmc

#include "io/figures.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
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

bool RenderFigure(const std::string& body, const std::string& base, int width, int height,
                  std::string* error) {
  const std::string gnuplot = FindGnuplot();
  if (gnuplot.empty()) {
    *error = "gnuplot is not installed (apt-get install gnuplot-nox); figures skipped";
    return false;
  }
  struct Target { std::string ext, terminal; };
  const Target targets[] = {
      {"png", "pngcairo size " + std::to_string(width) + "," + std::to_string(height) + " font 'Sans,10'"},
      {"svg", "svg size " + std::to_string(width) + "," + std::to_string(height) + " font 'Sans,10' background rgb 'white'"}};
  for (const Target& t : targets) {
    const std::string out = base + "." + t.ext;
    const std::string tmp_out = TemporaryNameFor(out);
    const std::string script = TemporaryNameFor(base + "." + t.ext + ".gp");
    WriteFileAtomic(script, "set terminal " + t.terminal + "\nset output " + GnuplotQuote(tmp_out) +
                                "\n" + body + "\nunset output\n");
    const std::string cmd = "'" + gnuplot + "' " + GnuplotQuote(script) + " 2>&1";
    FILE* pipe = ::popen(cmd.c_str(), "r");
    std::string said;
    if (pipe) {
      char buf[512];
      while (std::fgets(buf, sizeof buf, pipe)) said += buf;
    }
    const int status = pipe ? ::pclose(pipe) : -1;
    std::remove(script.c_str());
    if (status != 0 || !std::filesystem::exists(tmp_out)) {
      std::remove(tmp_out.c_str());
      *error = "gnuplot failed on " + out + (said.empty() ? "" : ": " + said.substr(0, said.find('\n')));
      return false;
    }
    std::filesystem::rename(tmp_out, out);
  }
  return true;
}

}  // namespace fassmc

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

}  // namespace fassmc

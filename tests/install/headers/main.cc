// Every installed header (all_headers.h, written by CMakeLists.txt), and a
// function of each library called or referenced so that the linker must
// resolve it and what it uses: the core and NLopt (the search's algorithms),
// the tuning library, and the identification library with Ceres.
#include <cstdio>
#include <cstring>

#include "all_headers.h"

int main() {
  if (std::strcmp(fassmc::kVersion, FASSMC_PACKAGE_VERSION) != 0) {
    std::printf("the headers are of fassmc %s, the package of %s\n", fassmc::kVersion, FASSMC_PACKAGE_VERSION);
    return 1;
  }
  const auto& algorithms = fassmc::tuning::SearchAlgorithms();
  const auto groups = fassmc::tuning::DefaultTunableGroups("fassmc");
  auto* volatile identify = &fassmc::identification::Identify;
  const bool ok = !algorithms.empty() && !groups.empty() && identify != nullptr;
  std::printf("fassmc %s: %zu search algorithms, %zu default tunable groups of fassmc\n", fassmc::kVersion,
              algorithms.size(), groups.size());
  return ok ? 0 : 1;
}

// The dependency rule: the core (src/) includes nothing of tuning/,
// identification/ or experiments/; tuning/ and identification/ use the core
// only, never each other or experiments/.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace {

// Every line of every file below `dir` (or of its headers only) misses `forbidden`;
// returns the number of files read.
int ExpectNoLineMatches(const std::string& dir, const std::regex& forbidden, bool headers_only = false) {
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(FASSMC_SOURCE_DIR) + dir)) {
    if (!entry.is_regular_file() || (headers_only && entry.path().extension() != ".h")) continue;
    std::ifstream in(entry.path());
    std::string line;
    int n = 0;
    ++files;
    while (std::getline(in, line)) {
      ++n;
      EXPECT_FALSE(std::regex_search(line, forbidden)) << entry.path() << ":" << n << ": " << line;
    }
  }
  return files;
}

TEST(LayeringTest, CoreIncludesNothingAboveIt) {
  EXPECT_GT(ExpectNoLineMatches("/src", std::regex(R"(#include\s+["<](tuning|identification|experiments)/)")), 10);
}

TEST(LayeringTest, LibrariesUseTheCoreOnly) {
  EXPECT_GT(ExpectNoLineMatches("/tuning", std::regex(R"(#include\s+["<](identification|experiments)/)")), 3);
  EXPECT_GT(ExpectNoLineMatches("/identification", std::regex(R"(#include\s+["<](tuning|experiments)/)")), 3);
}

TEST(LayeringTest, CoreHeadersNameNoThirdPartySolverTypes) {
  ExpectNoLineMatches("/src", std::regex(R"(N_Vector|nlopt::|ceres::|nlohmann|SUNContext)"), /*headers_only=*/true);
}

}  // namespace

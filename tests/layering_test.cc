// The dependency rule: the core (src/) includes nothing of tuning/,
// identification/ or experiments/.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

TEST(LayeringTest, CoreIncludesNothingAboveIt) {
  const std::regex upward(R"(#include\s+["<](tuning|identification|experiments)/)");
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(FASSMC_SOURCE_DIR "/src")) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path());
    std::string line;
    int n = 0;
    ++files;
    while (std::getline(in, line)) {
      ++n;
      EXPECT_FALSE(std::regex_search(line, upward)) << entry.path() << ":" << n << ": " << line;
    }
  }
  EXPECT_GT(files, 10);
}

TEST(LayeringTest, CoreHeadersNameNoThirdPartySolverTypes) {
  const std::regex foreign(R"(N_Vector|nlopt::|ceres::|nlohmann|SUNContext)");
  for (const auto& entry : std::filesystem::recursive_directory_iterator(FASSMC_SOURCE_DIR "/src")) {
    if (!entry.is_regular_file() || entry.path().extension() != ".h") continue;
    std::ifstream in(entry.path());
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      EXPECT_FALSE(std::regex_search(line, foreign)) << entry.path() << ":" << n << ": " << line;
    }
  }
}

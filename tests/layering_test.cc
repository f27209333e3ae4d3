// The dependency rule (docs/layout.md): the core (src/) includes nothing
// above it; tuning/ and identification/ use the core only, never each other;
// the file formats (io/) include nothing of the application (app/); in the
// application, jobs/ includes nothing of workflows/, commands/ or cli/,
// workflows/ nothing of commands/ or cli/, and no command includes another
// (only the declarations of commands/commands.h); experiments/ holds data and
// scripts, no C++. Core headers name no third-party solver or JSON type and
// include no solver or JSON header. Negative controls show each pattern
// catches the lines it is meant to.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;

// What core headers may not name in code: SUNDIALS' vectors and context,
// NLopt, Ceres, nlohmann and its `json` type (a whole lower-case word;
// "JSON" in prose is fine, and comments are not code).
const std::regex kThirdPartyTypes(R"(N_Vector|SUNContext|nlopt::|ceres::|nlohmann|\bjson\b)");
// ... nor include: NLopt, Ceres, CVODE(S), SUNDIALS' other headers, nlohmann.
const std::regex kThirdPartyIncludes(
    R"(#\s*include\s*[<"](nlopt\.h|ceres/|cvodes?/|sundials/|nvector/|sunmatrix/|sunlinsol/|nlohmann/))");

// The code of a line: without // comments and /* */ comments; *in_block
// carries an open block comment from line to line. (A "//" inside a string
// literal cuts the line short: it can only hide a hit, never make one.)
std::string CodeOf(const std::string& line, bool* in_block) {
  std::string code;
  for (size_t i = 0; i < line.size();) {
    if (*in_block) {
      const size_t end = line.find("*/", i);
      if (end == std::string::npos) return code;
      *in_block = false;
      i = end + 2;
    } else if (line.compare(i, 2, "//") == 0) {
      return code;
    } else if (line.compare(i, 2, "/*") == 0) {
      *in_block = true;
      i += 2;
    } else {
      code += line[i++];
    }
  }
  return code;
}

// Whether the code of `line` (comments removed) matches `pattern`.
bool CodeMatches(const std::string& line, const std::regex& pattern) {
  bool in_block = false;
  return std::regex_search(CodeOf(line, &in_block), pattern);
}

// "path:line: text" of every line below `dir` (or of its headers only) whose
// code matches `forbidden`; *files receives the number of files read.
std::vector<std::string> OffendingLines(const fs::path& dir, const std::regex& forbidden, bool headers_only,
                                        int* files) {
  std::vector<std::string> hits;
  *files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file() || (headers_only && entry.path().extension() != ".h")) continue;
    std::ifstream in(entry.path());
    std::string line;
    bool in_block = false;
    ++*files;
    for (int n = 1; std::getline(in, line); ++n) {
      if (std::regex_search(CodeOf(line, &in_block), forbidden)) {
        hits.push_back(entry.path().string() + ":" + std::to_string(n) + ": " + line);
      }
    }
  }
  return hits;
}

// No line of the source folder `dir` matches; returns the number of files read.
int ExpectNoLineMatches(const std::string& dir, const std::regex& forbidden, bool headers_only = false) {
  int files = 0;
  for (const std::string& hit : OffendingLines(std::string(FASSMC_SOURCE_DIR) + dir, forbidden, headers_only, &files)) {
    ADD_FAILURE() << hit;
  }
  return files;
}

// What each layer may not include, by the include's path.
const std::regex kAboveCore(R"(#include\s+["<](tuning|identification|io|app|experiments)/)");
const std::regex kAboveTuning(R"(#include\s+["<](identification|io|app)/)");
const std::regex kAboveIdentification(R"(#include\s+["<](tuning|io|app)/)");
const std::regex kAboveIo(R"(#include\s+["<]app/)");
const std::regex kAboveJobs(R"(#include\s+["<](io|app/(workflows|commands|cli))/)");
const std::regex kAboveWorkflows(R"(#include\s+["<]app/(commands|cli)/)");
// A command includes the commands' declarations, never another command.
const std::regex kAnotherCommand(R"(#include\s+["<](app/commands/(?!commands\.h")|app/cli/))");

TEST(LayeringTest, CoreIncludesNothingAboveIt) { EXPECT_GT(ExpectNoLineMatches("/src", kAboveCore), 10); }

TEST(LayeringTest, LibrariesUseTheCoreOnly) {
  EXPECT_GT(ExpectNoLineMatches("/tuning", kAboveTuning), 3);
  EXPECT_GT(ExpectNoLineMatches("/identification", kAboveIdentification), 3);
}

TEST(LayeringTest, FileFormatsIncludeNothingOfTheApplication) {
  EXPECT_GT(ExpectNoLineMatches("/io", kAboveIo), 10);
}

TEST(LayeringTest, ApplicationLayersPointDownward) {
  EXPECT_GT(ExpectNoLineMatches("/app/jobs", kAboveJobs), 3);
  EXPECT_GT(ExpectNoLineMatches("/app/workflows", kAboveWorkflows), 2);
  EXPECT_GT(ExpectNoLineMatches("/app/commands", kAnotherCommand), 8);
}

TEST(LayeringTest, ExperimentsHoldNoCode) {
  for (const auto& entry : fs::recursive_directory_iterator(std::string(FASSMC_SOURCE_DIR) + "/experiments")) {
    const std::string ext = entry.path().extension().string();
    EXPECT_FALSE(ext == ".cc" || ext == ".h" || ext == ".cpp" || ext == ".hpp") << entry.path();
  }
}

// Negative control of the layer patterns: an include that points the wrong
// way matches, the allowed ones do not.
TEST(LayeringTest, TheLayerPatternsCatchUpwardIncludes) {
  EXPECT_TRUE(CodeMatches("#include \"io/scenario.h\"", kAboveCore));
  EXPECT_TRUE(CodeMatches("#include \"app/jobs/front.h\"", kAboveCore));
  EXPECT_TRUE(CodeMatches("#include \"io/files.h\"", kAboveTuning));
  EXPECT_TRUE(CodeMatches("#include \"tuning/cost.h\"", kAboveIdentification));
  EXPECT_TRUE(CodeMatches("#include \"app/workflows/comparison.h\"", kAboveIo));
  EXPECT_TRUE(CodeMatches("#include \"app/commands/commands.h\"", kAboveJobs));
  EXPECT_TRUE(CodeMatches("#include \"io/files.h\"", kAboveJobs));
  EXPECT_TRUE(CodeMatches("#include \"app/commands/commands.h\"", kAboveWorkflows));
  EXPECT_TRUE(CodeMatches("#include \"app/commands/tune.cc\"", kAnotherCommand));
  EXPECT_TRUE(CodeMatches("#include \"app/commands/study_plan.h\"", kAnotherCommand));
  EXPECT_TRUE(CodeMatches("#include \"app/cli/flags.h\"", kAnotherCommand));
  EXPECT_FALSE(CodeMatches("#include \"app/commands/commands.h\"", kAnotherCommand));
  EXPECT_FALSE(CodeMatches("#include \"app/workflows/tune_run.h\"", kAnotherCommand));
  EXPECT_FALSE(CodeMatches("#include \"app/jobs/scheduler.h\"", kAboveWorkflows));
  EXPECT_FALSE(CodeMatches("#include \"io/json_archive.h\"", kAboveIo));
  EXPECT_FALSE(CodeMatches("#include \"sim/simulator.h\"", kAboveCore));
  EXPECT_FALSE(CodeMatches("// docs: app/commands/tune.cc runs it", kAnotherCommand));
}

TEST(LayeringTest, CoreHeadersNameNoThirdPartySolverOrJsonTypes) {
  EXPECT_GT(ExpectNoLineMatches("/src", kThirdPartyTypes, /*headers_only=*/true), 10);
}

TEST(LayeringTest, CoreHeadersIncludeNoSolverOrJsonHeaders) {
  EXPECT_GT(ExpectNoLineMatches("/src", kThirdPartyIncludes, /*headers_only=*/true), 10);
}

// Negative control: the patterns catch offending lines and pass clean ones.
TEST(LayeringTest, ThePatternsCatchOffendingLines) {
  for (const std::string line : {"  N_Vector y_;", "  SUNContext context;", "void Minimize(nlopt::opt* opt);",
                                 "ceres::Problem problem;", "template <> struct ceres::Jet<double, 3>;",
                                 "nlohmann::json ToJson() const;", "using json = nlohmann::json;",
                                 "void Read(const json& j);", "std::vector<json> runs;", "namespace json {",
                                 "x = 1;  /* closed */ json j;"}) {
    EXPECT_TRUE(CodeMatches(line, kThirdPartyTypes)) << line;
  }
  for (const std::string line : {"#include <nlopt.hpp>", "#include <nlopt.h>", "#include <ceres/ceres.h>", "#include <ceres/jet.h>",
                                 "#include <cvodes/cvodes.h>", "#include <cvode/cvode.h>", "#  include <nlohmann/json.hpp>",
                                 "#include \"nlohmann/json.hpp\"", "#include <sundials/sundials_context.h>",
                                 "#include <nvector/nvector_serial.h>", "#include <sunmatrix/sunmatrix_dense.h>"}) {
    EXPECT_TRUE(CodeMatches(line, kThirdPartyIncludes)) << line;
  }
  for (const std::string line : {"// Controllers from plain options (the JSON binding lives in experiments/).",
                                 "  static constexpr const char* kName;  // robot.type in JSON, e.g. robot.json",
                                 "/* nlohmann::json stays in experiments/ */ int x;", "double json_weight = 0.0;",
                                 "int num_jsons;", "JsonLike ToJsonLike() const;", "#include <Eigen/Dense>",
                                 "#include \"sim/cvode_integrator.h\"", "#include \"cvode_integrator.h\"",
                                 "#include \"models/json_free.h\""}) {
    EXPECT_FALSE(CodeMatches(line, kThirdPartyTypes)) << line;
    EXPECT_FALSE(CodeMatches(line, kThirdPartyIncludes)) << line;
  }
}

// Negative control of the scan itself: a header that breaks the rule in a
// temporary tree is reported, line by line; block comments span lines.
TEST(LayeringTest, TheScanReportsAnOffendingHeader) {
  const fs::path dir = fs::temp_directory_path() / ("fassmc_layering_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "sim");
  std::ofstream(dir / "sim" / "bad.h") << "#pragma once\n"
                                          "/* A block comment on the json\n"
                                          "   of a run: nlohmann::json */\n"
                                          "#include <nlohmann/json.hpp>\n"
                                          "// The JSON of a run (json, in prose).\n"
                                          "nlohmann::json RunToJson();\n";
  std::ofstream(dir / "sim" / "fine.cc") << "#include <nlohmann/json.hpp>\n";
  int files = 0;
  const std::vector<std::string> types = OffendingLines(dir, kThirdPartyTypes, /*headers_only=*/true, &files);
  EXPECT_EQ(files, 1) << "headers only";
  ASSERT_EQ(types.size(), 2u);
  EXPECT_NE(types[0].find("bad.h:4: "), std::string::npos) << types[0];
  EXPECT_NE(types[1].find("bad.h:6: "), std::string::npos) << types[1];
  const std::vector<std::string> includes = OffendingLines(dir, kThirdPartyIncludes, /*headers_only=*/true, &files);
  ASSERT_EQ(includes.size(), 1u);
  EXPECT_NE(includes[0].find("bad.h:4: "), std::string::npos) << includes[0];
  // A file-format source that includes a workflow, found in any file.
  fs::create_directories(dir / "io");
  std::ofstream(dir / "io" / "upward.cc") << "#include \"io/files.h\"\n#include \"app/workflows/comparison.h\"\n";
  const std::vector<std::string> upward = OffendingLines(dir / "io", kAboveIo, /*headers_only=*/false, &files);
  ASSERT_EQ(upward.size(), 1u);
  EXPECT_NE(upward[0].find("upward.cc:2: "), std::string::npos) << upward[0];
  fs::remove_all(dir);
}

}  // namespace

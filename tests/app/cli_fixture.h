// A fixture for tests that run the fassmc binary: a fresh temporary
// directory per test, and Run() giving the exit status, stderr and stdout.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace fassmc::testing {

struct Outcome {
  int status;
  std::string err;   // standard error
  std::string out;   // standard output
};

class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("fassmc_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  Outcome Run(const std::string& args) { return RunShell(std::string("'") + FASSMC_BINARY + "' " + args); }
  // A shell command line (mpirun starting fassmc, say), its stdout and stderr captured.
  Outcome RunShell(const std::string& command) {
    const std::string err = (dir_ / "stderr.txt").string();
    const std::string cmd = command + " 2>'" + err + "'";
    FILE* pipe = ::popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    while (pipe && std::fgets(buf, sizeof buf, pipe)) out += buf;
    const int st = pipe ? ::pclose(pipe) : -1;
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, ss.str(), out};
  }

  // A path in the source tree, e.g. Src("experiments/paper/paper.json").
  static std::string Src(const std::string& rel) { return std::string(FASSMC_SOURCE_DIR) + "/" + rel; }
  // A path in the test's directory, a file written there, an argument quoted for the shell.
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  }
  static std::string Quote(const std::string& s) { return "'" + s + "'"; }
  // Starts fassmc with `args` in the background, its output discarded; the
  // process id (-1 when it could not start), for a test to signal and wait for.
  static pid_t Start(const std::vector<std::string>& args) {
    std::vector<char*> argv{const_cast<char*>(FASSMC_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, FASSMC_BINARY, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return rc == 0 ? pid : -1;
  }
  // A file's bytes ("" when it cannot be read).
  static std::string Read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  std::filesystem::path dir_;
};

}  // namespace fassmc::testing

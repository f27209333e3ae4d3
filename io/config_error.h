// Bad user input: the one exception every reader and command throws for it.
// A field of a file carries the file, the field's path (`robot.m1`,
// `tuning.scenarios[0].plant.m_p`) and the complaint as data; main() prints
// it as one line and exits with status 2 (docs/formats.md).
#pragma once

#include <stdexcept>
#include <string>

namespace fassmc {

// Bad user input; main() turns it into exit status 2 and its one line.
class ConfigError : public std::invalid_argument {
 public:
  // A field of a file: "file: path: message" ("file: message" without a path).
  ConfigError(std::string file, std::string path, std::string message);
  // A whole line, for what is not a file's field (a flag: "--duration: ...").
  explicit ConfigError(const std::string& line) : std::invalid_argument(line), message_(line) {}
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, path_, message_;
};

}  // namespace fassmc

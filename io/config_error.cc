#include "io/config_error.h"

#include <utility>

namespace fassmc {

ConfigError::ConfigError(std::string file, std::string path, std::string message)
    : std::invalid_argument(file + ": " + (path.empty() ? "" : path + ": ") + message),
      file_(std::move(file)), path_(std::move(path)), message_(std::move(message)) {}

}  // namespace fassmc

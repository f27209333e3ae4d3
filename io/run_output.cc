#include "io/run_output.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>


namespace fassmc {

StreamedFile::StreamedFile(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
}

StreamedFile::~StreamedFile() {
  if (file_) std::fclose(file_);
}

void StreamedFile::Flush(bool all) {
  if (!file_ || (!all && buffer_.size() < (1u << 20))) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    const std::string why = std::strerror(errno);
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path_ + ": write failed (" + why + ")");
  }
  buffer_.clear();
}

void StreamedFile::Close() {
  Flush(true);
  if (file_ && std::fclose(file_) != 0) {
    file_ = nullptr;
    throw std::runtime_error(path_ + ": write failed (" + std::strerror(errno) + ")");
  }
  file_ = nullptr;
}

}  // namespace fassmc

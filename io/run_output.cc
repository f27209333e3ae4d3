#include "io/run_output.h"

#include "io/scenario.h"
#include "models/registry.h"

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

RunFileOptions ScenarioRunFiles(const Scenario& sc, const std::string& dir, const std::string& figure_data) {
  RunFileOptions files;
  files.log = dir + "/log.csv";
  files.with_measurements = sc.plant.noise.active();
  files.with_payload = !sc.plant.payload_events.empty();
  files.control_rate_hz = sc.sim.control_rate_hz;
  files.figure_data = figure_data;
  files.fuzzy_dir = dir;
  files.fuzzy_snapshots = sc.sim.fuzzy_snapshots;
  files.task_names = TaskNamesOf(sc.robot);
  return files;
}

}  // namespace fassmc

#include "io/files.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "io/json_archive.h"

namespace fs = std::filesystem;

namespace fassmc {
namespace {

constexpr const char* kManifest = "manifest.json";

// The path as the file system resolves it (symbolic links followed), for comparisons.
fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
  return ec ? fs::absolute(path).lexically_normal() : p;
}


// True when `inner` lies inside the folder `outer`.
bool Inside(const std::string& inner, const fs::path& outer) {
  const fs::path p = Resolved(inner);
  auto o = outer.begin(), i = p.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == p.end() || *i != *o) return false;
  }
  return true;
}

// Creates the folder that will hold `path` and checks that a new file can be made in it.
void CheckWritableFolder(const FlagPath& out, const fs::path& folder) {
  std::error_code ec;
  if (!folder.empty()) fs::create_directories(folder, ec);
  const fs::path dir = folder.empty() ? fs::path(".") : folder;
  if (!fs::is_directory(dir)) {
    throw ConfigError(out.flag + ": " + out.path + ": cannot create the folder " + dir.string() +
                      (ec ? " (" + ec.message() + ")" : " (a file of that name is in the way)"));
  }
  const std::string probe = (dir / (".fassmc.probe." + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    throw ConfigError(out.flag + ": " + out.path + ": cannot write in " + dir.string() + " (" + std::strerror(errno) + ")");
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

void CheckNotAnInput(const FlagPath& out, const std::vector<FlagPath>& inputs) {
  for (const FlagPath& in : inputs) {
    if (!in.path.empty() && SamePath(out.path, in.path)) {
      throw ConfigError(out.flag + ": " + out.path + " is also the input " + in.flag + "; writing would replace it");
    }
  }
}

// Removes the temporaries (".NAME.tmp.PID") that runs killed before they
// could clean up left beside `path`: those whose process is gone.
void RemoveStaleTemporaries(const fs::path& path) {
  const std::string prefix = "." + path.filename().string() + ".tmp.";
  std::error_code ec;
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
    const pid_t p = static_cast<pid_t>(std::stol(pid));
    if (p == ::getpid() || (::kill(p, 0) != 0 && errno == ESRCH)) {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}

}  // namespace

std::string ReadTextFile(const std::string& path, const std::string& what, std::uintmax_t max_bytes) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ConfigError(path, "", "is a directory, expected a " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, "", "cannot open the file");
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (!ec && bytes > max_bytes) {
    throw ConfigError(path, "", std::to_string(bytes >> 20) + " MiB, more than the limit of " +
                                    std::to_string(max_bytes >> 20) + " MiB for a " + what);
  }
  std::string text;
  if (!ec) text.reserve(bytes);
  text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return text;
}

bool SamePath(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return Resolved(a) == Resolved(b);
}

void CheckOutputFile(const FlagPath& out, const std::vector<FlagPath>& inputs) {
  if (out.path.empty()) return;
  if (fs::is_directory(out.path)) throw ConfigError(out.flag + ": " + out.path + " is a folder; expected a file name");
  CheckNotAnInput(out, inputs);
  CheckWritableFolder(out, fs::path(out.path).parent_path());
}

OutputDir::OutputDir(const FlagPath& out, const std::vector<FlagPath>& inputs) : dir_(out.path) {
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  std::error_code ec;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec)) {
    throw ConfigError(out.flag + ": " + out.path + " is a file; expected a folder");
  }
  const fs::path resolved = Resolved(dir_);
  if (resolved == resolved.root_path() || resolved == Resolved(".")) {
    throw ConfigError(out.flag + ": " + out.path + ": the folder is replaced whole; give a folder of its own");
  }
  for (const FlagPath& in : inputs) {
    if (!in.path.empty() && Inside(in.path, resolved)) {
      throw ConfigError(out.flag + ": " + out.path + " holds the input " + in.flag + " " + in.path +
                        ", and the folder is replaced whole; write the outputs elsewhere");
    }
  }
  if (fs::is_directory(resolved, ec) && !fs::is_empty(resolved, ec) && !fs::exists(resolved / "metrics.json", ec)) {
    throw ConfigError(out.flag + ": " + out.path +
                      " is a folder that fassmc did not write (it has no metrics.json), and it would be replaced "
                      "whole; give a new or an empty folder");
  }
  // Write into the folder the path leads to (a symbolic link stays). An
  // earlier staging folder of this process is among the stale ones removed.
  CheckWritableFolder(out, resolved.parent_path());
  RemoveStaleTemporaries(resolved);
  target_ = resolved.string();
  staging_ = TemporaryNameFor(target_);
  if (!fs::create_directory(staging_, ec)) {
    throw ConfigError(out.flag + ": " + out.path + ": cannot create " + staging_ + " (" + ec.message() + ")");
  }
}

OutputDir::~OutputDir() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

Manifest ListFiles(const std::string& dir) {
  Manifest m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    m.files.push_back({fs::relative(e.path(), dir).generic_string(), e.file_size()});
  }
  std::sort(m.files.begin(), m.files.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
  return m;
}

void OutputDir::Commit() {
  // The manifest last: every file of the set and its size.
  WriteFileAtomic(staging_ + "/" + kManifest, WriteFields(ListFiles(staging_)).dump(2) + "\n");

  const std::string& target = target_;
  std::error_code ec;
  if (fs::exists(target, ec)) {
    // Swap the two folders in one step; the old set then sits at the staging name.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0) {
      // A file system without exchange: the old set moves aside first.
      const std::string old = target + ".old." + std::to_string(::getpid());
      fs::rename(target, old);
      fs::rename(staging_, target);
      fs::rename(old, staging_);
    }
    committed_ = true;
    fs::remove_all(staging_, ec);
  } else {
    fs::rename(staging_, target);
    committed_ = true;
  }
}

std::string FolderNameProblem(const std::string& name) {
  if (name.empty()) return "expected a name, got an empty string";
  if (name[0] == '.') return "a name must not start with '.' (it names a folder), got \"" + name + "\"";
  if (name.size() > 100) return "a name of at most 100 characters (it names a folder)";
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' || c == '+')) {
      return "a name of letters, digits, '-', '_', '.' and '+' (it names a folder), got \"" + name + "\"";
    }
  }
  return "";
}

std::string TemporaryNameFor(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / ("." + p.filename().string() + ".tmp." + std::to_string(::getpid()))).string();
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  RemoveStaleTemporaries(path);
  const std::string tmp = TemporaryNameFor(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename the temporary file (" + why + ")");
  }
}

void MakeDirectories(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw std::runtime_error(dir + ": cannot create the output directory (" + ec.message() + ")");
  }
}

std::string FormatExact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace fassmc

// Files written so that nothing is ever half-written or mixed: a file goes to
// a temporary name beside it and is renamed over the target; an output
// folder is written whole into a staging folder that replaces it in one
// rename. Output paths are checked before any work starts.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/fields.h"

namespace fassmc {

// The whole of a file fassmc reads: its bytes, at most `max_bytes`. A
// ConfigError naming the file otherwise: "F: is a directory, expected a
// <what>", "F: cannot open the file", "F: N MiB, more than the limit of M MiB
// for a <what>". `what` says what the file should be ("JSON file").
std::string ReadTextFile(const std::string& path, const std::string& what, std::uintmax_t max_bytes);

// A path given on the command line and the flag that gave it, for messages.
struct FlagPath {
  std::string flag;   // "--out"
  std::string path;
};

// True when the two paths name one file (followed through links; for paths
// that do not exist yet, the same resolved name).
bool SamePath(const std::string& a, const std::string& b);

// Before any work: a ConfigError ("--out: ...") unless `out` can be written
// as a file: it is not a folder, its folder exists or can be created (it is
// created now) and takes a new file, and it is none of `inputs`.
void CheckOutputFile(const FlagPath& out, const std::vector<FlagPath>& inputs);

// manifest.json of an output folder: every file of the set and its size.
struct ManifestEntry {
  std::string path;
  std::uint64_t bytes = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(path, "the file, relative to the folder"));
    a->Visit(FASSMC_FIELD(bytes, "its size [bytes]"));
  }
};
struct Manifest {
  std::vector<ManifestEntry> files;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(files, "every file of the set but the manifest, by path").Always());
  }
};

// The manifest of the files under `dir`, sorted by path.
Manifest ListFiles(const std::string& dir);

// An output folder written as a whole. The files go into a staging folder
// beside it (.NAME.tmp.PID); Commit() writes manifest.json (every file and
// its size) last and then swaps the staging folder for the folder in one
// rename, the old set being removed after, so that a reader sees the old set
// or the new one and never a mix. Destroyed uncommitted (an exception), it
// removes the staging folder.
//
// The constructor checks, before any work, what CheckOutputFile checks and
// that the folder, when it exists, is empty or an output folder of fassmc
// (it holds metrics.json) and holds none of `inputs` (it is replaced whole).
// Staging folders that killed runs left beside it are removed.
class OutputDir {
 public:
  OutputDir(const FlagPath& out, const std::vector<FlagPath>& inputs);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::string& path() const { return staging_; }  // where the files go
  const std::string& shown() const { return dir_; }     // the folder, for messages
  void Commit();

 private:
  std::string dir_;      // as given
  std::string target_;   // where the set goes: dir_ with links followed
  std::string staging_;
  bool committed_ = false;
};

// Empty when `name` can name a folder inside an output folder (letters,
// digits, '-', '_', '.', '+', not starting with '.'), else what is wrong.
std::string FolderNameProblem(const std::string& name);

// Writes `content` to `path` atomically. Throws std::runtime_error naming the
// path when the directory is not writable.
void WriteFileAtomic(const std::string& path, const std::string& content);

// A temporary name beside `path` (same directory, so rename() is atomic).
std::string TemporaryNameFor(const std::string& path);

// Creates the directory (and parents); throws std::runtime_error naming it.
void MakeDirectories(const std::string& dir);

// 17 significant digits: reads back to the same double.
std::string FormatExact(double x);

}  // namespace fassmc

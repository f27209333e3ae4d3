// Files written so that nothing is ever half-written: content goes to a
// temporary name in the same directory and is renamed over the target.
#pragma once

#include <string>

namespace fassmc {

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

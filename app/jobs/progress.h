// What a command tells its user (docs/commands/README.md): results on
// standard output, notes, warnings and progress on standard error, every
// line starting "fassmc COMMAND: ". --quiet silences results, notes and
// progress; warnings and errors are always written.
//
// Progress of a long job: on a terminal one live line, rewritten in place,
// with the fraction done and the time left; when standard error is a file
// or a pipe, a plain line at most every 10 s and one at the end.
#pragma once

#include <cstdarg>
#include <string>

#include "common/stopwatch.h"

namespace fassmc {

class Reporter {
 public:
  // `command` is the subcommand's name ("tune"); `quiet` its --quiet.
  Reporter(const std::string& command, bool quiet);
  // Ends a live progress line that is still open.
  ~Reporter();
  Reporter(const Reporter&) = delete;
  Reporter& operator=(const Reporter&) = delete;

  bool quiet() const { return quiet_; }
  // "fassmc COMMAND: " as every line of this reporter starts.
  const std::string& prefix() const { return prefix_; }

  // printf-formatted; each ends the line itself.
  void Result(const char* format, ...) const __attribute__((format(printf, 2, 3)));   // stdout, not quiet
  void Text(const char* format, ...) const __attribute__((format(printf, 2, 3)));     // stdout, no prefix, not quiet
  void Note(const char* format, ...) const __attribute__((format(printf, 2, 3)));     // stderr, not quiet
  void Warning(const char* format, ...) const __attribute__((format(printf, 2, 3)));  // stderr "warning: ", always
  void Error(const char* format, ...) const __attribute__((format(printf, 2, 3)));    // stderr, always

  // `done` of `total` units of work, with what is being done; the time left
  // is estimated from the rate so far unless `seconds_left` >= 0 says it.
  void Progress(double done, double total, const std::string& detail, double seconds_left = -1.0);
  // Ends the live line (a new line on a terminal); the next output starts clean.
  void EndProgress();

 private:
  void Line(bool to_stdout, bool prefixed, const std::string& text) const;
  void Emit(bool to_stdout, bool always, bool prefixed, const char* lead, const char* format, va_list args) const;

  std::string prefix_;
  bool quiet_;
  bool terminal_;
  Stopwatch watch_;
  double last_plain_ = -1e300;  // when the last plain progress line was written [s]
  mutable bool live_ = false;   // a live line is open on the terminal
};

}  // namespace fassmc

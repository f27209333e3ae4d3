#include "app/jobs/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <vector>

namespace fassmc {
namespace {

std::string VFormat(const char* format, va_list args) {
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::vector<char> buffer(std::max(n, 0) + 1);
  std::vsnprintf(buffer.data(), buffer.size(), format, args);
  return std::string(buffer.data(), std::max(n, 0));
}

// "1 h 02 min", "3 min 20 s", "12 s".
std::string Duration(double s) {
  char b[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) {
    std::snprintf(b, sizeof b, "%ld h %02ld min", t / 3600, (t % 3600) / 60);
  } else if (t >= 60) {
    std::snprintf(b, sizeof b, "%ld min %02ld s", t / 60, t % 60);
  } else {
    std::snprintf(b, sizeof b, "%ld s", t);
  }
  return b;
}

constexpr double kPlainEvery = 10.0;  // [s] between plain progress lines

}  // namespace

Reporter::Reporter(const std::string& command, bool quiet)
    : prefix_("fassmc " + command + ": "), quiet_(quiet), terminal_(::isatty(STDERR_FILENO) == 1) {}

Reporter::~Reporter() { EndProgress(); }

void Reporter::Line(bool to_stdout, bool prefixed, const std::string& text) const {
  if (live_) {
    std::fputc('\n', stderr);
    live_ = false;
  }
  std::FILE* f = to_stdout ? stdout : stderr;
  std::fprintf(f, "%s%s\n", prefixed ? prefix_.c_str() : "", text.c_str());
  std::fflush(f);
}

void Reporter::Emit(bool to_stdout, bool always, bool prefixed, const char* lead, const char* format,
                    va_list args) const {
  if (quiet_ && !always) return;
  Line(to_stdout, prefixed, lead + VFormat(format, args));
}

void Reporter::Result(const char* format, ...) const {
  va_list args;
  va_start(args, format);
  Emit(true, false, true, "", format, args);
  va_end(args);
}

void Reporter::Text(const char* format, ...) const {
  va_list args;
  va_start(args, format);
  Emit(true, false, false, "", format, args);
  va_end(args);
}

void Reporter::Note(const char* format, ...) const {
  va_list args;
  va_start(args, format);
  Emit(false, false, true, "", format, args);
  va_end(args);
}

void Reporter::Warning(const char* format, ...) const {
  va_list args;
  va_start(args, format);
  Emit(false, true, true, "warning: ", format, args);
  va_end(args);
}

void Reporter::Error(const char* format, ...) const {
  va_list args;
  va_start(args, format);
  Emit(false, true, true, "", format, args);
  va_end(args);
}

void Reporter::Progress(double done, double total, const std::string& detail, double seconds_left) {
  if (quiet_) return;
  const double elapsed = watch_.Seconds();
  const double fraction = total > 0 ? std::clamp(done / total, 0.0, 1.0) : 0.0;
  if (seconds_left < 0) seconds_left = fraction > 0 ? elapsed * (1 - fraction) / fraction : -1.0;
  const std::string left = seconds_left >= 0 ? ", " + Duration(seconds_left) + " left" : "";
  char head[64];
  std::snprintf(head, sizeof head, "%.0f/%.0f (%.0f %%)", done, total, 100 * fraction);
  const std::string line = std::string(head) + left + "  " + detail;
  if (terminal_) {
    // Rewritten in place; the trailing spaces clear a longer previous line.
    std::fprintf(stderr, "\r%s%s   ", prefix_.c_str(), line.c_str());
    std::fflush(stderr);
    live_ = true;
  } else if (elapsed - last_plain_ >= kPlainEvery || done >= total) {
    last_plain_ = elapsed;
    std::fprintf(stderr, "%s%s\n", prefix_.c_str(), line.c_str());
    std::fflush(stderr);
  }
}

void Reporter::EndProgress() {
  if (!live_) return;
  std::fputc('\n', stderr);
  std::fflush(stderr);
  live_ = false;
}

}  // namespace fassmc

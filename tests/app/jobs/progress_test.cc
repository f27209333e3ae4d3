// The reporter: every line carries the command's prefix; --quiet silences
// results, notes and progress but never warnings or errors; with standard
// error not a terminal (as under ctest), progress is plain lines, the last
// one always written, with the fraction done and the time left.
#include "app/jobs/progress.h"

#include <gtest/gtest.h>

#include <string>

namespace fassmc {
namespace {

using testing::internal::CaptureStderr;
using testing::internal::CaptureStdout;
using testing::internal::GetCapturedStderr;
using testing::internal::GetCapturedStdout;

TEST(ReporterTest, LinesCarryThePrefixAndGoWhereTheyBelong) {
  Reporter r("tune", /*quiet=*/false);
  CaptureStdout();
  CaptureStderr();
  r.Result("cost %.3g", 0.5);
  r.Text("  a table row");
  r.Note("%d tunables", 12);
  r.Warning("eta ends on its upper bound");
  const std::string out = GetCapturedStdout(), err = GetCapturedStderr();
  EXPECT_EQ(out, "fassmc tune: cost 0.5\n  a table row\n");
  EXPECT_EQ(err, "fassmc tune: 12 tunables\nfassmc tune: warning: eta ends on its upper bound\n");
}

TEST(ReporterTest, QuietKeepsWarningsAndErrorsOnly) {
  Reporter r("study", /*quiet=*/true);
  CaptureStdout();
  CaptureStderr();
  r.Result("a result");
  r.Text("a row");
  r.Note("a note");
  r.Progress(1, 2, "half");
  r.Warning("a warning");
  r.Error("stopped");
  EXPECT_EQ(GetCapturedStdout(), "");
  EXPECT_EQ(GetCapturedStderr(), "fassmc study: warning: a warning\nfassmc study: stopped\n");
}

TEST(ReporterTest, ProgressOffATerminalIsPlainLinesWithTheFractionAndTheLastLine) {
  Reporter r("validate", /*quiet=*/false);
  CaptureStderr();
  r.Progress(1, 4, "first", /*seconds_left=*/90);
  r.Progress(2, 4, "second");  // within 10 s of the first: not written
  r.Progress(4, 4, "done", 0);
  const std::string err = GetCapturedStderr();
  EXPECT_EQ(err,
            "fassmc validate: 1/4 (25 %), 1 min 30 s left  first\n"
            "fassmc validate: 4/4 (100 %), 0 s left  done\n");
}

}  // namespace
}  // namespace fassmc

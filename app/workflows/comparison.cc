// The parts of a comparison that do not depend on the mechanism: the
// summary table with its leaders, the per-run files and messages
// (docs/comparison.md).
#include "app/workflows/comparison.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fassmc {

void SummaryTable::Add(const std::string& heading, std::vector<std::string> cells, std::vector<double> ranked,
                       bool highest) {
  columns_.push_back({heading, std::move(cells), std::move(ranked), highest});
}

void SummaryTable::AddCount(const std::string& heading, std::vector<std::string> cells) {
  columns_.push_back({heading, std::move(cells), {}, false});
}

std::string SummaryTable::Markdown(const std::string& first) const {
  std::string md = "| " + first + " |";
  for (const Column& c : columns_) md += " " + c.heading + " |";
  md += "\n| --- |";
  for (size_t k = 0; k < columns_.size(); ++k) md += " --- |";
  md += "\n";
  for (size_t r = 0; r < rows_.size(); ++r) {
    md += "| " + rows_[r] + " |";
    for (const Column& c : columns_) md += " " + c.cells[r] + " |";
    md += "\n";
  }
  return md;
}

int SummaryTable::Leader(size_t k) const {
  const Column& c = columns_[k];
  int best = -1;
  for (size_t r = 0; r < c.ranked.size(); ++r) {
    if (std::isnan(c.ranked[r])) continue;
    if (best < 0 || (c.highest ? c.ranked[r] > c.ranked[best] : c.ranked[r] < c.ranked[best])) {
      best = static_cast<int>(r);
    }
  }
  return best;
}

std::string SummaryTable::Leaders() const {
  const bool any_highest = std::any_of(columns_.begin(), columns_.end(), [](const Column& c) { return c.highest; });
  const bool any_count = std::any_of(columns_.begin(), columns_.end(), [](const Column& c) { return c.ranked.empty(); });
  std::string md = std::string("\nThe leader of each ") + (any_count ? "metric" : "column") +
                   " (the lowest value among the rows ranked" +
                   (any_highest ? ", the highest where it says so" : "") + "):\n\n";
  for (size_t k = 0; k < columns_.size(); ++k) {
    if (columns_[k].ranked.empty()) continue;  // a count
    const int best = Leader(k);
    md += (columns_[k].highest ? "- Highest " : "- Lowest ") + columns_[k].heading + ": " +
          (best < 0 ? std::string("none (no run ranked)") : "**" + names_[best] + "** (" + columns_[k].cells[best] + ")") +
          ".\n";
  }
  return md;
}

double RankedIf(bool ok, double v) { return ok ? v : std::numeric_limits<double>::quiet_NaN(); }

RunFileOptions ControllerFiles(const Scenario& sc, const std::string& out, const std::string& name, bool figures) {
  return ScenarioRunFiles(sc, out + "/" + name, figures ? out + "/.plot/" + name + ".dat" : "");
}

ControllerRunRecord MakeRunRecord(const ControllerRun& r, const std::string& model_source) {
  ControllerRunRecord rec;
  rec.outcome = MakeRunOutcome(r.metrics, r.status);
  if (r.status != SimStatus::kOk) rec.message = r.message;
  rec.wall_time_s = r.wall;
  rec.model = model_source;
  return rec;
}

void ReportRun(const ControllerRun& r, const std::string& shown, const Reporter& reporter) {
  const bool ok = r.status == SimStatus::kOk;
  reporter.Text("  %-16s %s RMS %7.3f mm  max %7.3f mm  chattering %9.3g N m/s  (%.0f ms)%s", r.name.c_str(),
                PositionWord(r.metrics.space_dim), 1e3 * r.metrics.planar.rms, 1e3 * r.metrics.planar.max,
                r.metrics.chattering_index, 1e3 * r.wall, ok ? "" : ("  STOPPED: " + r.message).c_str());
  // An error, so also under --quiet: which run, and when and why (the message says when).
  if (!ok) reporter.Error("%s/%s: the run stopped: %s", shown.c_str(), r.name.c_str(), r.message.c_str());
}

}  // namespace fassmc

#include "app/jobs/front.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <set>
#include <stdexcept>
#include <utility>

namespace fassmc {

std::vector<bool> NonDominated(const std::vector<FrontPoint>& points) {
  std::vector<bool> out(points.size(), true);
  for (size_t i = 0; i < points.size(); ++i) {
    for (size_t j = 0; j < points.size() && out[i]; ++j) {
      const FrontPoint &a = points[j], &b = points[i];
      if (a.x <= b.x && a.y <= b.y && (a.x < b.x || a.y < b.y)) out[i] = false;
    }
  }
  return out;
}

double LogHypervolume(const std::vector<FrontPoint>& points, const FrontPoint& reference) {
  const double rx = std::log10(reference.x), ry = std::log10(reference.y);
  std::vector<std::pair<double, double>> p;
  for (const FrontPoint& q : points) {
    if (!(q.x > 0 && q.y > 0)) throw std::invalid_argument("LogHypervolume: points must be positive");
    if (q.x < reference.x && q.y < reference.y) p.emplace_back(std::log10(q.x), std::log10(q.y));
  }
  std::sort(p.begin(), p.end());
  double area = 0.0, best_y = ry;
  for (size_t i = 0; i < p.size(); ++i) {
    best_y = std::min(best_y, p[i].second);
    const double next_x = i + 1 < p.size() ? p[i + 1].first : rx;
    area += (next_x - p[i].first) * (ry - best_y);
  }
  return area;
}

std::vector<Leadership> Leaders(const std::vector<std::vector<FrontPoint>>& fronts) {
  std::set<double> levels;
  for (const auto& f : fronts) {
    for (const FrontPoint& p : f) levels.insert(p.x);
  }
  std::vector<Leadership> runs;
  for (double level : levels) {
    int leader = -1;
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < fronts.size(); ++k) {
      for (const FrontPoint& p : fronts[k]) {
        if (p.x <= level && p.y < best) {
          best = p.y;
          leader = static_cast<int>(k);
        }
      }
    }
    if (!runs.empty() && runs.back().leader == leader) continue;
    if (!runs.empty()) runs.back().to = level;
    runs.push_back({level, std::numeric_limits<double>::infinity(), leader, best});
  }
  return runs;
}

double SimulateSchedule(const std::vector<double>& durations, const std::vector<std::vector<int>>& deps,
                        const std::vector<int>& priority, int workers) {
  const int n = static_cast<int>(durations.size());
  if (workers < 1) throw std::invalid_argument("SimulateSchedule: at least one worker");
  std::vector<int> waiting(n, 0);
  std::vector<std::vector<int>> dependents(n);
  for (int i = 0; i < n; ++i) {
    waiting[i] = static_cast<int>(deps[i].size());
    for (int d : deps[i]) dependents[d].push_back(i);
  }
  std::set<std::pair<int, int>> ready;  // (priority, index)
  for (int i = 0; i < n; ++i) {
    if (waiting[i] == 0) ready.insert({priority[i], i});
  }
  using Finish = std::pair<double, int>;
  std::priority_queue<Finish, std::vector<Finish>, std::greater<Finish>> running;
  double now = 0.0;
  int free = workers, done = 0;
  while (done < n) {
    while (free > 0 && !ready.empty()) {
      const int i = ready.begin()->second;
      ready.erase(ready.begin());
      running.push({now + durations[i], i});
      --free;
    }
    if (running.empty()) throw std::invalid_argument("SimulateSchedule: the dependencies have a cycle");
    const auto [t, i] = running.top();
    running.pop();
    now = t;
    ++free;
    ++done;
    for (int k : dependents[i]) {
      if (--waiting[k] == 0) ready.insert({priority[k], k});
    }
  }
  return now;
}

}  // namespace fassmc

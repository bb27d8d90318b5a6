#include "features/retrieval/metadata_neighbours.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

namespace vantage {
namespace {

constexpr double kEarthRadiusM = 6371008.8;  // mean radius (IUGG)
constexpr double kPi = 3.14159265358979323846;

void CheckOverlap(int overlap) {
  if (overlap < 1) throw std::invalid_argument("overlap must be >= 1");
}

IndexPairs Sorted(std::set<std::pair<int, int>> pairs) {
  return IndexPairs(pairs.begin(), pairs.end());
}

void AddPair(int a, int b, std::set<std::pair<int, int>>* pairs) {
  if (a != b) pairs->emplace(std::min(a, b), std::max(a, b));
}

// A break before element i of `steps`-separated members where the step is
// more than 3x the median step and more than `min_break`.
std::vector<std::vector<int>> SplitRuns(const std::vector<int>& members,
                                        const std::vector<double>& keys,
                                        double min_break) {
  std::vector<double> steps;
  for (size_t i = 1; i < members.size(); ++i) {
    steps.push_back(keys[i] - keys[i - 1]);
  }
  std::vector<std::vector<int>> runs;
  if (members.empty()) return runs;
  double median = 0;
  if (!steps.empty()) {
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2,
                     sorted.end());
    median = sorted[sorted.size() / 2];
  }
  const double limit = std::max(3 * median, min_break);
  runs.push_back({members[0]});
  for (size_t i = 1; i < members.size(); ++i) {
    if (steps[i - 1] > limit) runs.emplace_back();
    runs.back().push_back(members[i]);
  }
  return runs;
}

void AddRunPairs(const std::vector<std::vector<int>>& runs, int overlap,
                 std::set<std::pair<int, int>>* pairs) {
  for (const std::vector<int>& run : runs) {
    for (size_t i = 0; i < run.size(); ++i) {
      for (size_t j = i + 1; j < run.size() && j <= i + overlap; ++j) {
        AddPair(run[i], run[j], pairs);
      }
    }
  }
}

}  // namespace

double GroundDistanceMeters(const GpsPosition& a, const GpsPosition& b) {
  const double to_rad = kPi / 180;
  const double mean_lat = 0.5 * (a.latitude_deg + b.latitude_deg) * to_rad;
  double dlon = b.longitude_deg - a.longitude_deg;
  if (dlon > 180) dlon -= 360;  // across the antimeridian
  if (dlon < -180) dlon += 360;
  const double x = dlon * to_rad * std::cos(mean_lat);
  const double y = (b.latitude_deg - a.latitude_deg) * to_rad;
  return kEarthRadiusM * std::hypot(x, y);
}

IndexPairs GpsNeighbourPairs(
    const std::vector<std::optional<GpsPosition>>& positions, int k) {
  if (k < 1) throw std::invalid_argument("GPS neighbours: k must be >= 1");
  std::vector<int> located;
  for (size_t i = 0; i < positions.size(); ++i) {
    if (positions[i]) located.push_back(static_cast<int>(i));
  }
  std::set<std::pair<int, int>> pairs;
  for (int i : located) {
    // (distance, list-order distance, index): a total order, so the
    // neighbours are the same on every run.
    std::vector<std::tuple<double, int, int>> others;
    for (int j : located) {
      if (j == i) continue;
      others.emplace_back(GroundDistanceMeters(*positions[i], *positions[j]),
                          std::abs(j - i), j);
    }
    const size_t keep = std::min<size_t>(k, others.size());
    std::partial_sort(others.begin(), others.begin() + keep, others.end());
    for (size_t n = 0; n < keep; ++n)
      AddPair(i, std::get<2>(others[n]), &pairs);
  }
  return Sorted(std::move(pairs));
}

IndexPairs NameSequencePairs(const std::vector<std::string>& names,
                             int overlap) {
  CheckOverlap(overlap);
  // Series key: the name with its last digit run cut out (kept in place as
  // a marker, so "a1b" and "ab1" differ); value: (number, index).
  std::map<std::string, std::vector<std::pair<double, int>>> series;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& name = names[i];
    const size_t last = name.find_last_of("0123456789");
    if (last == std::string::npos) continue;
    size_t first = last;
    while (first > 0 &&
           std::isdigit(static_cast<unsigned char>(name[first - 1]))) {
      --first;
    }
    const std::string digits = name.substr(first, last - first + 1);
    if (digits.size() > 15) continue;  // not a counter (exact in a double)
    const std::string key =
        name.substr(0, first) + '\0' + name.substr(last + 1);
    series[key].emplace_back(std::stod(digits), static_cast<int>(i));
  }
  std::set<std::pair<int, int>> pairs;
  for (auto& [key, members] : series) {
    std::sort(members.begin(), members.end());
    std::vector<int> indices;
    std::vector<double> numbers;
    for (const auto& [number, index] : members) {
      numbers.push_back(number);
      indices.push_back(index);
    }
    AddRunPairs(SplitRuns(indices, numbers, /*min_break=*/1), overlap, &pairs);
  }
  return Sorted(std::move(pairs));
}

IndexPairs CaptureTimeSequencePairs(
    const std::vector<std::optional<double>>& times_s,
    const std::vector<int>& groups, int overlap) {
  CheckOverlap(overlap);
  if (times_s.size() != groups.size()) {
    throw std::invalid_argument("capture times: one group per image");
  }
  std::map<int, std::vector<std::pair<double, int>>> by_group;
  for (size_t i = 0; i < times_s.size(); ++i) {
    if (times_s[i]) by_group[groups[i]].emplace_back(*times_s[i], i);
  }
  std::set<std::pair<int, int>> pairs;
  for (auto& [group, members] : by_group) {
    std::sort(members.begin(), members.end());
    std::vector<int> indices;
    std::vector<double> times;
    for (const auto& [time, index] : members) {
      times.push_back(time);
      indices.push_back(index);
    }
    AddRunPairs(SplitRuns(indices, times, /*min_break=*/10), overlap, &pairs);
  }
  return Sorted(std::move(pairs));
}

}  // namespace vantage

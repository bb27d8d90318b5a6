#include "tools/inspect/histogram_builder.h"

#include <algorithm>
#include <cmath>

namespace vantage {

Histogram EvenHistogram(const std::vector<double>& samples, double low,
                        double bin_width, int bins, const std::string& title,
                        const std::string& x_label) {
  Histogram h;
  h.title = title;
  h.x_label = x_label;
  bins = std::max(1, bins);
  if (!(bin_width > 0)) bin_width = 1;
  for (int i = 0; i <= bins; ++i) h.edges.push_back(low + i * bin_width);
  h.counts.assign(bins, 0.0);
  for (double s : samples) {
    const double bin = std::floor((s - low) / bin_width);
    // NaN lands in the first bin rather than vanishing from the total.
    const int i =
        bin >= bins ? bins - 1 : (bin > 0 ? static_cast<int>(bin) : 0);
    h.counts[i] += 1;
  }
  return h;
}

Histogram IntegerHistogram(const std::vector<double>& samples,
                           const std::string& title, const std::string& x_label,
                           int max_bins) {
  if (samples.empty()) return EvenHistogram(samples, 0, 1, 1, title, x_label);
  const auto [lo, hi] = std::minmax_element(samples.begin(), samples.end());
  const double low = std::floor(*lo);
  const double span = std::floor(*hi) - low + 1;
  const double width = std::max(1.0, std::ceil(span / std::max(1, max_bins)));
  const int bins = static_cast<int>(std::ceil(span / width));
  return EvenHistogram(samples, low, width, bins, title, x_label);
}

double Quantile(std::vector<double> samples, double q) {
  if (samples.empty()) return 0;
  const size_t rank = static_cast<size_t>(
      std::floor(std::clamp(q, 0.0, 1.0) * (samples.size() - 1)));
  std::nth_element(samples.begin(), samples.begin() + rank, samples.end());
  return samples[rank];
}

}  // namespace vantage

// Histograms of samples with even bins, in the Histogram type that
// tools/render draws (`inspect --plots`). Samples beyond the last edge are
// counted in the last bin (and below the first in the first), so the counts
// always add up to the number of samples.
#pragma once

#include <string>
#include <vector>

#include "tools/render/histogram_plot.h"

namespace vantage {

// `bins` bins of `bin_width` from `low`.
Histogram EvenHistogram(const std::vector<double>& samples, double low,
                        double bin_width, int bins, const std::string& title,
                        const std::string& x_label);

// Bins of width 1 (or wider, to keep at most `max_bins`) starting at the
// smallest integer sample, for counts such as track lengths.
Histogram IntegerHistogram(const std::vector<double>& samples,
                           const std::string& title, const std::string& x_label,
                           int max_bins = 40);

// The sample at rank floor(q * (n - 1)) in ascending order (q in [0, 1]);
// 0 if empty.
double Quantile(std::vector<double> samples, double q);

}  // namespace vantage

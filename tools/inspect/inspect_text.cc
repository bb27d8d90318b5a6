// PrintInspectReport: a few aligned lines per topic, the numbers a user
// looks for first, histograms as one-line sparklines (the full bins are in
// --json and --plots).
#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "tools/inspect/inspect_report.h"

namespace vantage {
namespace {

std::string Printf(const char* format, ...) {
  char text[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof(text), format, args);
  va_end(args);
  return text;
}

// 1234567 -> "1,234,567".
std::string Count(size_t n) {
  std::string digits = std::to_string(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

std::string Sparkline(const Histogram& h) {
  static const char* const kBars[] = {" ", "▁", "▂", "▃", "▄",
                                      "▅", "▆", "▇", "█"};
  const double top = h.counts.empty()
                         ? 0
                         : *std::max_element(h.counts.begin(), h.counts.end());
  std::string out;
  for (double c : h.counts) {
    // Any non-empty bin shows at least the lowest bar.
    const int level =
        top > 0 && c > 0 ? std::max(1, static_cast<int>(8 * c / top + 0.5)) : 0;
    out += kBars[level];
  }
  return out;
}

std::string Range(const Histogram& h) {
  if (h.edges.size() < 2) return "";
  return Printf("[%g .. %g+]", h.edges.front(), h.edges[h.edges.size() - 2]);
}

void PrintCloud(const CloudStatistics& s, std::ostream& out) {
  out << Printf("  points        %s", Count(s.points).c_str());
  if (s.has_colour) {
    out << Printf(", coloured (mean RGB %.0f %.0f %.0f)", s.mean_colour.x(),
                  s.mean_colour.y(), s.mean_colour.z());
  } else {
    out << ", no colour";
  }
  out << "\n";
  if (s.points == 0) return;
  out << Printf(
      "  bounding box  x [%.6g, %.6g]  y [%.6g, %.6g]  z [%.6g, %.6g]\n",
      s.min.x(), s.max.x(), s.min.y(), s.max.y(), s.min.z(), s.max.z());
  out << Printf("  size          %.4g x %.4g x %.4g, diagonal %.4g\n",
                s.size.x(), s.size.y(), s.size.z(), s.diagonal);
  out << Printf("  centroid      (%.6g, %.6g, %.6g)\n", s.centroid.x(),
                s.centroid.y(), s.centroid.z());
  if (s.points < 2) return;
  out << Printf(
      "  spacing       median %.4g, mean %.4g, 90%% %.4g (nearest-neighbour "
      "distance)\n",
      s.median_spacing, s.mean_spacing, s.p90_spacing);
  out << Printf("                %s %s\n",
                Sparkline(s.spacing_histogram).c_str(),
                Range(s.spacing_histogram).c_str());
  out << Printf(
      "  outliers      %.2f%% (%s point%s): mean distance to the %d nearest "
      "above %.4g (mean + %g std, at least %gx the median)\n",
      100 * s.outlier_share, Count(s.outliers).c_str(),
      s.outliers == 1 ? "" : "s", s.outlier_k, s.outlier_threshold,
      s.outlier_std_ratio, s.min_score_ratio);
  out << Printf("  density       median %.0f neighbours within %.4g\n",
                s.median_density, s.density_radius);
  out << Printf("                %s %s\n",
                Sparkline(s.density_histogram).c_str(),
                Range(s.density_histogram).c_str());
}

std::string Std(const std::optional<double>& v) {
  return v ? Printf("%.3g", *v) : std::string("-");
}

void PrintImages(const ReconstructionStatistics& s, std::ostream& out) {
  // A long list is cut to the worst images by error; --json has them all.
  std::vector<const ImageStatistics*> shown;
  for (const ImageStatistics& image : s.per_image) shown.push_back(&image);
  constexpr size_t kMaxRows = 30;
  const bool cut = shown.size() > kMaxRows;
  if (cut) {
    std::stable_sort(shown.begin(), shown.end(),
                     [](const ImageStatistics* a, const ImageStatistics* b) {
                       return a->mean_error_px > b->mean_error_px;
                     });
    shown.resize(10);
  }
  int width = 5;
  for (const ImageStatistics* image : shown) {
    width = std::max(width, static_cast<int>(image->name.size()));
  }
  out << Printf("  %-*s %8s %10s %13s %13s\n", width, cut ? "worst" : "image",
                "obs", "error px", "position std", "rotation std");
  for (const ImageStatistics* image : shown) {
    out << Printf("  %-*s %8zu %10.3f %13s %13s%s\n", width,
                  image->name.c_str(), image->observations,
                  image->mean_error_px, Std(image->position_std).c_str(),
                  Std(image->rotation_std_deg).c_str(),
                  image->stands_out.empty() ? "" : "  <-");
  }
  if (cut) {
    out << Printf("  (%zu more images: --json lists them all)\n",
                  s.per_image.size() - shown.size());
  }
}

void PrintModel(const ReconstructionStatistics& s, std::ostream& out) {
  out << Printf("  images        %s of %s registered (%s camera%s)",
                Count(s.registered_images).c_str(),
                Count(s.images + s.not_registered.size()).c_str(),
                Count(s.cameras).c_str(), s.cameras == 1 ? "" : "s");
  out << "\n";
  out << Printf("  points        %s, %s observations", Count(s.points).c_str(),
                Count(s.observations).c_str());
  if (s.behind_camera > 0) {
    out << Printf(" (and %s behind their camera)",
                  Count(s.behind_camera).c_str());
  }
  out << "\n";
  out << Printf("  track length  mean %.2f  %s %s\n", s.mean_track_length,
                Sparkline(s.track_length).c_str(),
                Range(s.track_length).c_str());
  out << Printf("  reprojection  mean %.3f px, median %.3f px  %s %s\n",
                s.mean_error_px, s.median_error_px,
                Sparkline(s.reprojection_error).c_str(),
                Range(s.reprojection_error).c_str());
  out << Printf(
      "                mean over points %.3f px (COLMAP's \"Mean "
      "reprojection error\")\n",
      s.mean_point_error_px);
  if (s.median_position_std) {
    out << Printf(
        "  uncertainty   median position std %.3g, rotation std %s deg\n",
        *s.median_position_std, Std(s.median_rotation_std_deg).c_str());
  } else {
    out << "  uncertainty   - (no report.json with pose standard deviations)\n";
  }
  PrintImages(s, out);
  size_t stand_out = 0;
  for (const ImageStatistics& image : s.per_image) {
    for (const std::string& why : image.stands_out) {
      out << Printf("  %s %s: %s\n",
                    stand_out++ ? "            " : "stands out  ",
                    image.name.c_str(), why.c_str());
    }
  }
  if (stand_out == 0) out << "  stands out    none\n";
  for (const auto& [name, reason] : s.not_registered) {
    out << Printf("  not registered %s: %s\n", name.c_str(), reason.c_str());
  }
}

void PrintDistances(const char* label, const DistanceSummary& d,
                    std::ostream& out) {
  out << Printf(
      "  %-14s median %.4g, 90%% %.4g, max %.4g, mean %.4g (%s points)\n",
      label, d.median, d.p90, d.max, d.mean, Count(d.points).c_str());
}

void PrintComparison(const InspectReport& r, std::ostream& out) {
  const CloudComparison& c = *r.comparison;
  out << "compare with " << r.other_path << "\n";
  if (c.cameras) {
    out << Printf(
        "  alignment     similarity from %zu cameras matched by name, scale "
        "%.6g\n",
        c.cameras->matched_images, c.cameras->scale);
    out << Printf(
        "  camera poses  position difference median %.4g (max %.4g), rotation "
        "median %.3g deg (max %.3g)\n",
        c.cameras->median_position, c.cameras->max_position,
        c.cameras->median_rotation_deg, c.cameras->max_rotation_deg);
  } else {
    out << "  alignment     none (coordinates compared as they are)\n";
  }
  out << "  distances to the nearest point of the other cloud, in OTHER's "
         "units:\n";
  PrintDistances("PATH -> OTHER", c.path_to_other, out);
  PrintDistances("OTHER -> PATH", c.other_to_path, out);
}

}  // namespace

void PrintInspectReport(const InspectReport& r, std::ostream& out) {
  out << "inspect: " << r.path;
  if (r.model) {
    out << " (reconstruction: text model in " << r.model_dir;
    if (!r.report_path.empty()) out << ", " << r.report_path;
    out << ")";
  } else {
    out << " (point cloud)";
  }
  out << "\n";
  out << "frame: " << r.frame << "\n";
  out << "units: " << r.units << "\n";
  out << "cloud\n";
  PrintCloud(r.cloud, out);
  if (r.model) {
    out << "reconstruction\n";
    PrintModel(*r.model, out);
  }
  if (r.comparison) PrintComparison(r, out);
  out << Printf("(%.2f s, of which %.2f s reading)\n", r.seconds,
                r.load_seconds);
}

}  // namespace vantage

#include "tools/render/html_viewer.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "io/files/atomic_write.h"
#include "io/ply/camera_frusta.h"
#include "pipeline/base/error.h"
#include "tools/render/height_colour.h"
#include "tools/render/render_view.h"
#include "tools/render/scene_frame.h"
#include "tools/render/viewer_assets.h"

namespace vantage {
namespace {

const std::string kDataMarker = "<!--VANTAGE_DATA-->";
const std::string kScriptMarker = "<!--VANTAGE_SCRIPT-->";

std::string Base64(const void* data, size_t size) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const uint8_t*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const uint32_t v = bytes[i] << 16 | bytes[i + 1] << 8 | bytes[i + 2];
    out += kDigits[v >> 18];
    out += kDigits[v >> 12 & 63];
    out += kDigits[v >> 6 & 63];
    out += kDigits[v & 63];
  }
  if (i < size) {
    const uint32_t v = bytes[i] << 16 | (i + 1 < size ? bytes[i + 1] << 8 : 0);
    out += kDigits[v >> 18];
    out += kDigits[v >> 12 & 63];
    out += i + 1 < size ? kDigits[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string HtmlEscaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void ReplaceAll(std::string* text, const std::string& marker,
                const std::string& by) {
  for (size_t at = text->find(marker); at != std::string::npos;
       at = text->find(marker, at + by.size())) {
    text->replace(at, marker.size(), by);
  }
}

std::string DataScript(const std::string& id, const std::string& type,
                       const std::string& body) {
  return "<script id=\"" + id + "\" type=\"" + type + "\">" + body +
         "</script>\n";
}

// The frusta as line segments (apex to each corner, then the base), in
// coordinates relative to `centre`; none when the cameras have no image
// size (BAL), whose centres the points already show.
std::vector<float> FrustumSegments(const Reconstruction& reconstruction,
                                   const Eigen::Vector3d& centre) {
  ColouredMesh mesh;
  try {
    mesh = CameraFrustaMesh(reconstruction, DefaultFrustumSize(reconstruction));
  } catch (const InputError&) {
    return {};
  }
  std::vector<float> out;
  auto add = [&](const Eigen::Vector3f& v) {
    const Eigen::Vector3d d = v.cast<double>() - centre;
    out.insert(out.end(), {static_cast<float>(d.x()), static_cast<float>(d.y()),
                           static_cast<float>(d.z())});
  };
  for (size_t f = 0; f + 4 < mesh.vertices.size(); f += 5) {
    for (int k = 1; k <= 4; ++k) {
      add(mesh.vertices[f]);
      add(mesh.vertices[f + k]);
      add(mesh.vertices[f + k]);
      add(mesh.vertices[f + k % 4 + 1]);
    }
  }
  return out;
}

std::vector<double> ToVector(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

bool HtmlViewerAvailable() { return render_internal::ViewerAssetsBuilt(); }

HtmlViewerResult WriteHtmlViewer(const PointCloud& cloud,
                                 const Reconstruction* reconstruction,
                                 const std::string& path,
                                 const HtmlViewerOptions& options) {
  if (!HtmlViewerAvailable()) {
    throw InputError(path +
                     ": this vantage was built without the HTML viewer (npm "
                     "was not found when it was configured); install npm "
                     "and rebuild");
  }
  if (options.max_points == 0) {
    throw InputError(path + ": max_points must be at least 1");
  }
  const SceneFrame frame = ComputeSceneFrame(cloud, reconstruction);
  HtmlViewerResult result;
  result.points_total = cloud.xyz.size();
  result.points_shown = std::min(result.points_total, options.max_points);

  // An even subsample (every k-th point, k fractional) when there are too
  // many; positions relative to the centre keep Float32's precision.
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;
  xyz.reserve(3 * result.points_shown);
  rgb.reserve(3 * result.points_shown);
  const bool has_colour = cloud.rgb.size() == cloud.xyz.size();
  const Eigen::Vector3f centre = frame.centre.cast<float>();
  const Eigen::Vector3f up = frame.up.cast<float>();
  const float half = static_cast<float>(0.5 * frame.extent);
  for (size_t k = 0; k < result.points_shown; ++k) {
    const size_t i = static_cast<size_t>(
        static_cast<double>(k) * result.points_total / result.points_shown);
    const Eigen::Vector3f d = cloud.xyz[i] - centre;
    xyz.insert(xyz.end(), {d.x(), d.y(), d.z()});
    if (has_colour) {
      rgb.insert(rgb.end(), cloud.rgb[i].begin(), cloud.rgb[i].end());
    } else {
      const cv::Vec3b c = HeightColour(0.5f + 0.5f * d.dot(up) / half);
      rgb.insert(rgb.end(), {c[2], c[1], c[0]});
    }
  }
  const std::vector<float> segments =
      reconstruction ? FrustumSegments(*reconstruction, frame.centre)
                     : std::vector<float>();

  nlohmann::json meta;
  meta["title"] = options.title;
  meta["points_total"] = result.points_total;
  meta["points_shown"] = result.points_shown;
  meta["has_colour"] = has_colour;
  meta["cameras"] = RegisteredImagesOf(reconstruction).size();
  meta["segments"] = segments.size() / 6;
  meta["centre"] = ToVector(frame.centre);
  meta["extent"] = frame.extent;
  // The opening view, framed by the PNG render's rule (render_view.h):
  // the page places its perspective camera along `look` so that the box
  // fills the window but for the margin. Relative to the centre, as the
  // points.
  const ViewFraming view = FrontViewFraming(cloud, reconstruction, frame);
  meta["view"] = {{"target", ToVector(view.centre - frame.centre)},
                  {"look", ToVector(view.look)},
                  {"up", ToVector(-view.screen_down)},
                  {"width", view.width},
                  {"height", view.height},
                  {"margin", view.margin}};
  // Sparse clouds read better with bigger points.
  meta["point_size"] = result.points_shown < 100'000 ? 3 : 2;
  std::string meta_text = meta.dump();
  ReplaceAll(&meta_text, "<", "\\u003c");  // no </script> in the title

  std::string data =
      DataScript("vantage-meta", "application/json", meta_text) +
      DataScript("vantage-xyz", "application/octet-stream",
                 Base64(xyz.data(), xyz.size() * sizeof(float))) +
      DataScript("vantage-rgb", "application/octet-stream",
                 Base64(rgb.data(), rgb.size())) +
      DataScript("vantage-frusta", "application/octet-stream",
                 Base64(segments.data(), segments.size() * sizeof(float)));
  std::string page = render_internal::ViewerTemplate();
  ReplaceAll(&page, "<!--VANTAGE_TITLE-->", HtmlEscaped(options.title));
  // The script and data go in last: they are large and contain no markers.
  const size_t data_at = page.find(kDataMarker);
  const size_t script_at = page.find(kScriptMarker);
  if (data_at == std::string::npos || script_at == std::string::npos ||
      script_at < data_at) {
    throw std::logic_error("viewer template lacks its markers");
  }
  const std::string script = render_internal::ViewerScript();
  std::string out;
  out.reserve(page.size() + data.size() + script.size());
  out += page.substr(0, data_at);
  out += data;
  out += page.substr(data_at + kDataMarker.size(),
                     script_at - data_at - kDataMarker.size());
  out += script;
  out += page.substr(script_at + kScriptMarker.size());
  WriteFileAtomically(path, out);
  return result;
}

}  // namespace vantage

#include "pipeline/georeference/gcp_list.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "pipeline/base/error.h"

namespace vantage {
namespace {

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

double Number(const std::string& token, const std::string& where,
              const char* what) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE ||
      !std::isfinite(v)) {
    throw InputError(where + ": " + what + " is not a number: '" + token + "'");
  }
  return v;
}

}  // namespace

GcpList ReadGcpList(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path + ": cannot open: " + std::strerror(EISDIR));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path + ": cannot open: " + std::strerror(errno));
  }
  GcpList list;
  list.path = path;
  std::map<std::string, size_t> by_name;
  std::map<std::tuple<double, double, double>, size_t> by_coordinates;
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    // A byte-order mark, as Windows editors write one.
    if (line == 1 && raw.rfind("\xEF\xBB\xBF", 0) == 0) raw.erase(0, 3);
    const std::string text = Trim(raw.substr(0, raw.find('#')));
    if (text.empty()) continue;
    const std::string where = path + ":" + std::to_string(line);
    if (list.crs.empty()) {
      list.crs = text;
      continue;
    }
    std::istringstream fields(text);
    std::vector<std::string> f;
    for (std::string token; fields >> token;) f.push_back(token);
    if (f.size() < 6) {
      throw InputError(where +
                       ": expected geo_x geo_y geo_z pixel_x pixel_y "
                       "image_name [gcp_name], got " +
                       std::to_string(f.size()) + " field(s)");
    }
    const Eigen::Vector3d geo(Number(f[0], where, "geo_x"),
                              Number(f[1], where, "geo_y"),
                              Number(f[2], where, "geo_z"));
    GcpObservation obs;
    obs.pixel = {Number(f[3], where, "pixel_x"),
                 Number(f[4], where, "pixel_y")};
    obs.image_name = f[5];
    obs.line = line;
    size_t index;
    if (f.size() >= 7) {
      auto [it, added] = by_name.emplace(f[6], list.points.size());
      index = it->second;
      if (added) list.points.push_back({f[6], geo, {}, line});
    } else {
      const auto key = std::make_tuple(geo.x(), geo.y(), geo.z());
      auto [it, added] = by_coordinates.emplace(key, list.points.size());
      index = it->second;
      if (added) {
        list.points.push_back(
            {"gcp-" + std::to_string(list.points.size() + 1), geo, {}, line});
      }
    }
    GroundControlPoint& point = list.points[index];
    if ((point.geo - geo).cwiseAbs().maxCoeff() > 1e-9 * (1 + geo.norm())) {
      throw InputError(where + ": ground control point '" + point.name +
                       "' has other coordinates here than on line " +
                       std::to_string(point.line));
    }
    point.observations.push_back(obs);
  }
  if (in.bad()) {
    throw InputError(path + ": cannot read: " + std::strerror(errno));
  }
  if (list.crs.empty()) {
    throw InputError(path +
                     ": empty: the first line must name the "
                     "coordinate reference system (EPSG:N, WGS84 or a PROJ "
                     "string)");
  }
  return list;
}

}  // namespace vantage

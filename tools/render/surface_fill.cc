#include "tools/render/surface_fill.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace vantage {
namespace {

// One pyramid level, premultiplied by the weight so that bilinear
// upsampling of empty (zero-weight) pixels is exact: colour * w, depth * w
// and w itself, w in [0, 1].
struct Level {
  cv::Mat colour;  // CV_32FC3
  cv::Mat depth;   // CV_32F
  cv::Mat weight;  // CV_32F
};

Level BaseLevel(const cv::Mat& colour, const cv::Mat& depth) {
  Level level;
  level.colour.create(colour.size(), CV_32FC3);
  level.depth.create(colour.size(), CV_32F);
  level.weight.create(colour.size(), CV_32F);
  for (int y = 0; y < colour.rows; ++y) {
    const cv::Vec3b* c = colour.ptr<cv::Vec3b>(y);
    const float* d = depth.ptr<float>(y);
    cv::Vec3f* oc = level.colour.ptr<cv::Vec3f>(y);
    float* od = level.depth.ptr<float>(y);
    float* ow = level.weight.ptr<float>(y);
    for (int x = 0; x < colour.cols; ++x) {
      const bool has = std::isfinite(d[x]);
      oc[x] = has ? cv::Vec3f(c[x]) : cv::Vec3f(0, 0, 0);
      od[x] = has ? d[x] : 0.f;
      ow[x] = has ? 1.f : 0.f;
    }
  }
  return level;
}

// Pull: each coarse pixel is the weighted mean of its 2x2 children, keeping
// only the children within `tolerance` of the nearest one (the front
// surface), its weight the children's sum capped at 1 (Grossman & Dally).
Level Pull(const Level& fine, float tolerance) {
  const int w = (fine.weight.cols + 1) / 2, h = (fine.weight.rows + 1) / 2;
  Level coarse;
  coarse.colour.create(h, w, CV_32FC3);
  coarse.depth.create(h, w, CV_32F);
  coarse.weight.create(h, w, CV_32F);
  const int fw = fine.weight.cols;
  for (int y = 0; y < h; ++y) {
    const int y1 = std::min(2 * y + 1, fine.weight.rows - 1);
    const cv::Vec3f* c_rows[2] = {fine.colour.ptr<cv::Vec3f>(2 * y),
                                  fine.colour.ptr<cv::Vec3f>(y1)};
    const float* d_rows[2] = {fine.depth.ptr<float>(2 * y),
                              fine.depth.ptr<float>(y1)};
    const float* w_rows[2] = {fine.weight.ptr<float>(2 * y),
                              fine.weight.ptr<float>(y1)};
    const int num_rows = y1 > 2 * y ? 2 : 1;  // odd height: one row left
    cv::Vec3f* oc = coarse.colour.ptr<cv::Vec3f>(y);
    float* od = coarse.depth.ptr<float>(y);
    float* ow = coarse.weight.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const int x0 = 2 * x, num_cols = 2 * x + 1 < fw ? 2 : 1;
      float near = std::numeric_limits<float>::infinity();
      for (int j = 0; j < num_rows; ++j) {
        for (int i = 0; i < num_cols; ++i) {
          const float wk = w_rows[j][x0 + i];
          if (wk > 0) near = std::min(near, d_rows[j][x0 + i] / wk);
        }
      }
      cv::Vec3f sc(0, 0, 0);
      float sd = 0, sw = 0;
      for (int j = 0; j < num_rows; ++j) {
        for (int i = 0; i < num_cols; ++i) {
          const float wk = w_rows[j][x0 + i];
          if (wk <= 0 || d_rows[j][x0 + i] / wk > near + tolerance) continue;
          // Children are premultiplied: their plain means are weighted sums.
          sc += c_rows[j][x0 + i];
          sd += d_rows[j][x0 + i];
          sw += wk;
        }
      }
      // Renormalise so that the stored (premultiplied) values carry weight
      // min(1, sw).
      const float scale = sw > 1 ? 1 / sw : 1;
      oc[x] = sc * scale;
      od[x] = sd * scale;
      ow[x] = sw * scale;
    }
  }
  return coarse;
}

// Push: what a fine pixel lacks in weight comes from the bilinearly
// upsampled coarser level, and a fine pixel behind it takes it whole.
void Push(const Level& coarse, float tolerance, Level* fine) {
  const cv::Size size = fine->weight.size();
  cv::Mat uc, ud, uw;
  cv::resize(coarse.colour, uc, size, 0, 0, cv::INTER_LINEAR);
  cv::resize(coarse.depth, ud, size, 0, 0, cv::INTER_LINEAR);
  cv::resize(coarse.weight, uw, size, 0, 0, cv::INTER_LINEAR);
  for (int y = 0; y < size.height; ++y) {
    cv::Vec3f* c = fine->colour.ptr<cv::Vec3f>(y);
    float* d = fine->depth.ptr<float>(y);
    float* w = fine->weight.ptr<float>(y);
    const cv::Vec3f* pc = uc.ptr<cv::Vec3f>(y);
    const float* pd = ud.ptr<float>(y);
    const float* pw = uw.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      // A sample behind the coarser level's surface is seen through a hole
      // of that surface: the surface hides it. (Real points at level 0 are
      // kept whatever this says; only the gaps take the pushed values.)
      // `tolerance` grows with the level: a sloping surface's depth varies
      // across a cell in proportion to its size.
      if (w[x] > 0 && pw[x] > 0 && d[x] / w[x] > pd[x] / pw[x] + tolerance) {
        c[x] = pc[x];
        d[x] = pd[x];
        w[x] = pw[x];
        continue;
      }
      const float rest = 1 - w[x];
      if (rest <= 0) continue;
      c[x] += rest * pc[x];
      d[x] += rest * pd[x];
      w[x] += rest * pw[x];
    }
  }
}

// The closing, by a disc of radius r, of the core of `counts` (points per
// pixel, CV_32F): the pixels with points that have at least `min_points`
// in their (2r + 1)^2 window, so that a few stray points in the sky are no
// core and stay points. A closing fills exactly the gaps narrower than its
// disc ("points on several sides within r") and grows no convex outline.
// Through two distance transforms, linear in the pixels whatever r:
// dilation is "within r of the core", erosion "more than r from outside
// the dilation". CV_8U, 255 inside.
cv::Mat CloseCore(const cv::Mat& counts, int r, int min_points) {
  cv::Mat in_window;
  cv::boxFilter(counts, in_window, CV_32F, cv::Size(2 * r + 1, 2 * r + 1),
                cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::Mat not_core(counts.size(), CV_8U);
  const float min_count = static_cast<float>(min_points) - 0.5f;
  for (int y = 0; y < counts.rows; ++y) {
    const float* p = counts.ptr<float>(y);
    const float* n = in_window.ptr<float>(y);
    uchar* m = not_core.ptr<uchar>(y);
    for (int x = 0; x < counts.cols; ++x) {
      m[x] = p[x] > 0 && n[x] >= min_count ? 0 : 255;
    }
  }
  cv::Mat to_core, dilated, to_outside;
  cv::distanceTransform(not_core, to_core, cv::DIST_L2, cv::DIST_MASK_5);
  cv::threshold(to_core, dilated, r + 0.5, 255, cv::THRESH_BINARY_INV);
  dilated.convertTo(dilated, CV_8U);
  cv::distanceTransform(dilated, to_outside, cv::DIST_L2, cv::DIST_MASK_5);
  cv::Mat closed;
  cv::threshold(to_outside, closed, r + 0.5, 255, cv::THRESH_BINARY);
  closed.convertTo(closed, CV_8U);
  return closed;
}

}  // namespace

int FillSurfaceGaps(const cv::Mat& points, const SurfaceFillOptions& options,
                    cv::Mat* colour, cv::Mat* depth) {
  CV_Assert(colour->type() == CV_8UC3 && depth->type() == CV_32F &&
            points.type() == CV_8U && colour->size() == depth->size() &&
            points.size() == depth->size());
  const int r = std::max(1, options.radius_px);
  cv::Mat covered(depth->size(), CV_8U);
  for (int y = 0; y < depth->rows; ++y) {
    const float* d = depth->ptr<float>(y);
    uchar* m = covered.ptr<uchar>(y);
    for (int x = 0; x < depth->cols; ++x) m[x] = std::isfinite(d[x]) ? 255 : 0;
  }
  cv::Mat ones;
  cv::threshold(points, ones, 0, 1, cv::THRESH_BINARY);
  ones.convertTo(ones, CV_32F);
  // Dense parts are closed at the finest scale, sparser parts (fewer
  // features: plain walls, the top of a facade) at coarser ones, each on a
  // picture downsampled as much so that every scale costs less than the
  // previous one. A region is closed at the first scale at which its points
  // are dense enough (min_points_in_window in the window of that scale).
  cv::Mat surface = covered.clone();
  for (int k = 0; k < std::max(1, options.scales); ++k) {
    const int f = 1 << k;
    const cv::Size size((depth->cols + f - 1) / f, (depth->rows + f - 1) / f);
    if (k > 0 && (size.width < 2 * r + 1 || size.height < 2 * r + 1)) break;
    cv::Mat pts;  // point count per (coarse) pixel
    if (f == 1) {
      pts = ones;
    } else {
      cv::resize(ones, pts, size, 0, 0, cv::INTER_AREA);
      pts *= static_cast<double>(depth->cols) * depth->rows / size.area();
    }
    cv::Mat closed = CloseCore(pts, r, options.min_points_in_window);
    if (f > 1) {
      cv::resize(closed, closed, depth->size(), 0, 0, cv::INTER_NEAREST);
    }
    surface |= closed;
  }
  // Holes the closings left that the surface encloses on every side (not
  // reaching the tile's edge), up to a small share of the tile: a
  // featureless patch inside a wall, not the space beside a building.
  cv::Mat holes = surface == 0, labels, stats, centroids;
  const int num = cv::connectedComponentsWithStats(holes, labels, stats,
                                                   centroids, 4, CV_32S);
  const int max_hole =
      static_cast<int>(options.max_hole_share * depth->cols * depth->rows);
  std::vector<uchar> fill_hole(num, 0);
  for (int i = 1; i < num; ++i) {
    const int* st = stats.ptr<int>(i);
    fill_hole[i] = st[cv::CC_STAT_AREA] <= max_hole &&
                   st[cv::CC_STAT_LEFT] > 0 && st[cv::CC_STAT_TOP] > 0 &&
                   st[cv::CC_STAT_LEFT] + st[cv::CC_STAT_WIDTH] < depth->cols &&
                   st[cv::CC_STAT_TOP] + st[cv::CC_STAT_HEIGHT] < depth->rows;
  }
  cv::Mat fill(depth->size(), CV_8U);
  int to_fill = 0;
  for (int y = 0; y < depth->rows; ++y) {
    const uchar* cov = covered.ptr<uchar>(y);
    const uchar* sur = surface.ptr<uchar>(y);
    const int* lab = labels.ptr<int>(y);
    uchar* fl = fill.ptr<uchar>(y);
    for (int x = 0; x < depth->cols; ++x) {
      fl[x] = !cov[x] && (sur[x] || fill_hole[lab[x]]);
      to_fill += fl[x];
    }
  }
  if (to_fill == 0) return 0;

  // The whole pyramid: enclosed holes can be wider than any closing.
  std::vector<Level> pyramid;
  pyramid.push_back(BaseLevel(*colour, *depth));
  for (;;) {
    if (pyramid.back().weight.cols < 2 && pyramid.back().weight.rows < 2) break;
    pyramid.push_back(Pull(pyramid.back(), options.depth_tolerance));
  }
  for (size_t l = pyramid.size() - 1; l > 0; --l) {
    Push(pyramid[l], options.depth_tolerance * static_cast<float>(1 << l),
         &pyramid[l - 1]);
  }
  const Level& base = pyramid[0];
  int filled = 0;
  for (int y = 0; y < depth->rows; ++y) {
    const uchar* f = fill.ptr<uchar>(y);
    const cv::Vec3f* c = base.colour.ptr<cv::Vec3f>(y);
    const float* d = base.depth.ptr<float>(y);
    const float* w = base.weight.ptr<float>(y);
    cv::Vec3b* oc = colour->ptr<cv::Vec3b>(y);
    float* od = depth->ptr<float>(y);
    for (int x = 0; x < depth->cols; ++x) {
      if (!f[x] || w[x] < 1e-3f) continue;
      const cv::Vec3f v = c[x] / w[x];
      oc[x] = cv::Vec3b(cv::saturate_cast<uchar>(v[0]),
                        cv::saturate_cast<uchar>(v[1]),
                        cv::saturate_cast<uchar>(v[2]));
      od[x] = d[x] / w[x];
      ++filled;
    }
  }
  return filled;
}

}  // namespace vantage

#include "pipeline/global/rotation_averaging.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <unordered_map>

namespace vantage {

namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

Eigen::Vector3d Log(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d Exp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-14) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// Union-find over node indices, for the spanning tree.
class DisjointSets {
 public:
  explicit DisjointSets(size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  size_t Find(size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  bool Join(size_t a, size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    parent_[std::max(a, b)] = std::min(a, b);
    return true;
  }

 private:
  std::vector<size_t> parent_;
};

// The graph in indices: nodes are the images in id order.
struct IndexedGraph {
  std::vector<ImageId> ids;
  std::unordered_map<ImageId, int> index;
  std::vector<std::pair<int, int>> ends;  // per edge
};

IndexedGraph IndexEdges(const std::vector<RelativeRotation>& edges) {
  IndexedGraph g;
  for (const RelativeRotation& e : edges) {
    g.ids.push_back(e.image1);
    g.ids.push_back(e.image2);
  }
  std::sort(g.ids.begin(), g.ids.end());
  g.ids.erase(std::unique(g.ids.begin(), g.ids.end()), g.ids.end());
  for (size_t i = 0; i < g.ids.size(); ++i) {
    g.index[g.ids[i]] = static_cast<int>(i);
  }
  for (const RelativeRotation& e : edges) {
    g.ends.emplace_back(g.index.at(e.image1), g.index.at(e.image2));
  }
  return g;
}

// Chains the relative rotations of the maximum spanning tree from the
// anchor; nodes outside the anchor's component stay unset (false).
std::vector<bool> SpanningTreeStart(const std::vector<RelativeRotation>& edges,
                                    const IndexedGraph& g, int anchor,
                                    std::vector<Eigen::Matrix3d>* rotations) {
  const size_t n = g.ids.size();
  std::vector<size_t> order(edges.size());
  std::iota(order.begin(), order.end(), 0);
  // Heaviest first; ties in input order, so the tree is deterministic.
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return edges[a].weight > edges[b].weight;
  });
  DisjointSets sets(n);
  std::vector<std::vector<size_t>> tree(n);  // edge indices per node
  for (size_t e : order) {
    const auto [i, j] = g.ends[e];
    if (sets.Join(i, j)) {
      tree[i].push_back(e);
      tree[j].push_back(e);
    }
  }
  rotations->assign(n, Eigen::Matrix3d::Identity());
  std::vector<bool> reached(n, false);
  std::queue<int> queue;
  reached[anchor] = true;
  queue.push(anchor);
  while (!queue.empty()) {
    const int node = queue.front();
    queue.pop();
    for (size_t e : tree[node]) {
      const auto [i, j] = g.ends[e];
      const int other = i == node ? j : i;
      if (reached[other]) continue;
      // R_j = R_ij R_i, and R_i = R_ij^T R_j.
      (*rotations)[other] =
          i == node ? Eigen::Matrix3d(edges[e].rotation * (*rotations)[node])
                    : Eigen::Matrix3d(edges[e].rotation.transpose() *
                                      (*rotations)[node]);
      reached[other] = true;
      queue.push(other);
    }
  }
  return reached;
}

// The robust kernels, as IRLS weights of a residual angle (radians).
enum class Kernel { kL1, kGemanMcClure };

double IrlsWeight(Kernel kernel, double r, double scale) {
  if (kernel == Kernel::kL1) {
    // 1/|r|, bounded where r vanishes (1e-3 deg: below any pair's noise).
    return 1.0 / std::max(r, 1e-3 / kDegPerRad);
  }
  const double s2 = scale * scale;
  const double d = s2 + r * r;
  return s2 / (d * d) * s2;  // normalised to 1 at r = 0
}

// Iterations of one kernel; returns how many ran.
int Refine(const std::vector<RelativeRotation>& edges, const IndexedGraph& g,
           const std::vector<bool>& active, int anchor, Kernel kernel,
           int max_iterations, const RotationAveragingOptions& options,
           std::vector<Eigen::Matrix3d>* rotations) {
  const size_t n = g.ids.size();
  // Unknown index per node: the active nodes but the anchor.
  std::vector<int> unknown(n, -1);
  int num_unknowns = 0;
  for (size_t i = 0; i < n; ++i) {
    if (active[i] && static_cast<int>(i) != anchor) unknown[i] = num_unknowns++;
  }
  if (num_unknowns == 0) return 0;
  std::vector<size_t> used;
  for (size_t e = 0; e < edges.size(); ++e) {
    if (active[g.ends[e].first] && active[g.ends[e].second]) used.push_back(e);
  }
  const double scale = options.irls_scale_deg / kDegPerRad;
  const double tolerance = options.tolerance_deg / kDegPerRad;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  bool analysed = false;
  int it = 0;
  for (; it < max_iterations; ++it) {
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(4 * used.size());
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(num_unknowns, 3);
    for (size_t e : used) {
      const auto [i, j] = g.ends[e];
      // Residual rotation R_j^T R_ij R_i: identity when consistent; the
      // update w (R <- R exp(w), world frame) must give w_j - w_i = b.
      const Eigen::Vector3d b = Log((*rotations)[j].transpose() *
                                    edges[e].rotation * (*rotations)[i]);
      const double w = IrlsWeight(kernel, b.norm(), scale);
      const int ui = unknown[i], uj = unknown[j];
      if (ui >= 0) {
        triplets.emplace_back(ui, ui, w);
        rhs.row(ui) -= w * b.transpose();
      }
      if (uj >= 0) {
        triplets.emplace_back(uj, uj, w);
        rhs.row(uj) += w * b.transpose();
      }
      if (ui >= 0 && uj >= 0) {
        triplets.emplace_back(ui, uj, -w);
        triplets.emplace_back(uj, ui, -w);
      }
    }
    Eigen::SparseMatrix<double> laplacian(num_unknowns, num_unknowns);
    laplacian.setFromTriplets(triplets.begin(), triplets.end());
    if (!analysed) {
      solver.analyzePattern(laplacian);
      analysed = true;
    }
    solver.factorize(laplacian);
    if (solver.info() != Eigen::Success) break;
    const Eigen::MatrixXd update = solver.solve(rhs);
    double largest = 0;
    for (size_t i = 0; i < n; ++i) {
      if (unknown[i] < 0) continue;
      const Eigen::Vector3d w = update.row(unknown[i]).transpose();
      (*rotations)[i] = (*rotations)[i] * Exp(w);
      largest = std::max(largest, w.norm());
    }
    if (largest < tolerance) {
      ++it;
      break;
    }
  }
  return it;
}

// Local minima: a camera the tree started far off (through a wrong pair)
// can stay there, each of its right pairs pulling it by less than the
// kernel lets through. Such a camera disagrees with most of its pairs. For
// each camera, every pair proposes a rotation (its neighbour's, carried
// across the pair); the proposal that most other proposals agree with
// (within the kernel's scale) replaces the estimate if more pairs agree
// with it than with the estimate. Returns how many cameras moved.
size_t RepairByConsensus(const std::vector<RelativeRotation>& edges,
                         const IndexedGraph& g, const std::vector<bool>& active,
                         int anchor, double scale_deg,
                         std::vector<Eigen::Matrix3d>* rotations) {
  const size_t n = g.ids.size();
  std::vector<std::vector<size_t>> incident(n);
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [i, j] = g.ends[e];
    if (!active[i] || !active[j]) continue;
    incident[i].push_back(e);
    incident[j].push_back(e);
  }
  size_t moved = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!active[i] || static_cast<int>(i) == anchor || incident[i].size() < 3) {
      continue;
    }
    std::vector<Eigen::Matrix3d> proposals;
    for (size_t e : incident[i]) {
      const auto [a, b] = g.ends[e];
      // R_b = R_ab R_a: from b's side R_a = R_ab^T R_b, from a's R_b = R_ab
      // R_a.
      proposals.push_back(
          static_cast<int>(i) == a
              ? Eigen::Matrix3d(edges[e].rotation.transpose() * (*rotations)[b])
              : Eigen::Matrix3d(edges[e].rotation * (*rotations)[a]));
    }
    auto support = [&](const Eigen::Matrix3d& r) {
      size_t count = 0;
      for (const Eigen::Matrix3d& p : proposals) {
        count += RotationAngleDeg(p.transpose() * r) <= scale_deg;
      }
      return count;
    };
    const size_t current = support((*rotations)[i]);
    size_t best = current;
    int best_index = -1;
    for (size_t k = 0; k < proposals.size(); ++k) {
      const size_t s = support(proposals[k]);
      if (s > best) {
        best = s;
        best_index = static_cast<int>(k);
      }
    }
    if (best_index >= 0) {
      (*rotations)[i] = proposals[best_index];
      ++moved;
    }
  }
  return moved;
}

}  // namespace

std::string RotationAveragingOptions::Check() const {
  if (max_l1_iterations < 0 || max_irls_iterations < 0) {
    return "rotation averaging: iterations must be >= 0";
  }
  if (!(irls_scale_deg > 0)) return "rotation averaging: scale must be > 0";
  if (!(tolerance_deg > 0)) return "rotation averaging: tolerance must be > 0";
  return "";
}

double RotationAngleDeg(const Eigen::Matrix3d& rotation) {
  const double c = std::clamp((rotation.trace() - 1) / 2, -1.0, 1.0);
  return std::acos(c) * kDegPerRad;
}

RotationAveragingResult AverageRotations(
    const std::vector<RelativeRotation>& edges,
    const RotationAveragingOptions& options) {
  RotationAveragingResult result;
  result.residual_deg.assign(edges.size(), -1);
  if (edges.empty()) return result;
  const IndexedGraph g = IndexEdges(edges);
  // The anchor: the image with the most summed weight (most evidence).
  std::vector<double> strength(g.ids.size(), 0);
  for (size_t e = 0; e < edges.size(); ++e) {
    strength[g.ends[e].first] += edges[e].weight;
    strength[g.ends[e].second] += edges[e].weight;
  }
  const int anchor = static_cast<int>(
      std::max_element(strength.begin(), strength.end()) - strength.begin());
  std::vector<Eigen::Matrix3d> rotations;
  const std::vector<bool> active =
      SpanningTreeStart(edges, g, anchor, &rotations);
  result.l1_iterations = Refine(edges, g, active, anchor, Kernel::kL1,
                                options.max_l1_iterations, options, &rotations);
  result.irls_iterations =
      Refine(edges, g, active, anchor, Kernel::kGemanMcClure,
             options.max_irls_iterations, options, &rotations);
  for (int round = 0; round < options.max_repair_rounds; ++round) {
    const size_t moved = RepairByConsensus(edges, g, active, anchor,
                                           options.irls_scale_deg, &rotations);
    result.repaired += moved;
    if (moved == 0) break;
    result.l1_iterations +=
        Refine(edges, g, active, anchor, Kernel::kL1, options.max_l1_iterations,
               options, &rotations);
    result.irls_iterations +=
        Refine(edges, g, active, anchor, Kernel::kGemanMcClure,
               options.max_irls_iterations, options, &rotations);
  }
  result.anchor = g.ids[anchor];
  for (size_t i = 0; i < g.ids.size(); ++i) {
    if (active[i]) result.rotations[g.ids[i]] = rotations[i];
  }
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [i, j] = g.ends[e];
    if (!active[i] || !active[j]) continue;
    result.residual_deg[e] = RotationAngleDeg(rotations[j].transpose() *
                                              edges[e].rotation * rotations[i]);
  }
  return result;
}

}  // namespace vantage

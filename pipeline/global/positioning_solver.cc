// Levenberg-Marquardt for global positioning, with the problem's structure
// used directly: per ray one scale, per track one point, per image one
// centre. The scales are eliminated ray by ray (one division each), then
// each point (one 3x3 inverse), leaving the reduced camera system, whose
// blocks couple the images that see a common track: the same Schur
// elimination as bundle adjustment (README "The maths"), one level deeper.
// Huber by iteratively reweighted least squares (weights rho'(|r|^2)).
#include "pipeline/global/positioning_solver.h"

#include "pipeline/base/parallel_for.h"
#include "pipeline/global/camera_blocks.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>

namespace vantage {

namespace {

using internal::CameraBlocks;

constexpr double kMinScale = 1e-5;  // a ray cannot point away from its point

// The reduced camera system is factored dense when at least this share of
// its blocks is nonzero (images that all see one object): the sparse
// factor is then nearly full and the simplicial factorisation does the
// dense work entry by entry. The bundle adjuster's crossover
// (kDenseMinBlockFill, ba/problem/bundle_adjustment_options.h; repeated
// here, as this room sits below ba/). Measured on bonsai (292 images,
// 876 columns): 1.3 s of 2.5 s of positioning went to the sparse
// factorisations.
constexpr double kDenseAboveBlockFill = 0.30;
// ... up to this many columns (1,000 images): the dense S and its factor,
// 2 n^2 doubles, take 144 MB here.
constexpr size_t kDenseMaxColumns = 3000;

// Huber's rho(|r|^2) and its derivative, the IRLS weight.
double HuberCost(double norm, double delta) {
  return norm <= delta ? norm * norm : 2 * delta * norm - delta * delta;
}
double HuberWeight(double norm, double delta) {
  return norm <= delta ? 1.0 : delta / norm;
}

class PositioningProblem {
 public:
  PositioningProblem(size_t num_cameras, size_t num_points,
                     const std::vector<PositioningObservation>& rays,
                     const std::vector<CameraDirection>& directions,
                     const GlobalPositioningOptions& options)
      : rays_(rays),
        directions_(directions),
        options_(options),
        rays_of_point_(num_points),
        blocks_((Group(rays, num_points, &rays_of_point_), num_cameras),
                rays_of_point_, rays, directions) {
    num_cameras_ = num_cameras;
    direction_scales_.assign(directions.size(), 1.0);
    for (const CameraDirection& d : directions) {
      direction_block_.push_back(blocks_.Index(std::max(d.observer, d.target),
                                               std::min(d.observer, d.target)));
    }
    threads_ = std::max(1, options.threads);
    dense_ = 3 * num_cameras <= kDenseMaxColumns &&
             blocks_.Fill() >= kDenseAboveBlockFill;
    // Per ray pair of each point, its camera block, found once.
    pair_block_.resize(num_points);
    point_cameras_.assign(num_points, {UINT32_MAX, 0});
    std::vector<size_t> row_work(num_cameras, 0);
    for (size_t p = 0; p < num_points; ++p) {
      const std::vector<size_t>& list = rays_of_point_[p];
      for (size_t k : list) {
        point_cameras_[p].first =
            std::min(point_cameras_[p].first, rays[k].camera);
        point_cameras_[p].second =
            std::max(point_cameras_[p].second, rays[k].camera);
      }
      for (size_t a = 0; a < list.size(); ++a) {
        for (size_t b = 0; b <= a; ++b) {
          uint32_t i = rays[list[a]].camera, j = rays[list[b]].camera;
          if (i < j) std::swap(i, j);
          pair_block_[p].push_back(blocks_.Index(i, j));
          ++row_work[i];
        }
      }
    }
    // A pair belongs to its larger camera index, so equal counts of rows
    // would give the last slice most of the work.
    slice_start_ = internal::EqualWorkSlices(row_work, threads_);
  }

  // Solves in place from the given start.
  void Solve(std::vector<Eigen::Vector3d>* centers,
             std::vector<Eigen::Vector3d>* points, std::vector<double>* scales,
             GlobalPositioningResult* result) {
    double cost = Cost(*centers, *points, *scales, direction_scales_);
    result->initial_cost = cost;
    // The trust-region rule of Ceres' Levenberg-Marquardt (as the native
    // bundle adjuster's): lambda = 1 / radius; a step is taken when the
    // gain ratio exceeds 1e-3, and then lambda *= max(1/3, 1 - (2 rho -
    // 1)^3); a rejected step multiplies it by 2, then 4, 8, ...
    double lambda = 1e-4;
    double reject_factor = 2;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
    bool analysed = false;
    int iteration = 0;
    std::string why = "maximum iterations reached";
    bool converged = false;
    for (; iteration < options_.max_iterations && !converged; ++iteration) {
      Linearise(*centers, *points, *scales);
      bool accepted = false;
      while (!accepted && lambda <= 1e16) {
        std::vector<Eigen::Vector3d>& dc = step_c_;
        std::vector<Eigen::Vector3d>& dx = step_x_;
        std::vector<double>& ds = step_s_;
        std::vector<double>& dd = step_d_;
        if (!Step(lambda, &solver, &analysed, &dc, &dx, &ds, &dd)) {
          lambda *= reject_factor;
          reject_factor *= 2;
          continue;
        }
        // The candidate along the step projected onto the bounds (scales
        // >= kMinScale), backtracked while the cost falls short of
        // Armijo's decrease: what Ceres does for a problem with bounds
        // (Coleman & Li's projected line search). Without it a step that
        // pushes a few scales through zero overshoots and is rejected, and
        // the damping climbs until progress stalls (measured on long
        // chains of images: README "Mappers").
        const double slope = -DirectionalDecrease(dc, dx, ds, dd);
        std::vector<Eigen::Vector3d>& c = candidate_c_;
        std::vector<Eigen::Vector3d>& x = candidate_x_;
        std::vector<double>& s = candidate_s_;
        std::vector<double>& sd = candidate_d_;
        double new_cost = 0;
        for (double t = 1; t > 1e-6; t *= 0.5) {
          Candidate(*centers, *points, *scales, dc, dx, ds, dd, t, &c, &x, &s,
                    &sd);
          new_cost = Cost(c, x, s, sd);
          if (new_cost <= cost + 1e-4 * t * slope) break;
        }
        const double predicted = ModelDecrease(dc, dx, ds, dd);
        const double gain = predicted > 0 ? (cost - new_cost) / predicted : -1;
        if (gain > 1e-3 && new_cost < cost) {
          const double decrease = (cost - new_cost) / cost;
          centers->swap(c);
          points->swap(x);
          scales->swap(s);
          direction_scales_.swap(sd);
          cost = new_cost;
          const double t = 2 * gain - 1;
          // Floor: the scale of the layout stays free (a null direction
          // of S), which the damping must keep solvable.
          lambda = std::max(1e-6, lambda * std::max(1.0 / 3, 1 - t * t * t));
          reject_factor = 2;
          accepted = true;
          if (decrease < options_.function_tolerance) {
            why = "function tolerance reached";
            converged = true;
          }
        } else {
          lambda *= reject_factor;
          reject_factor *= 2;
        }
      }
      if (!accepted) {
        why = "no step decreases the cost";
        break;
      }
    }
    result->iterations = iteration;
    result->final_cost = cost;
    result->usable = std::isfinite(cost);
    result->message = why;
  }

 private:
  static int Group(const std::vector<PositioningObservation>& rays,
                   size_t num_points, std::vector<std::vector<size_t>>* out) {
    out->assign(num_points, {});
    for (size_t k = 0; k < rays.size(); ++k) (*out)[rays[k].point].push_back(k);
    return 0;
  }

  // sum f(k) over [0, n) in fixed chunks, each chunk on whichever
  // thread, the chunks' sums added in order: the same bits on any thread
  // count.
  template <class F>
  double ChunkedSum(size_t n, const F& f) const {
    constexpr size_t kChunk = 1 << 14;
    const size_t chunks = (n + kChunk - 1) / kChunk;
    std::vector<double> partial(chunks, 0);
    ParallelFor(chunks, ThreadsFor(threads_, chunks), [&](size_t chunk) {
      double total = 0;
      const size_t end = std::min(n, (chunk + 1) * kChunk);
      for (size_t k = chunk * kChunk; k < end; ++k) total += f(k);
      partial[chunk] = total;
    });
    double total = 0;
    for (double value : partial) total += value;
    return total;
  }

  double Cost(const std::vector<Eigen::Vector3d>& c,
              const std::vector<Eigen::Vector3d>& x,
              const std::vector<double>& s,
              const std::vector<double>& sd) const {
    const double delta = options_.loss_scale;
    const double directions = ChunkedSum(directions_.size(), [&](size_t k) {
      const CameraDirection& d = directions_[k];
      const Eigen::Vector3d r =
          d.weight * (d.direction - sd[k] * (c[d.target] - c[d.observer]));
      return HuberCost(r.norm(), delta);
    });
    const double rays = ChunkedSum(rays_.size(), [&](size_t k) {
      const PositioningObservation& o = rays_[k];
      const Eigen::Vector3d r =
          o.weight * (o.direction - s[k] * (x[o.point] - c[o.camera]));
      return HuberCost(r.norm(), delta);
    });
    return 0.5 * (directions + rays);
  }

  // The point x + t delta with the scales projected onto their bound.
  void Candidate(const std::vector<Eigen::Vector3d>& c0,
                 const std::vector<Eigen::Vector3d>& x0,
                 const std::vector<double>& s0,
                 const std::vector<Eigen::Vector3d>& dc,
                 const std::vector<Eigen::Vector3d>& dx,
                 const std::vector<double>& ds, const std::vector<double>& dd,
                 double t, std::vector<Eigen::Vector3d>* c,
                 std::vector<Eigen::Vector3d>* x, std::vector<double>* s,
                 std::vector<double>* sd) const {
    c->resize(c0.size());
    x->resize(x0.size());
    s->resize(s0.size());
    sd->resize(direction_scales_.size());
    for (size_t i = 0; i < c->size(); ++i) (*c)[i] = c0[i] + t * dc[i];
    ParallelForSlices(x->size(), threads_, [&](size_t begin, size_t end) {
      for (size_t p = begin; p < end; ++p) (*x)[p] = x0[p] + t * dx[p];
    });
    ParallelForSlices(s->size(), threads_, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) {
        (*s)[k] = std::max(kMinScale, s0[k] + t * ds[k]);
      }
    });
    for (size_t k = 0; k < sd->size(); ++k) {
      (*sd)[k] = std::max(kMinScale, direction_scales_[k] + t * dd[k]);
    }
  }

  // sum f(linearisation, J delta) over every residual (camera directions,
  // then rays), J delta the linearised change of the residual along a
  // step.
  template <class F>
  double SumOverSteps(const std::vector<Eigen::Vector3d>& dc,
                      const std::vector<Eigen::Vector3d>& dx,
                      const std::vector<double>& ds,
                      const std::vector<double>& dd, const F& f) const {
    const double directions = ChunkedSum(directions_.size(), [&](size_t k) {
      const CameraDirection& d = directions_[k];
      const Ray& l = direction_lin_[k];
      return f(l, Eigen::Vector3d(l.a * (dc[d.observer] - dc[d.target]) -
                                  d.weight * l.v * dd[k]));
    });
    const double rays = ChunkedSum(rays_.size(), [&](size_t k) {
      const PositioningObservation& o = rays_[k];
      const Ray& l = lin_[k];
      return f(l, Eigen::Vector3d(l.a * (dc[o.camera] - dx[o.point]) -
                                  o.weight * l.v * ds[k]));
    });
    return directions + rays;
  }

  // -g.delta, the first-order decrease along a step (g the IRLS-weighted
  // gradient): -sum W r.(J delta).
  double DirectionalDecrease(const std::vector<Eigen::Vector3d>& dc,
                             const std::vector<Eigen::Vector3d>& dx,
                             const std::vector<double>& ds,
                             const std::vector<double>& dd) const {
    return -SumOverSteps(dc, dx, ds, dd,
                         [](const Ray& l, const Eigen::Vector3d& step) {
                           return l.irls * l.r.dot(step);
                         });
  }

  // The decrease the linearised (IRLS-weighted) model predicts for a step:
  // 1/2 sum W (|r|^2 - |r + J delta|^2).
  double ModelDecrease(const std::vector<Eigen::Vector3d>& dc,
                       const std::vector<Eigen::Vector3d>& dx,
                       const std::vector<double>& ds,
                       const std::vector<double>& dd) const {
    return 0.5 * SumOverSteps(dc, dx, ds, dd,
                              [](const Ray& l, const Eigen::Vector3d& step) {
                                return l.irls * (l.r.squaredNorm() -
                                                 (l.r + step).squaredNorm());
                              });
  }

  // Per ray, the weighted residual and the Jacobian's pieces at x.
  void Linearise(const std::vector<Eigen::Vector3d>& c,
                 const std::vector<Eigen::Vector3d>& x,
                 const std::vector<double>& s) {
    direction_lin_.resize(directions_.size());
    for (size_t k = 0; k < directions_.size(); ++k) {
      const CameraDirection& d = directions_[k];
      Ray& l = direction_lin_[k];
      l.v = c[d.target] - c[d.observer];
      l.r = d.weight * (d.direction - direction_scales_[k] * l.v);
      l.irls = HuberWeight(l.r.norm(), options_.loss_scale);
      l.a = d.weight * direction_scales_[k];  // dr/dc_observer = a I
    }
    lin_.resize(rays_.size());
    ParallelForSlices(rays_.size(), threads_, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) {
        const PositioningObservation& o = rays_[k];
        Ray& l = lin_[k];
        l.v = x[o.point] - c[o.camera];
        l.r = o.weight * (o.direction - s[k] * l.v);
        l.irls = HuberWeight(l.r.norm(), options_.loss_scale);
        l.a = o.weight * s[k];  // dr/dc = a I, dr/dX = -a I
        // dr/ds = -w v
      }
    });
  }

  // The damped Gauss-Newton step by elimination of scales, then points.
  //
  // On `threads` threads with the same bits on any count: the points are
  // eliminated in parallel (each writes its own rays' and its own values),
  // then the reduced camera system is summed by block rows, each row owned
  // by one slice of cameras, which visits the points in order; so every
  // block receives its terms in the same order whatever the slices.
  bool Step(double lambda,
            Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>* solver,
            bool* analysed, std::vector<Eigen::Vector3d>* dc,
            std::vector<Eigen::Vector3d>* dx, std::vector<double>* ds,
            std::vector<double>* dd) {
    const size_t np = rays_of_point_.size();
    // Damping as Ceres' Levenberg-Marquardt with Jacobi scaling (README
    // "The maths"): lambda times the coordinate's diagonal |column|^2, that
    // diagonal floored at 1e-6 in the Jacobi-scaled coordinates (column
    // over 1 + |column|), so that a coordinate with no column still takes
    // a damped step. Proportional to the diagonal, it does not depend on
    // the layout's scale: a layout that grows or shrinks while it unfolds
    // (the scales shrink or grow with it) is damped alike.
    auto damping = [lambda](double column_sq) {
      const double d = 1 + std::sqrt(column_sq);
      return lambda * std::max(column_sq, 1e-6 * d * d);
    };
    std::vector<double> camera_column_sq(num_cameras_, 0);
    for (size_t k = 0; k < rays_.size(); ++k) {
      camera_column_sq[rays_[k].camera] += lin_[k].irls * lin_[k].a * lin_[k].a;
    }
    for (size_t k = 0; k < directions_.size(); ++k) {
      const Ray& l = direction_lin_[k];
      const double a2 = l.irls * l.a * l.a;
      camera_column_sq[directions_[k].observer] += a2;
      camera_column_sq[directions_[k].target] += a2;
    }
    blocks_.Zero();
    std::vector<Eigen::Vector3d> bc(num_cameras_, Eigen::Vector3d::Zero());
    // The camera directions: r = w (d - s (c_t - c_o)), so dr/dc_o = a I,
    // dr/dc_t = -a I, dr/ds = -w v; the scale eliminated as a ray's.
    const size_t nd = directions_.size();
    std::vector<double> d_inv(nd), d_bs(nd);
    std::vector<Eigen::Vector3d> d_ho(nd), d_ht(nd);
    for (size_t k = 0; k < nd; ++k) {
      const CameraDirection& d = directions_[k];
      const Ray& l = direction_lin_[k];
      const double w = l.irls;
      const double a2 = w * l.a * l.a;
      const Eigen::Vector3d wv = d.weight * l.v;
      const double hss_plain = w * wv.squaredNorm();
      d_inv[k] = 1.0 / (hss_plain + damping(hss_plain));
      d_ho[k] = -w * l.a * wv;  // J_o^T W J_s
      d_ht[k] = w * l.a * wv;   // J_t^T W J_s
      d_bs[k] = w * wv.dot(l.r);
      const uint32_t o = d.observer, t = d.target;
      blocks_.Block(blocks_.DiagonalIndex(o)) +=
          a2 * Eigen::Matrix3d::Identity() -
          d_ho[k] * d_ho[k].transpose() * d_inv[k];
      blocks_.Block(blocks_.DiagonalIndex(t)) +=
          a2 * Eigen::Matrix3d::Identity() -
          d_ht[k] * d_ht[k].transpose() * d_inv[k];
      // Block (o, t) of S: J_o^T W J_t = -a^2 I, minus the scale's share.
      const Eigen::Matrix3d ot = -a2 * Eigen::Matrix3d::Identity() -
                                 d_ho[k] * d_ht[k].transpose() * d_inv[k];
      Eigen::Matrix3d& block = blocks_.Block(direction_block_[k]);
      if (o > t) {
        block += ot;
      } else {
        block += ot.transpose();
      }
      bc[o] += -w * l.a * l.r - d_ho[k] * d_inv[k] * d_bs[k];
      bc[t] += w * l.a * l.r - d_ht[k] * d_inv[k] * d_bs[k];
    }
    EliminatePoints(damping);
    SumCameraSystem(&bc);
    for (uint32_t i = 0; i < num_cameras_; ++i) {
      blocks_.Block(blocks_.DiagonalIndex(i)) +=
          damping(camera_column_sq[i]) * Eigen::Matrix3d::Identity();
    }
    Eigen::VectorXd rhs(3 * num_cameras_);
    for (size_t i = 0; i < num_cameras_; ++i) rhs.segment<3>(3 * i) = bc[i];
    Eigen::VectorXd delta;
    if (dense_) {
      dense_solver_.compute(blocks_.DenseLower());
      if (dense_solver_.info() != Eigen::Success) return false;
      delta = dense_solver_.solve(rhs);
    } else {
      const Eigen::SparseMatrix<double> s = blocks_.Matrix();
      if (!*analysed) {
        solver->analyzePattern(s);
        *analysed = true;
      }
      solver->factorize(s);
      if (solver->info() != Eigen::Success) return false;
      delta = solver->solve(rhs);
    }
    if (!delta.allFinite()) return false;
    dc->resize(num_cameras_);
    for (size_t i = 0; i < num_cameras_; ++i)
      (*dc)[i] = delta.segment<3>(3 * i);
    dx->resize(np);
    ds->resize(rays_.size());
    ParallelForSlices(np, threads_, [&](size_t begin, size_t end) {
      for (size_t p = begin; p < end; ++p) {
        Eigen::Vector3d b = bx_[p];
        for (size_t k : rays_of_point_[p]) {
          b -= E(k).transpose() * (*dc)[rays_[k].camera];
        }
        (*dx)[p] = p_inv_[p] * b;
        for (size_t k : rays_of_point_[p]) {
          (*ds)[k] =
              inv_ss_[k] * (b_s_[k] - h_cs_[k].dot((*dc)[rays_[k].camera]) -
                            h_xs_[k].dot((*dx)[p]));
        }
      }
    });
    dd->resize(nd);
    for (size_t k = 0; k < nd; ++k) {
      (*dd)[k] =
          d_inv[k] * (d_bs[k] - d_ho[k].dot((*dc)[directions_[k].observer]) -
                      d_ht[k].dot((*dc)[directions_[k].target]));
    }
    return true;
  }

  // Per ray, its scale eliminated: E (the camera-point block, a I minus a
  // rank-one term) and what the back-substitution needs; per point, the
  // damped 3x3 block's inverse P^-1, its right-hand side, and per ray E
  // P^-1 and E P^-1 b. Each point writes only its own rays' values.
  template <class Damping>
  void EliminatePoints(const Damping& damping) {
    const size_t np = rays_of_point_.size();
    const size_t nr = rays_.size();
    inv_ss_.resize(nr);
    h_cs_.resize(nr);
    h_xs_.resize(nr);
    b_s_.resize(nr);
    p_inv_.resize(np);
    bx_.resize(np);
    ParallelForSlices(np, threads_, [&](size_t begin, size_t end) {
      for (size_t p = begin; p < end; ++p) {
        double point_column_sq = 0;
        for (size_t k : rays_of_point_[p]) {
          point_column_sq += lin_[k].irls * lin_[k].a * lin_[k].a;
        }
        Eigen::Matrix3d pxx =
            damping(point_column_sq) * Eigen::Matrix3d::Identity();
        Eigen::Vector3d b = Eigen::Vector3d::Zero();
        for (size_t k : rays_of_point_[p]) {
          const PositioningObservation& o = rays_[k];
          const Ray& l = lin_[k];
          const double w = l.irls;
          const double a2 = w * l.a * l.a;
          const Eigen::Vector3d wv = o.weight * l.v;  // -dr/ds
          // Scale block, damped, and its couplings (J_c^T J_s = -a w v,
          // J_X^T J_s = a w v, with the IRLS weight).
          const double hss_plain = w * wv.squaredNorm();
          const double hss = hss_plain + damping(hss_plain);
          h_cs_[k] = -w * l.a * wv;
          h_xs_[k] = w * l.a * wv;
          inv_ss_[k] = 1.0 / hss;
          b_s_[k] = w * wv.dot(l.r);  // -g_s = -J_s^T W r = w (w v).r
          pxx += a2 * Eigen::Matrix3d::Identity() -
                 h_xs_[k] * h_xs_[k].transpose() * inv_ss_[k];
          b += w * l.a * l.r - h_xs_[k] * inv_ss_[k] * b_s_[k];
        }
        Eigen::LDLT<Eigen::Matrix3d> ldlt(pxx);
        p_inv_[p] = ldlt.solve(Eigen::Matrix3d::Identity());
        bx_[p] = b;
      }
    });
  }

  // The camera-point coupling of ray k after its scale's elimination:
  // J_c^T J_X = -a^2 I, minus the scale's share. Formed where it is used
  // rather than stored: reading 9 values a ray from memory costs more than
  // the few products.
  Eigen::Matrix3d E(size_t k) const {
    const Ray& l = lin_[k];
    const double a2 = l.irls * l.a * l.a;
    return -a2 * Eigen::Matrix3d::Identity() -
           h_cs_[k] * h_xs_[k].transpose() * inv_ss_[k];
  }

  // S += the rays' camera diagonals - sum E P^-1 E^T over each point's
  // ray pairs; b_c += the rays' terms - E P^-1 b_x. Block (i, j), i >= j,
  // and b_i belong to the slice of cameras holding i; a slice skips the
  // points whose cameras all lie outside it.
  void SumCameraSystem(std::vector<Eigen::Vector3d>* bc_out) {
    std::vector<Eigen::Vector3d>& bc = *bc_out;
    const size_t np = rays_of_point_.size();
    ParallelFor(threads_, threads_, [&](size_t slice) {
      const size_t lo = slice_start_[slice], hi = slice_start_[slice + 1];
      auto mine = [lo, hi](uint32_t camera) {
        return camera >= lo && camera < hi;
      };
      std::vector<Eigen::Matrix3d> e, ep;  // per ray of the point
      for (size_t p = 0; p < np; ++p) {
        const std::vector<size_t>& list = rays_of_point_[p];
        if (point_cameras_[p].second < lo || point_cameras_[p].first >= hi) {
          continue;
        }
        e.resize(list.size());
        ep.resize(list.size());
        for (size_t a = 0; a < list.size(); ++a) {
          e[a] = E(list[a]);
          ep[a] = e[a] * p_inv_[p];
        }
        for (size_t k : list) {
          const uint32_t camera = rays_[k].camera;
          if (!mine(camera)) continue;
          const Ray& l = lin_[k];
          const double a2 = l.irls * l.a * l.a;
          // Camera diagonal: a^2 I damped, minus the scale's share.
          blocks_.Block(blocks_.DiagonalIndex(camera)) +=
              a2 * Eigen::Matrix3d::Identity() -
              h_cs_[k] * h_cs_[k].transpose() * inv_ss_[k];
          bc[camera] += -l.irls * l.a * l.r - h_cs_[k] * inv_ss_[k] * b_s_[k];
        }
        for (size_t a = 0; a < list.size(); ++a) {
          const uint32_t camera = rays_[list[a]].camera;
          if (mine(camera)) bc[camera] -= ep[a] * bx_[p];
        }
        size_t pair = 0;
        for (size_t a = 0; a < list.size(); ++a) {
          for (size_t c2 = 0; c2 <= a; ++c2, ++pair) {
            const uint32_t i = rays_[list[a]].camera;
            const uint32_t j = rays_[list[c2]].camera;
            if (!mine(std::max(i, j))) continue;
            Eigen::Matrix3d& block = blocks_.Block(pair_block_[p][pair]);
            if (i >= j) {
              // (i == j: one camera, two rays; only a == c2 here, one ray
              // per image.)
              block -= ep[a] * e[c2].transpose();
            } else {
              block -= (ep[a] * e[c2].transpose()).transpose();
            }
          }
        }
      }
    });
  }

  struct Ray {
    Eigen::Vector3d v;  // X - c
    Eigen::Vector3d r;  // weighted residual
    double irls = 1;    // Huber weight
    double a = 0;       // weight * scale
  };

  const std::vector<PositioningObservation>& rays_;
  const std::vector<CameraDirection>& directions_;
  const GlobalPositioningOptions& options_;
  std::vector<std::vector<size_t>> rays_of_point_;
  CameraBlocks blocks_;
  size_t num_cameras_ = 0;
  std::vector<std::vector<size_t>> pair_block_;
  std::vector<Ray> lin_;
  std::vector<double> direction_scales_;  // one per camera direction
  std::vector<size_t> direction_block_;   // its block (o, t) of S
  std::vector<Ray> direction_lin_;
  int threads_ = 1;
  bool dense_ = false;  // S factored dense (see kDenseAboveBlockFill)
  Eigen::LLT<Eigen::MatrixXd> dense_solver_;
  // Per point, the smallest and largest camera index of its rays.
  std::vector<std::pair<uint32_t, uint32_t>> point_cameras_;
  // Slice t of the block rows is [slice_start_[t], slice_start_[t + 1]).
  std::vector<uint32_t> slice_start_;
  // The elimination's values, kept between steps (their allocation and
  // first touch cost as much as the arithmetic on large problems).
  std::vector<Eigen::Matrix3d> p_inv_;
  std::vector<Eigen::Vector3d> h_cs_, h_xs_, bx_;
  std::vector<double> inv_ss_, b_s_;
  // The step and the candidate state, kept between iterations likewise.
  std::vector<Eigen::Vector3d> step_c_, step_x_, candidate_c_, candidate_x_;
  std::vector<double> step_s_, step_d_, candidate_s_, candidate_d_;
};

}  // namespace

void SolvePositioning(const std::vector<PositioningObservation>& rays,
                      const std::vector<CameraDirection>& camera_directions,
                      const GlobalPositioningOptions& options,
                      std::vector<Eigen::Vector3d>* centers,
                      std::vector<Eigen::Vector3d>* points,
                      std::vector<double>* scales,
                      GlobalPositioningResult* result) {
  PositioningProblem problem(centers->size(), points->size(), rays,
                             camera_directions, options);
  problem.Solve(centers, points, scales, result);
}

}  // namespace vantage

#include "ba/native/schur_system.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "ba/native/observation_jacobian.h"

namespace vantage::internal {

namespace {
using Eigen::Map;
}  // namespace

SchurSystem::SchurSystem(const NativeProblem* problem)
    : problem_(problem),
      pattern_(*problem),
      schedule_(*problem, pattern_),
      former_(*problem, pattern_, schedule_) {
  const NativeProblem& p = *problem_;
  const int num_points = p.num_points();
  v_.assign(9 * num_points, 0.0);
  v_inv_.assign(9 * num_points, 0.0);
  gp_.assign(3 * num_points, 0.0);
  diag_p_.assign(3 * num_points, 0.0);
  gc_.assign(p.reduced_size(), 0.0);
  diag_c_.assign(p.reduced_size(), 0.0);
  rhs_.assign(p.reduced_size(), 0.0);
  p_.assign(kPValues * p.num_observations(), 0.0);
  chunk_sum_.assign(p.num_point_chunks(), 0.0);
  chunk_max_.assign(p.num_point_chunks(), 0.0);
  chunk_sum2_.assign(p.num_point_chunks(), 0.0);
}

double SchurSystem::camera_gradient_max() const {
  double max_abs = 0;
  for (double g : gc_) max_abs = std::max(max_abs, std::abs(g));
  return max_abs;
}

void SchurSystem::ComputePointGradient(int c) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  double chunk_max = 0;
  for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
    if (!p.point_variable(i)) continue;
    Mat33 v = Mat33::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int64_t x = p.point_begin(i); x < p.point_begin(i + 1); ++x) {
      const double* val = p.values(obs[x]);
      const Map<const Mat23> jp(PointJacobian(val, obs[x]));
      const Map<const Eigen::Vector2d> r(val);
      v.noalias() += jp.transpose() * jp;
      g.noalias() += jp.transpose() * r;
    }
    Map<Mat33>{&v_[9 * i]} = v;
    Map<Eigen::Vector3d>{&gp_[3 * i]} = g;
    Map<Eigen::Vector3d>{&diag_p_[3 * i]} = v.diagonal();
    chunk_max = std::max(chunk_max, g.cwiseAbs().maxCoeff());
  }
  chunk_max_[c] = chunk_max;
}

double SchurSystem::PointGradientMax() {
  camera_gradient_stale_ = true;
  double max_abs = 0;
  for (double m : chunk_max_) max_abs = std::max(max_abs, m);
  return max_abs;
}

double SchurSystem::ComputeGradient(ThreadPool& pool) {
  pool.ParallelFor(problem_->num_point_chunks(), [&](int64_t c) {
    ComputePointGradient(static_cast<int>(c));
  });
  return PointGradientMax();
}

bool SchurSystem::Eliminate(const double* dp,
                            const CameraDamping& camera_damping, bool form_s,
                            ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  // Points: (V + Dp)^-1, then J_p (V + Dp)^-1 and its product with gp.
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
    bool ok = true;
    for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
      if (!p.point_variable(i)) continue;
      Mat33 v = Map<const Mat33>(&v_[9 * i]);
      v.diagonal() += Map<const Eigen::Vector3d>(dp + 3 * i);
      Mat33 inv;
      bool invertible = false;
      double det;
      v.computeInverseAndDetWithCheck(inv, det, invertible, 0.0);
      if (!invertible || !std::isfinite(det) || det <= 0) ok = false;
      Map<Mat33>{&v_inv_[9 * i]} = inv;
      const Map<const Eigen::Vector3d> g(&gp_[3 * i]);
      for (int64_t x = p.point_begin(i); x < p.point_begin(i + 1); ++x) {
        const Map<const Mat23> jp(PointJacobian(p.values(obs[x]), obs[x]));
        Map<Mat23> px(&p_[kPValues * x]);
        px.noalias() = jp * inv;
        Map<Eigen::Vector2d>{&p_[kPValues * x + kQOffset]}.noalias() = px * g;
      }
    }
    chunk_sum_[c] = ok ? 1.0 : 0.0;
  });
  for (int c = 0; c < p.num_point_chunks(); ++c) {
    if (chunk_sum_[c] == 0.0) return false;
  }

  // The cameras: S (or its diagonal blocks) and the right-hand side, with
  // the camera gradient if the last evaluation left it to this pass.
  if (form_s && values_.size() != static_cast<size_t>(pattern_.num_values())) {
    values_.assign(pattern_.num_values(), 0.0);
  }
  if (!form_s && diag_values_.empty()) {
    diag_values_.assign(pattern_.num_diagonal_values(), 0.0);
  }
  former_.Form(p_.data(), form_s, camera_gradient_stale_,
               {form_s ? values_.data() : diag_values_.data(), rhs_.data(),
                gc_.data(), diag_c_.data()},
               pool);
  formed_s_ = form_s;
  camera_gradient_stale_ = false;
  dc_.resize(p.reduced_size());
  camera_damping(diag_c_, dc_.data());
  const double* dc = dc_.data();

  // Damping on the diagonal; held coordinates get a unit pivot (their
  // rows and columns are zero, so their step is zero).
  for (int j = 0; j < static_cast<int>(p.blocks().size()); ++j) {
    const ReducedBlock& b = p.blocks()[j];
    int stride;
    double* d = const_cast<double*>(diagonal_block(j, &stride));
    for (int c = 0; c < b.size; ++c) d[c * stride + c] += dc[b.offset + c];
    for (int c : b.held) {
      d[c * stride + c] = 1.0;
      rhs_[b.offset + c] = 0.0;
    }
  }
  return true;
}

const double* SchurSystem::diagonal_block(int j, int* stride) const {
  if (formed_s_) {
    *stride = pattern_.row_width(j);
    return values_.data() + pattern_.row_base(j);
  }
  *stride = problem_->blocks()[j].size;
  return diag_values_.data() + pattern_.diagonal_base(j);
}

double SchurSystem::BackSubstitute(const double* dc, double* dp,
                                   ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
    // J_c dc of each observation of a point, kept for its |J d|^2.
    thread_local std::vector<Eigen::Vector2d> camera_part;
    double jd2 = 0, gd = 0;
    for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
      const int64_t begin = p.point_begin(i), end = p.point_begin(i + 1);
      camera_part.resize(end - begin);
      Eigen::Vector3d t = Map<const Eigen::Vector3d>(&gp_[3 * i]);
      for (int64_t x = begin; x < end; ++x) {
        const NativeObservation& o = obs[x];
        const Eigen::Vector2d e = CameraJacobianTimes(p, o, dc);
        camera_part[x - begin] = e;
        if (o.point_variable) {
          t.noalias() +=
              Map<const Mat23>(PointJacobian(p.values(o), o)).transpose() * e;
        }
      }
      Map<Eigen::Vector3d> out(dp + 3 * i);
      if (!p.point_variable(i)) {
        out.setZero();
      } else {
        out.noalias() = -Map<const Mat33>(&v_inv_[9 * i]) * t;
        gd += Map<const Eigen::Vector3d>(&gp_[3 * i]).dot(out);
      }
      for (int64_t x = begin; x < end; ++x) {
        Eigen::Vector2d e = camera_part[x - begin];
        if (obs[x].point_variable) {
          e.noalias() +=
              Map<const Mat23>(PointJacobian(p.values(obs[x]), obs[x])) * out;
        }
        jd2 += e.squaredNorm();
      }
    }
    chunk_sum_[c] = jd2;
    chunk_sum2_[c] = gd;
  });
  double jd2 = 0, gd = 0;
  for (int c = 0; c < p.num_point_chunks(); ++c) {
    jd2 += chunk_sum_[c];
    gd += chunk_sum2_[c];
  }
  for (int i = 0; i < p.reduced_size(); ++i) gd += gc_[i] * dc[i];
  return -(gd + 0.5 * jd2);
}

}  // namespace vantage::internal

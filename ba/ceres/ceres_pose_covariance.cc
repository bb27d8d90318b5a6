#include "ba/ceres/ceres_pose_covariance.h"

#include <ceres/crs_matrix.h>

#include <vector>

#include "ba/ceres/reprojection_cache.h"

namespace vantage::internal {

CeresSchur CeresSchurOfPoints(CeresProblem& ba) {
  ceres::Problem& problem = ba.problem();
  const CovarianceColumns columns = MakeCovarianceColumns(ba.layout());

  // Columns: variable camera-side blocks first, then the variable points.
  ceres::Problem::EvaluateOptions eval;
  eval.num_threads = kCeresThreads;  // the cache evaluates in parallel
  for (size_t i = 0; i < ba.pose_blocks().size(); ++i) {
    if (columns.pose_offset[i] >= 0) {
      eval.parameter_blocks.push_back(ba.pose_blocks()[i].data);
    }
  }
  for (size_t i = 0; i < ba.intrinsics_blocks().size(); ++i) {
    if (columns.intrinsics_offset[i] >= 0) {
      eval.parameter_blocks.push_back(ba.intrinsics_blocks()[i].data);
    }
  }
  const int n_c = columns.size;
  int num_points = 0;
  for (double* p : ba.point_blocks()) {
    if (problem.IsParameterBlockConstant(p)) continue;
    eval.parameter_blocks.push_back(p);
    ++num_points;
  }

  double cost = 0;
  ceres::CRSMatrix jac;
  problem.Evaluate(eval, &cost, nullptr, nullptr, &jac);

  // Rows by point (counting sort), each point eliminated on its own; rows
  // that touch no point are points of their own with nothing to eliminate.
  std::vector<int> point_of(jac.num_rows, -1);
  std::vector<int> point_begin(num_points + 1, 0);
  for (int r = 0; r < jac.num_rows; ++r) {
    for (int k = jac.rows[r]; k < jac.rows[r + 1]; ++k) {
      if (jac.cols[k] >= n_c) point_of[r] = (jac.cols[k] - n_c) / 3;
    }
    if (point_of[r] >= 0) ++point_begin[point_of[r] + 1];
  }
  for (int p = 0; p < num_points; ++p) point_begin[p + 1] += point_begin[p];
  std::vector<int> rows_by_point(point_begin.back());
  std::vector<int> fill(point_begin.begin(), point_begin.end() - 1);
  for (int r = 0; r < jac.num_rows; ++r) {
    if (point_of[r] >= 0) rows_by_point[fill[point_of[r]]++] = r;
  }

  CeresSchur out{columns, BlockSymmetricMatrix(columns), cost, jac.num_rows,
                 num_points};
  SchurOfPoints schur(columns);
  std::vector<std::pair<int, double>> cam;
  auto add_row = [&](int r) {
    cam.clear();
    double b[3] = {0, 0, 0};
    for (int k = jac.rows[r]; k < jac.rows[r + 1]; ++k) {
      const int col = jac.cols[k];
      if (col < n_c) {
        cam.emplace_back(col, jac.values[k]);
      } else {
        b[(col - n_c) % 3] = jac.values[k];
      }
    }
    schur.AddRow(cam, point_of[r] >= 0 ? b : nullptr);
  };
  for (int p = 0; p < num_points; ++p) {
    for (int i = point_begin[p]; i < point_begin[p + 1]; ++i) {
      add_row(rows_by_point[i]);
    }
    schur.EndPoint(true);
  }
  for (int r = 0; r < jac.num_rows; ++r) {
    if (point_of[r] >= 0) continue;
    add_row(r);
    schur.EndPoint(false);
  }
  out.s = schur.matrix();
  return out;
}

PoseCovarianceResult EstimatePoseCovariance(CeresProblem& ba,
                                            CovarianceSolver solver) {
  const CeresSchur s = CeresSchurOfPoints(ba);
  return PoseCovarianceFromSchur(ba.layout(), s.columns, s.s, s.cost,
                                 s.num_residuals, s.num_variable_points,
                                 solver);
}

}  // namespace vantage::internal

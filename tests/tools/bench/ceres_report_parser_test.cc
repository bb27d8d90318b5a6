// The parser of Ceres' bundle_adjuster output, on a real capture: Ladybug
// problem-49-7776-pre, --robustify --num_threads=2 --num_iterations=8
// --linear_solver=sparse_schur (Ceres 2.1, Debian 12). Iterations 6 and 8
// are rejected steps.
#include "tools/bench/ceres_report_parser.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace vantage::bench {
namespace {

const char kLadybugReport[] =
    R"(iter      cost      cost_change  |gradient|   |step|    tr_ratio  tr_radius  ls_iter  iter_time  total_time
   0  1.206505e+05    0.00e+00    2.86e+05   0.00e+00   0.00e+00  1.00e+04        0    3.46e-02    2.05e-01
   1  9.854159e+03    1.11e+05    6.42e+04   8.06e+03   1.78e+00  3.00e+04        1    1.18e-01    3.24e-01
   2  7.974486e+03    1.88e+03    4.13e+04   1.15e+04   1.28e+00  9.00e+04        1    8.56e-02    4.09e-01
   3  7.745261e+03    2.29e+02    9.11e+03   1.62e+04   1.29e+00  2.70e+05        1    8.65e-02    4.96e-01
   4  7.721138e+03    2.41e+01    1.50e+04   2.35e+04   6.45e-01  2.77e+05        1    6.66e-02    5.62e-01
   5  7.687030e+03    3.41e+01    8.86e+03   2.46e+04   1.04e+00  8.30e+05        1    1.01e-01    6.64e-01
   6  7.688099e+03   -1.07e+00    8.86e+03   8.10e+04  -5.99e-02  4.15e+05        1    8.73e-02    7.51e-01
   7  7.673751e+03    1.33e+01    6.63e+03   3.96e+04   9.30e-01  1.14e+06        1    1.04e-01    8.55e-01
   8  7.673874e+03   -1.23e-01    6.63e+03   1.22e+05  -1.09e-02  5.72e+05        1    5.84e-02    9.14e-01

Solver Summary (v 2.1.0-eigen-(3.4.0)-lapack-suitesparse-(5.12.0)-cxsparse-(3.2.0)-eigensparse-no_openmp)

                                     Original                  Reduced
Parameter blocks                         7825                     7825
Parameters                              23769                    23769
Residual blocks                         31843                    31843
Residuals                               63686                    63686

Minimizer                        TRUST_REGION

Sparse linear algebra library    SUITE_SPARSE
Trust region strategy     LEVENBERG_MARQUARDT

                                        Given                     Used
Linear solver                    SPARSE_SCHUR             SPARSE_SCHUR
Threads                                     2                        2
Linear solver ordering              AUTOMATIC                  7776,49
Schur structure                         2,3,9                    2,3,9

Cost:
Initial                          1.206505e+05
Final                            7.673751e+03
Change                           1.129768e+05

Minimizer iterations                        9
Successful steps                            7
Unsuccessful steps                          2

Time (in seconds):
Preprocessor                         0.170889

  Residual only evaluation           0.129370 (8)
  Jacobian & residual evaluation     0.212036 (7)
  Linear solver                      0.363680 (8)
Minimizer                            0.743335

Postprocessor                        0.001247
Total                                0.915471

Termination:                   NO_CONVERGENCE (Maximum number of iterations reached. Number of iterations: 8.)
)";

TEST(CeresReportParser, ReadsFullReport) {
  const CeresReport r = ParseCeresReport(kLadybugReport);
  EXPECT_EQ(r.successful_steps, 7);
  EXPECT_EQ(r.unsuccessful_steps, 2);
  EXPECT_EQ(r.iterations, 8);
  EXPECT_DOUBLE_EQ(r.initial_cost, 1.206505e+05);
  EXPECT_DOUBLE_EQ(r.final_cost, 7.673751e+03);
  EXPECT_DOUBLE_EQ(r.preprocessor_seconds, 0.170889);
  EXPECT_DOUBLE_EQ(r.residual_seconds, 0.129370);
  EXPECT_DOUBLE_EQ(r.jacobian_seconds, 0.212036);
  EXPECT_DOUBLE_EQ(r.linear_solver_seconds, 0.363680);
  EXPECT_DOUBLE_EQ(r.minimizer_seconds, 0.743335);
  EXPECT_DOUBLE_EQ(r.total_seconds, 0.915471);
  EXPECT_EQ(r.linear_solver, "SPARSE_SCHUR");
  EXPECT_EQ(r.termination, "NO_CONVERGENCE");
}

TEST(CeresReportParser, ReadsIterationTable) {
  const CeresReport r = ParseCeresReport(kLadybugReport);
  ASSERT_EQ(r.table.size(), 9u);
  EXPECT_EQ(r.table.front().iteration, 0);
  EXPECT_EQ(r.table.back().iteration, r.iterations);
  const CeresIteration& six = r.table[6];
  EXPECT_EQ(six.iteration, 6);
  EXPECT_DOUBLE_EQ(six.cost, 7.688099e+03);
  EXPECT_DOUBLE_EQ(six.cost_change, -1.07);
  EXPECT_DOUBLE_EQ(six.gradient_norm, 8.86e+03);
  EXPECT_DOUBLE_EQ(six.step_norm, 8.10e+04);
  EXPECT_DOUBLE_EQ(six.tr_ratio, -5.99e-02);
  EXPECT_DOUBLE_EQ(six.tr_radius, 4.15e+05);
  EXPECT_EQ(six.linear_solver_iterations, 1);
  EXPECT_DOUBLE_EQ(six.iteration_seconds, 8.73e-02);
  EXPECT_DOUBLE_EQ(six.total_seconds, 7.51e-01);
}

TEST(CeresReportParser, TraceKeepsCostOfRejectedSteps) {
  const CeresReport r = ParseCeresReport(kLadybugReport);
  const auto trace = AcceptedCostTrace(r);
  ASSERT_EQ(trace.size(), r.table.size());
  int accepted = 0;
  for (size_t i = 1; i < trace.size(); ++i) {
    EXPECT_LE(trace[i].second, trace[i - 1].second) << "iteration " << i;
    EXPECT_GT(trace[i].first, trace[i - 1].first) << "iteration " << i;
    if (trace[i].second < trace[i - 1].second) ++accepted;
  }
  EXPECT_EQ(accepted + 1, r.successful_steps);
  EXPECT_DOUBLE_EQ(trace[6].second, 7.687030e+03);  // rejected: as after 5
  EXPECT_DOUBLE_EQ(trace.back().second, r.final_cost);
  EXPECT_DOUBLE_EQ(trace.front().first, 2.05e-01);
}

TEST(CeresReportParser, TableIsOptional) {
  const std::string text = kLadybugReport;
  const CeresReport r = ParseCeresReport(text.substr(text.find("Solver")));
  EXPECT_TRUE(r.table.empty());
  EXPECT_EQ(r.iterations, 8);
  EXPECT_TRUE(AcceptedCostTrace(r).empty());
}

TEST(CeresReportParser, NamesWhatIsMissing) {
  const std::string text = kLadybugReport;
  // Cut before the Time section: the first missing time is named.
  const std::string truncated = text.substr(0, text.find("Time (in"));
  try {
    ParseCeresReport(truncated);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Preprocessor"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ParseCeresReport(""), std::runtime_error);
  EXPECT_THROW(ParseCeresReport(text.substr(0, text.find("Solver"))),
               std::runtime_error);
}

TEST(CeresReportParser, RejectsMalformedValue) {
  std::string text = kLadybugReport;
  const size_t at = text.find("7.673751e+03\n");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "seven");
  EXPECT_THROW(ParseCeresReport(text), std::runtime_error);
}

}  // namespace
}  // namespace vantage::bench

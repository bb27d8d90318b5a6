#include "tools/bench/bench_table.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace vantage::bench {
namespace {

constexpr char kNa[] = "n/a";

std::string Format(const char* format, double value) {
  if (std::isnan(value)) return kNa;
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// A failed run's row carries the reason instead of its termination.
std::string NoteOf(const BenchRow& row) {
  if (!row.run.ok) return "FAILED: " + row.run.error;
  if (!row.note.empty()) return row.run.termination + "; " + row.note;
  return row.run.termination;
}

std::vector<std::string> TableCells(const BenchRow& row) {
  const SolverRun& r = row.run;
  const Comparison& c = row.vs_reference;
  const bool ok = r.ok;
  return {
      row.problem,
      row.solver,
      row.side,
      ok ? std::to_string(r.iterations) : kNa,
      Format("%.6e", ok ? r.final_cost : kNotAvailable),
      Format("%.4f", ok ? r.final_rms_px : kNotAvailable),
      Format("%.3f", ok ? r.solve_seconds : kNotAvailable),
      Format("%.3f", ok ? r.wall_seconds : kNotAvailable),
      Format("%.4f", SecondsPerIteration(r)),
      Format("%.3f", ok ? r.jacobian_seconds : kNotAvailable),
      Format("%.3f", ok ? r.linear_solver_seconds : kNotAvailable),
      Format("%.1f", ok ? r.peak_rss_bytes / 1048576.0 : kNotAvailable),
      Format("%.3f", row.seconds_to_1_percent),
      row.side == kOurSide ? Format("%.2f", c.wall_ratio) : "",
      row.side == kOurSide ? Format("%.2f", c.wall_ratio_best) : "",
      row.side == kOurSide ? Format("%.2f", c.memory_ratio_best) : "",
      row.side == kOurSide ? Format("%.2f", c.solve_ratio) : "",
      row.side == kOurSide ? Format("%+.3f", c.final_cost_diff_percent) : "",
      row.side == kOurSide ? Format("%+.3f", c.cost_diff_best_percent) : "",
      NoteOf(row)};
}

const std::vector<std::string>& TableHeader() {
  static const std::vector<std::string> kHeader = {
      "problem",    "solver",      "run",       "iters",
      "final cost", "RMS px",      "solve s",   "wall s",
      "s/iter",     "jac s",       "linsol s",  "peak MiB",
      "t@1% s",     "wall/ref",    "wall/best", "mem/best",
      "solve/ref",  "cost diff %", "vs best %", "termination / note"};
  return kHeader;
}

// CSV field: quoted if it holds a comma, a quote or a line break.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char ch : text) {
    quoted += ch;
    if (ch == '"') quoted += '"';
  }
  return quoted + "\"";
}

std::string CsvNumber(double value) {
  return std::isnan(value) ? "" : Format("%.9g", value);
}

}  // namespace

std::vector<std::string> TableLegend() {
  return {
      "ours = `vantage ba`; ceres = Ceres' bundle_adjuster example; both run "
      "as child processes on the same plain-text problem",
      "solve s = solver-reported Solve() total; wall s = process wall time "
      "(fork to wait4: start-up, loading and solve); s/iter = solve s / iters",
      "jac s / linsol s = Jacobian evaluation / linear solver time; peak MiB "
      "= wait4() ru_maxrss of the process",
      "t@1% s = process seconds (start-up and loading, then the solver's time "
      "at that iteration) until the cost is within 1% of the best final cost "
      "of any run on the problem",
      "wall/ref = ours/ceres process WALL time, same solver; wall/best, "
      "mem/best = ours/ceres wall time and peak memory against Ceres' fastest "
      "Schur solver on the problem (named in the note); solve/ref = "
      "ours/ceres solve s",
      "cost diff % = (ours - ceres) / ceres final cost, same solver; vs best "
      "% = the same against Ceres' fastest Schur solver; RMS px is not "
      "printed by the reference"};
}

void PrintTable(const std::vector<BenchRow>& rows, std::ostream& out) {
  std::vector<std::vector<std::string>> cells = {TableHeader()};
  for (const BenchRow& row : rows) cells.push_back(TableCells(row));
  const size_t columns = TableHeader().size();
  std::vector<size_t> width(columns, 0);
  for (const auto& line : cells) {
    for (size_t i = 0; i < columns; ++i) {
      width[i] = std::max(width[i], line[i].size());
    }
  }
  for (const auto& line : cells) {
    std::string text;
    for (size_t i = 0; i < columns; ++i) {
      const bool left = i < 3 || i + 1 == columns;  // names and the note
      const std::string pad(width[i] - line[i].size(), ' ');
      if (i > 0) text += "  ";
      text += left ? line[i] + (i + 1 == columns ? "" : pad) : pad + line[i];
    }
    out << text << "\n";
  }
}

void WriteCsv(const std::vector<BenchRow>& rows, const std::string& path) {
  std::ofstream csv(path);
  if (!csv) throw std::runtime_error("cannot write " + path);
  csv << "problem,solver,side,ok,iterations,initial_cost,final_cost,"
         "final_rms_px,solve_s,wall_s,s_per_iter,jacobian_s,linear_solver_s,"
         "peak_rss_bytes,seconds_to_1_percent,wall_ratio,"
         "wall_ratio_ref_sparse_schur,wall_ratio_best,memory_ratio_best,"
         "solve_ratio,final_cost_diff_percent,cost_diff_best_percent,"
         "termination,linear_solver,note\n";
  for (const BenchRow& row : rows) {
    const SolverRun& r = row.run;
    const Comparison& c = row.vs_reference;
    const std::vector<std::string> fields = {
        row.problem,
        row.solver,
        row.side,
        r.ok ? "1" : "0",
        r.ok ? std::to_string(r.iterations) : "",
        CsvNumber(r.initial_cost),
        CsvNumber(r.final_cost),
        CsvNumber(r.final_rms_px),
        CsvNumber(r.solve_seconds),
        CsvNumber(r.wall_seconds),
        CsvNumber(SecondsPerIteration(r)),
        CsvNumber(r.jacobian_seconds),
        CsvNumber(r.linear_solver_seconds),
        r.ok ? std::to_string(r.peak_rss_bytes) : "",
        CsvNumber(row.seconds_to_1_percent),
        CsvNumber(c.wall_ratio),
        CsvNumber(c.wall_ratio_sparse_schur),
        CsvNumber(c.wall_ratio_best),
        CsvNumber(c.memory_ratio_best),
        CsvNumber(c.solve_ratio),
        CsvNumber(c.final_cost_diff_percent),
        CsvNumber(c.cost_diff_best_percent),
        r.termination,
        r.linear_solver,
        r.ok ? row.note : r.error};
    for (size_t i = 0; i < fields.size(); ++i) {
      csv << (i ? "," : "") << CsvField(fields[i]);
    }
    csv << "\n";
  }
  csv.flush();
  if (!csv) throw std::runtime_error("cannot write " + path);
}

}  // namespace vantage::bench

// `vantage bench-retrieval --images N`: the exact nearest-image search of
// pair selection timed alone, on N random unit rows of the VLAD
// descriptor's size (8,192 values): its cost depends on the sizes only,
// not on what the rows hold. One key=value line: seconds, seconds per
// image and the rows' memory (README "Scaling to a million photos").
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>

#include "features/retrieval/image_retrieval.h"
#include "pipeline/base/error.h"
#include "pipeline/base/process_memory.h"
#include "pipeline/base/stopwatch.h"
#include "tools/cli/commands.h"

namespace vantage::cli {
namespace {

struct BenchRetrievalArgs {
  int images = 1000;
  int dims = 8192;  // VLAD: 64 words x 128
  int k = 10;
  int threads = 2;
  uint32_t seed = 1;
};

void RunBenchRetrieval(const BenchRetrievalArgs& args) {
  if (args.images < 2 || args.dims < 1 || args.k < 1 || args.threads < 1) {
    throw InputError(
        "bench-retrieval: --images must be >= 2 and --dims, --k, --threads "
        ">= 1");
  }
  std::mt19937 rng(args.seed);
  std::normal_distribution<float> normal(0, 1);
  GlobalDescriptorMatrix rows(args.images, args.dims);
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    for (Eigen::Index c = 0; c < rows.cols(); ++c) rows(r, c) = normal(rng);
    rows.row(r).normalize();
  }
  const Stopwatch search;
  const auto neighbours = RetrieveNearestImages(rows, args.k, args.threads);
  const double seconds = search.Seconds();
  std::ostringstream line;
  line << std::setprecision(6) << "bench-retrieval: images=" << args.images
       << " dims=" << args.dims << " k=" << args.k
       << " threads=" << args.threads << " seconds=" << seconds
       << " seconds_per_image=" << seconds / args.images
       << " rows_mb=" << rows.size() * sizeof(float) / (1024.0 * 1024.0)
       << " peak_memory_mb=" << PeakMemoryBytes() / (1024.0 * 1024.0)
       << " first_neighbour=" << neighbours[0][0].image;
  std::cout << line.str() << "\n";
}

}  // namespace

void RegisterBenchRetrievalCommand(CLI::App& app) {
  auto args = std::make_shared<BenchRetrievalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench-retrieval",
      "Time the exact nearest-image search of pair selection on random rows");
  cmd->add_option("--images", args->images, "Rows (images)")
      ->capture_default_str();
  cmd->add_option("--dims", args->dims, "Values per row (VLAD: 8192)")
      ->capture_default_str();
  cmd->add_option("--k", args->k, "Neighbours per image")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Threads")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  cmd->callback([args] { RunBenchRetrieval(*args); });
}

}  // namespace vantage::cli

// `vantage bench-retrieval --images N [--search exact|ivf|auto]`: the
// nearest-image search of pair selection timed alone, on N random unit
// rows of the VLAD descriptor's size (8,192 values): the exact search's
// cost depends on the sizes only, not on what the rows hold, and random
// rows fill the inverted file's lists evenly. `--recall` also runs the
// exact search and gives the share of its neighbours the chosen one found
// (random rows have no near neighbours: the worst case for an inverted
// file). One key=value line: seconds, seconds per image and the rows'
// memory (README "Scaling to a million photos").
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>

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
  std::string search = "auto";
  bool recall = false;
};

RetrievalSearch ParseSearch(const std::string& name) {
  if (name == "auto") return RetrievalSearch::kAuto;
  if (name == "exact") return RetrievalSearch::kExact;
  if (name == "ivf") return RetrievalSearch::kInvertedFile;
  throw InputError(
      "bench-retrieval: --search must be auto, exact or ivf, not '" + name +
      "'");
}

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
  const RetrievalSearch chosen =
      ResolveRetrievalSearch(ParseSearch(args.search), args.images);
  const Stopwatch search;
  const auto neighbours =
      RetrieveNearestImages(rows, args.k, args.threads, chosen);
  const double seconds = search.Seconds();
  std::string recall;
  if (args.recall) {
    const Stopwatch exact_search;
    const auto exact = RetrieveNearestImages(rows, args.k, args.threads,
                                             RetrievalSearch::kExact);
    std::ostringstream r;
    r << std::setprecision(6) << " exact_seconds=" << exact_search.Seconds()
      << " recall=" << NeighbourRecall(exact, neighbours);
    recall = r.str();
  }
  std::ostringstream line;
  line << std::setprecision(6) << "bench-retrieval: images=" << args.images
       << " dims=" << args.dims << " k=" << args.k
       << " threads=" << args.threads
       << " search=" << (chosen == RetrievalSearch::kExact ? "exact" : "ivf")
       << " seconds=" << seconds
       << " seconds_per_image=" << seconds / args.images
       << " rows_mb=" << rows.size() * sizeof(float) / (1024.0 * 1024.0)
       << " peak_memory_mb=" << PeakMemoryBytes() / (1024.0 * 1024.0)
       << " first_neighbour=" << neighbours[0][0].image << recall;
  std::cout << line.str() << "\n";
}

}  // namespace

void RegisterBenchRetrievalCommand(CLI::App& app) {
  auto args = std::make_shared<BenchRetrievalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench-retrieval",
      "Time the nearest-image search of pair selection on random rows");
  cmd->add_option("--images", args->images, "Rows (images)")
      ->capture_default_str();
  cmd->add_option("--dims", args->dims, "Values per row (VLAD: 8192)")
      ->capture_default_str();
  cmd->add_option("--k", args->k, "Neighbours per image")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Threads")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  cmd->add_option("--search", args->search,
                  "auto (inverted file from " +
                      std::to_string(kInvertedFileFromImages) +
                      " images), exact or ivf")
      ->capture_default_str();
  cmd->add_flag("--recall", args->recall,
                "Also run the exact search: the share of its neighbours found");
  cmd->callback([args] { RunBenchRetrieval(*args); });
}

}  // namespace vantage::cli

#include "tools/cli/pair_selection_options.h"

#include "pipeline/base/error.h"

namespace vantage::cli {

void AddPairSelectionOptions(CLI::App* cmd, PairSelectionArgs* args,
                             MatchingStageOptions* options) {
  RetrievalOptions& r = options->retrieval;
  cmd->add_option("--matcher", args->matcher,
                  "auto (exhaustive up to 2k+1 images, retrieval above), "
                  "exhaustive, sequential or retrieval")
      ->capture_default_str();
  cmd->add_option("--overlap", options->overlap,
                  "sequential: each image with the next K")
      ->capture_default_str();
  cmd->add_option("--retrieval-k", r.k,
                  "retrieval: each image with its K most similar images")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option(
         "--retrieval-descriptor", args->descriptor,
         "retrieval: vlad (VLAD, 64 words) or bow (bag of words, tf-idf)")
      ->capture_default_str();
  cmd->add_option("--query-expansion", r.expansion_min_inliers,
                  "retrieval: images verified with at least N inliers also "
                  "match each other's neighbours (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--repair-depth", r.repair_depth,
                  "retrieval: images left outside the largest part of the "
                  "view graph (or of the model) are matched with more of "
                  "their ranked neighbours, down to N x K (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--wide-k", r.wide_k,
                  "retrieval: also match each image with its neighbours "
                  "ranked K+1 .. N, comparing only the strongest "
                  "--wide-features features (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--wide-features", r.wide_features,
                  "retrieval: features per image the wide matching compares "
                  "(0: every feature)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--closure-min-tracks", options->closure.min_shared_tracks,
                  "after matching, verify the pairs never compared whose "
                  "features the verified pairs chain into at least N common "
                  "tracks, from those tracks (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--closure-max-per-image",
                  options->closure.max_pairs_per_image,
                  "track closure: pairs per image at most (those with the "
                  "most shared tracks)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("!--no-metadata-neighbours", r.metadata_neighbours,
                "retrieval: do not add GPS and file-name/capture-time "
                "sequence neighbours");
}

void ApplyPairSelectionArgs(const PairSelectionArgs& args,
                            MatchingStageOptions* options) {
  const std::optional<PairSelection> selection =
      PairSelectionFromName(args.matcher);
  if (!selection) {
    throw InputError(
        "--matcher: expected auto, exhaustive, sequential or retrieval, "
        "got '" +
        args.matcher + "'");
  }
  options->selection = *selection;
  const std::optional<GlobalDescriptorKind> kind =
      GlobalDescriptorKindFromName(args.descriptor);
  if (!kind) {
    throw InputError("--retrieval-descriptor: expected bow or vlad, got '" +
                     args.descriptor + "'");
  }
  options->retrieval.descriptor = *kind;
  options->retrieval.vocabulary = DefaultVocabularyOptions(*kind);
}

}  // namespace vantage::cli

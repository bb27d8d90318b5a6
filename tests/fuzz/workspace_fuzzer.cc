// A damaged workspace: the bytes become WORKSPACE/database.db, which is
// opened as `vantage match` and the mapper open it, and everything in it is
// read back as the matcher and the mapper's input loader read it (cameras,
// images, keypoints, descriptors, pair geometries and matches, failed
// images). Seeds are small real
// workspaces, so mutations land in real pages, rows and blobs.
#include <filesystem>

#include "io/workspace/workspace_database.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::filesystem::path folder =
      vantage::fuzz::ScratchDir() / "workspace";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  vantage::fuzz::WriteBytes(folder / vantage::WorkspaceDatabase::kFileName,
                            vantage::fuzz::AsText(data, size));
  vantage::fuzz::ExpectOnlyInputErrors([&] {
    vantage::WorkspaceDatabase db(
        folder.string(), vantage::WorkspaceDatabase::OpenMode::kExisting);
    db.ReadMeta("image_dir");
    db.ReadCameras();
    for (const vantage::WorkspaceImage& image : db.ReadImages()) {
      db.ReadKeypoints(image.image_id);
      db.ReadDescriptors(image.image_id);
    }
    db.ReadFailedImages();
    db.ReadTriedPairIds();
    for (const vantage::PairSummary& pair : db.ReadPairSummaries()) {
      db.ReadMatches(pair.pair_id);
      db.ReadTwoViewGeometry(pair.pair_id);
    }
  });
  return 0;
}

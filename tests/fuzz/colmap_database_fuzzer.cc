// A damaged or foreign COLMAP database: the bytes become database.db,
// which is opened and read back as `vantage import-colmap-db` reads it
// (schema check, cameras, images, keypoints, descriptors, matches and
// two-view geometries). Seeds are small COLMAP 3.8 databases (ours and
// hloc's variant), so mutations land in real pages, rows and blobs.
#include <filesystem>

#include "io/workspace/colmap_database.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vantage::fuzz::ScratchFile(
      "database.db", vantage::fuzz::AsText(data, size));
  std::filesystem::remove(path + "-wal");
  vantage::fuzz::ExpectOnlyInputErrors([&] {
    vantage::ColmapDatabaseReader db(path);
    db.ReadCameras();
    for (const vantage::ColmapDbImage& image : db.ReadImages()) {
      db.ReadKeypoints(image.image_id);
      db.ReadDescriptors(image.image_id);
    }
    db.ForEachTwoViewGeometry([&](const vantage::ColmapDbTwoViewGeometry& g) {
      db.ReadMatches(vantage::PairIdFromImageIds(g.image_id1, g.image_id2));
    });
  });
  return 0;
}

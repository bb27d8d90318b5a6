// WorkspaceDatabase's retrieval tables: the visual vocabulary and the
// images' global descriptors over it (see the header for the layout).
// Created on first use rather than in the schema: a workspace made before
// them needs no migration, and one never matched by retrieval never has
// them.
#include "io/workspace/sqlite_database.h"
#include "io/workspace/workspace_blobs.h"
#include "io/workspace/workspace_database.h"
#include "pipeline/base/error.h"

namespace vantage {

using io_internal::BlobSource;

void WorkspaceDatabase::CreateRetrievalTables() {
  db_->Execute(R"sql(
CREATE TABLE IF NOT EXISTS vocabulary (
  vocabulary_id INTEGER PRIMARY KEY NOT NULL,
  rows INTEGER NOT NULL,
  cols INTEGER NOT NULL,
  trained_on_images INTEGER NOT NULL,
  options TEXT NOT NULL,
  data BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS global_descriptors (
  image_id INTEGER PRIMARY KEY NOT NULL REFERENCES images(image_id),
  vocabulary_id INTEGER NOT NULL,
  rows INTEGER NOT NULL,
  data BLOB NOT NULL);
)sql");
}

std::optional<StoredVocabulary> WorkspaceDatabase::ReadVocabulary() {
  CreateRetrievalTables();
  SqliteStatement select = db_->Prepare(
      "SELECT vocabulary_id, rows, cols, trained_on_images, options, data "
      "FROM vocabulary ORDER BY vocabulary_id DESC LIMIT 1");
  if (!select.Step()) return std::nullopt;
  StoredVocabulary v;
  v.vocabulary_id = select.ColumnInt(0);
  v.rows = static_cast<int>(select.ColumnInt(1));
  v.cols = static_cast<int>(select.ColumnInt(2));
  v.trained_on_images = static_cast<int>(select.ColumnInt(3));
  v.options = select.ColumnText(4);
  if (v.rows < 0 || v.cols < 0) {
    throw InputError(path_ + ": vocabulary " + std::to_string(v.vocabulary_id) +
                     " has a negative size (corrupt workspace)");
  }
  v.data = io_internal::DecodeFloats(
      select.ColumnBlob(5), static_cast<int64_t>(v.rows) * v.cols,
      BlobSource{path_, "vocabulary", v.vocabulary_id});
  return v;
}

int64_t WorkspaceDatabase::WriteVocabulary(const StoredVocabulary& v) {
  if (v.data.size() != static_cast<size_t>(v.rows) * v.cols) {
    throw std::logic_error("WriteVocabulary: data is not rows x cols");
  }
  CreateRetrievalTables();
  SqliteTransaction transaction(db_.get());
  db_->Execute("DELETE FROM vocabulary; DELETE FROM global_descriptors;");
  // Ids keep growing (AUTOINCREMENT-like) so that descriptors of an old
  // vocabulary can never pass for the new one's.
  const int64_t id = std::stoll(db_->QueryText(
      "SELECT COALESCE(MAX(CAST(value AS INTEGER)), 0) + 1 FROM meta "
      "WHERE key = 'last_vocabulary_id'"));
  db_->Prepare(
         "INSERT INTO vocabulary (vocabulary_id, rows, cols, "
         "trained_on_images, options, data) VALUES (?, ?, ?, ?, ?, ?)")
      .BindInt(1, id)
      .BindInt(2, v.rows)
      .BindInt(3, v.cols)
      .BindInt(4, v.trained_on_images)
      .BindText(5, v.options)
      .BindBlob(6, io_internal::EncodeFloats(v.data))
      .Run();
  WriteMeta("last_vocabulary_id", std::to_string(id));
  transaction.Commit();
  return id;
}

std::map<ImageId, std::vector<float>> WorkspaceDatabase::ReadGlobalDescriptors(
    int64_t vocabulary_id) {
  CreateRetrievalTables();
  SqliteStatement select = db_->Prepare(
      "SELECT image_id, rows, data FROM global_descriptors WHERE "
      "vocabulary_id = ? ORDER BY image_id");
  select.BindInt(1, vocabulary_id);
  std::map<ImageId, std::vector<float>> descriptors;
  while (select.Step()) {
    const auto image_id = static_cast<ImageId>(select.ColumnInt(0));
    descriptors[image_id] = io_internal::DecodeFloats(
        select.ColumnBlob(2), select.ColumnInt(1),
        BlobSource{path_, "global_descriptors", image_id});
  }
  return descriptors;
}

void WorkspaceDatabase::WriteGlobalDescriptors(
    int64_t vocabulary_id,
    const std::vector<std::pair<ImageId, std::vector<float>>>& rows) {
  CreateRetrievalTables();
  SqliteTransaction transaction(db_.get());
  SqliteStatement insert = db_->Prepare(
      "INSERT OR REPLACE INTO global_descriptors (image_id, vocabulary_id, "
      "rows, data) VALUES (?, ?, ?, ?)");
  for (const auto& [image_id, values] : rows) {
    insert.BindInt(1, image_id)
        .BindInt(2, vocabulary_id)
        .BindInt(3, static_cast<int64_t>(values.size()))
        .BindBlob(4, io_internal::EncodeFloats(values))
        .Run();
  }
  transaction.Commit();
}

}  // namespace vantage

// assimp as an independent PLY reader for the tests: what it makes of a
// point cloud file, to compare with io/ply/ply_io.h's reading.
#pragma once

#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdint>
#include <string>

#include "io/ply/ply_io.h"

namespace vantage {

// The vertices of a one-mesh coloured PLY as assimp reads them, colours
// rounded back to bytes. Adds a test failure and returns an empty cloud
// when assimp cannot read the file or does not see one mesh with colours.
inline PointCloud ReadPlyWithAssimp(const std::string& path) {
  PointCloud cloud;
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr) {
    ADD_FAILURE() << path << ": " << importer.GetErrorString();
    return cloud;
  }
  if (scene->mNumMeshes != 1 || !scene->mMeshes[0]->HasVertexColors(0)) {
    ADD_FAILURE() << path << ": assimp sees " << scene->mNumMeshes
                  << " meshes, expected one with vertex colours";
    return cloud;
  }
  const aiMesh* mesh = scene->mMeshes[0];
  auto byte = [](float c) {
    return static_cast<uint8_t>(std::lround(c * 255));
  };
  for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
    cloud.xyz.emplace_back(mesh->mVertices[i].x, mesh->mVertices[i].y,
                           mesh->mVertices[i].z);
    const aiColor4D& c = mesh->mColors[0][i];
    cloud.rgb.push_back({byte(c.r), byte(c.g), byte(c.b)});
  }
  return cloud;
}

}  // namespace vantage

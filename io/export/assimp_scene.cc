#include "io/export/assimp_scene.h"

namespace vantage::export_internal {
namespace {

// Frustum edges: apex (0) to the corners (1..4, image TL TR BR BL), then
// the base. Triangles as cameras.ply's (io/ply/camera_frusta.cc), outward.
constexpr unsigned kEdges[8][2] = {{0, 1}, {0, 2}, {0, 3}, {0, 4},
                                   {1, 2}, {2, 3}, {3, 4}, {4, 1}};
constexpr unsigned kTriangles[6][3] = {{0, 2, 1}, {0, 3, 2}, {0, 4, 3},
                                       {0, 1, 4}, {1, 2, 3}, {1, 3, 4}};
constexpr std::array<uint8_t, 3> kFrustumColour{{255, 0, 0}};

enum Material : unsigned { kPointsMaterial = 0, kCamerasMaterial = 1 };

// Bytes as 0..1 floats; assimp's PLY exporter turns them back by
// truncating c * 255, which gives the same byte for every value (tested).
aiColor4D Colour(const std::array<uint8_t, 3>& rgb) {
  return aiColor4D(rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f, 1.0f);
}

aiFace Face(std::initializer_list<unsigned> indices) {
  aiFace face;
  face.mNumIndices = static_cast<unsigned>(indices.size());
  face.mIndices = new unsigned[indices.size()];
  std::copy(indices.begin(), indices.end(), face.mIndices);
  return face;
}

aiMesh* PointsMesh(const SceneContent& content) {
  const unsigned n = static_cast<unsigned>(content.points.size());
  aiMesh* mesh = new aiMesh;
  mesh->mName = "points";
  mesh->mPrimitiveTypes = aiPrimitiveType_POINT;
  mesh->mMaterialIndex = kPointsMaterial;
  mesh->mNumVertices = n;
  mesh->mVertices = new aiVector3D[n];
  mesh->mColors[0] = new aiColor4D[n];
  mesh->mNumFaces = n;
  mesh->mFaces = new aiFace[n];
  for (unsigned i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = content.points[i];
    mesh->mVertices[i] = aiVector3D(p.x(), p.y(), p.z());
    mesh->mColors[0][i] = Colour(content.colours[i]);
    mesh->mFaces[i] = Face({i});
  }
  return mesh;
}

aiMesh* FrustumMesh(const Frustum& frustum, bool lines) {
  aiMesh* mesh = new aiMesh;
  mesh->mName = frustum.name;
  mesh->mPrimitiveTypes =
      lines ? aiPrimitiveType_LINE : aiPrimitiveType_TRIANGLE;
  mesh->mMaterialIndex = kCamerasMaterial;
  mesh->mNumVertices = 5;
  mesh->mVertices = new aiVector3D[5];
  mesh->mColors[0] = new aiColor4D[5];
  for (unsigned i = 0; i < 5; ++i) {
    const Eigen::Vector3f& v = frustum.apex_and_corners[i];
    mesh->mVertices[i] = aiVector3D(v.x(), v.y(), v.z());
    mesh->mColors[0][i] = Colour(kFrustumColour);
  }
  if (lines) {
    mesh->mNumFaces = 8;
    mesh->mFaces = new aiFace[8];
    for (unsigned f = 0; f < 8; ++f) {
      mesh->mFaces[f] = Face({kEdges[f][0], kEdges[f][1]});
    }
  } else {
    mesh->mNumFaces = 6;
    mesh->mFaces = new aiFace[6];
    for (unsigned f = 0; f < 6; ++f) {
      mesh->mFaces[f] =
          Face({kTriangles[f][0], kTriangles[f][1], kTriangles[f][2]});
    }
  }
  return mesh;
}

aiMaterial* Material(const char* name, const aiColor4D& colour) {
  aiMaterial* material = new aiMaterial;
  const aiString text(name);
  material->AddProperty(&text, AI_MATKEY_NAME);
  material->AddProperty(&colour, 1, AI_MATKEY_COLOR_DIFFUSE);
  material->AddProperty(&colour, 1, AI_MATKEY_BASE_COLOR);
  return material;
}

aiNode* MeshNode(const std::string& name, unsigned mesh, aiNode* parent) {
  aiNode* node = new aiNode(name);
  node->mParent = parent;
  node->mNumMeshes = 1;
  node->mMeshes = new unsigned[1]{mesh};
  return node;
}

void AddChildren(aiNode* parent, std::vector<aiNode*> children) {
  if (children.empty()) return;
  aiNode** array = new aiNode*[children.size()];
  std::copy(children.begin(), children.end(), array);
  parent->addChildren(static_cast<unsigned>(children.size()), array);
  delete[] array;  // addChildren copies the pointers
}

}  // namespace

std::unique_ptr<aiScene> BuildAssimpScene(const SceneContent& content,
                                          const SceneFormatInfo& format) {
  std::vector<aiMesh*> meshes;
  const bool with_points = format.points && !content.points.empty();
  if (with_points) meshes.push_back(PointsMesh(content));
  const size_t first_frustum = meshes.size();
  for (const Frustum& frustum : content.frusta) {
    meshes.push_back(FrustumMesh(frustum, format.lines));
  }

  auto scene = std::make_unique<aiScene>();
  scene->mNumMeshes = static_cast<unsigned>(meshes.size());
  scene->mMeshes = new aiMesh*[meshes.size()];
  std::copy(meshes.begin(), meshes.end(), scene->mMeshes);
  scene->mNumMaterials = 2;
  scene->mMaterials = new aiMaterial* [2] {
    Material("points", aiColor4D(1, 1, 1, 1)),
        Material("cameras", Colour(kFrustumColour))
  };
  // Frustum vertices are shared between their edges (assimp's "non-verbose"
  // layout).
  scene->mFlags |= AI_SCENE_FLAGS_NON_VERBOSE_FORMAT;

  aiNode* root = new aiNode("vantage");
  scene->mRootNode = root;
  std::vector<aiNode*> top;
  if (with_points) top.push_back(MeshNode("points", 0, root));
  if (!content.frusta.empty()) {
    aiNode* cameras = new aiNode("cameras");
    cameras->mParent = root;
    std::vector<aiNode*> children;
    for (size_t i = 0; i < content.frusta.size(); ++i) {
      children.push_back(MeshNode(content.frusta[i].name,
                                  static_cast<unsigned>(first_frustum + i),
                                  cameras));
    }
    AddChildren(cameras, children);
    top.push_back(cameras);
  }
  AddChildren(root, top);
  return scene;
}

}  // namespace vantage::export_internal

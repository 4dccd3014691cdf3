// Meshes from files: OBJ through tinyobjloader, STL, PLY, DAE and OFF through Assimp, parsed from
// memory after the file's checks. Only single-file formats: no parser opens files of its own.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <tiny_obj_loader.h>

#include "contactfuse/model/scene.hpp"
#include "util/file_reading.hpp"

namespace contactfuse {
namespace {

// Far beyond any object model (the shipped ones are a few kB); the parsers hold several times the
// file in memory while they parse.
constexpr std::uintmax_t kMaxMeshBytes = std::uintmax_t{256} << 20;

/// The file's bytes, refused with a reason a user can act on when they cannot be a mesh.
std::string mesh_bytes(const std::string& path) {
  std::string bytes = read_regular_file<SceneError>(path, kMaxMeshBytes, "mesh");
  if (bytes.empty()) throw SceneError("mesh '" + path + "' is an empty file (0 bytes)");
  // A repository cloned without Git LFS holds ~130-byte pointers where its meshes should be.
  if (bytes.rfind("version https://git-lfs.github.com/spec/", 0) == 0)
    throw SceneError("mesh '" + path + "' is a Git LFS pointer, not the mesh: fetch it (git lfs pull) first");
  return bytes;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext.empty() ? ext : ext.substr(1);
}

TriangleMesh parse_obj(const std::string& text, const std::string& path) {
  tinyobj::ObjReader reader;
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  if (!reader.ParseFromString(text, "", config)) {  // "": mtllib files (materials, unused) are not opened
    std::string why = reader.Error();
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    throw SceneError("cannot read mesh '" + path + "': " + (why.empty() ? "unknown error" : why));
  }
  TriangleMesh mesh;
  const auto& v = reader.GetAttrib().vertices;
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) mesh.vertices.emplace_back(v[i], v[i + 1], v[i + 2]);
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const auto& idx = shape.mesh.indices;
    for (std::size_t f = 0; f + 2 < idx.size(); f += 3)
      mesh.triangles.emplace_back(idx[f].vertex_index, idx[f + 1].vertex_index, idx[f + 2].vertex_index);
  }
  return mesh;
}

TriangleMesh parse_with_assimp(const std::string& bytes, const std::string& path, const std::string& ext) {
  Assimp::Importer importer;
  // Node transforms and the file's unit (a DAE in millimetres) applied; points and lines dropped.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_SortByPType |
                         aiProcess_JoinIdenticalVertices | aiProcess_GlobalScale;
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), flags, ext.c_str());
  if (scene == nullptr) throw SceneError("cannot read mesh '" + path + "': " + importer.GetErrorString());
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    const auto base = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < part->mNumVertices; ++v)
      mesh.vertices.emplace_back(part->mVertices[v].x, part->mVertices[v].y, part->mVertices[v].z);
    for (unsigned f = 0; f < part->mNumFaces; ++f) {
      const aiFace& face = part->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines: no surface
      mesh.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                  base + static_cast<int>(face.mIndices[2]));
    }
  }
  return mesh;
}

}  // namespace

TriangleMesh TriangleMesh::load_obj(const std::string& path) {
  TriangleMesh mesh = parse_obj(mesh_bytes(path), path);
  if (mesh.triangles.empty()) throw SceneError("mesh '" + path + "' has no faces");
  return mesh;
}

TriangleMesh TriangleMesh::load(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == "obj") return load_obj(path);
  // Formats that hold their geometry in the one file. Others (glTF with its .bin, ...) would make
  // Assimp open further files from disk, unchecked, even when it reads from memory.
  if (ext != "stl" && ext != "ply" && ext != "dae" && ext != "off")
    throw SceneError("mesh '" + path + "': the format '." + ext + "' is not read; give OBJ, STL, PLY, DAE or OFF");
  const std::string bytes = mesh_bytes(path);
  TriangleMesh mesh = parse_with_assimp(bytes, path, ext);
  if (mesh.triangles.empty()) throw SceneError("mesh '" + path + "' has no faces");
  return mesh;
}

}  // namespace contactfuse

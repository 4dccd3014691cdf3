// contactfuse::io alone: an empty hypothesis space written as a PLY file.
#include <contactfuse/export/space_export.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

int main() {
  const contactfuse::HypothesisSpace space;
  const std::string path = (std::filesystem::temp_directory_path() / "contactfuse_layer_io.ply").string();
  const std::size_t written = contactfuse::write_space_ply(space, path);
  std::ifstream in(path);
  std::string magic;
  in >> magic;
  std::filesystem::remove(path);
  std::printf("io: %zu voxels written, file starts with '%s'\n", written, magic.c_str());
  return written == 0 && magic == "ply" ? 0 : 1;
}

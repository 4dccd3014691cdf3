// Reads a whole YAML file for the model loaders; failures are ModelError naming the file and line.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "contactfuse/robot_model.hpp"

namespace contactfuse {

/// `what` names the file's role in messages ("sphere model", "sensor").
inline YAML::Node load_yaml_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError("cannot open " + what + " file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw ModelError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
}

}  // namespace contactfuse

// The one YAML reading layer: robot sphere models, sensor descriptions and run configs all read their
// files through it, so every message has the same form, FILE:LINE: what is wrong.
//
//   YamlReader<ModelError> r(path, "sensor file");   regular file, ≤ 16 MiB, parsed (errors name the line)
//   r.root()                                         the document
//   r.where(node)                                    "FILE:LINE: "
//   r.fail(node, "message")                          throws Error("FILE:LINE: message")
//   r.get<T>(map, "key", what) / r.as<T>(node, what) a required, typed value
//   r.vec3(node, what)                               [x, y, z], finite
//   r.fields(map, what, {{"key", r.real(x)}, …})      every key known, each applied by its setter
//   r.known_keys(map, what, {"a", "b"})             every key one of these
//   r.guarded([&] { … })                             any stray yaml-cpp exception becomes Error at its line
//
// Error is the caller's exception type: ModelError for robot files, ConfigError for run configs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "util/file_reading.hpp"

namespace contactfuse {

template <class Error>
class YamlReader {
 public:
  using Setter = std::function<void(const YAML::Node&)>;
  /// A YAML file this large is not a robot description or a config.
  static constexpr std::uintmax_t kMaxBytes = std::uintmax_t{16} << 20;

  /// `what` names the file's role in messages ("sphere model file", "config file"). A file over
  /// max_bytes is refused before it is parsed: yaml-cpp's tree takes about 100 bytes a byte of text.
  YamlReader(std::string path, const std::string& what, std::uintmax_t max_bytes = kMaxBytes) : file_(std::move(path)) {
    const std::string text = read_regular_file<Error>(file_, max_bytes, what);
    try {
      root_ = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw Error(file_ + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
    }
  }

  const YAML::Node& root() const { return root_; }
  const std::string& file() const { return file_; }
  std::string where(const YAML::Node& n) const { return file_ + ":" + std::to_string(n.Mark().line + 1) + ": "; }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& message) const { throw Error(where(n) + message); }

  template <class T>
  T as(const YAML::Node& n, const std::string& what) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(n, what + " has the wrong type");
    }
  }

  template <class T>
  T get(const YAML::Node& parent, const char* key, const std::string& what) const {
    const YAML::Node n = parent[key];
    if (!n) fail(parent, what + " needs '" + key + "'");
    return as<T>(n, what + ": '" + key + "'");
  }

  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, what + " must be [x, y, z]");
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = as<double>(n[i], what);
    if (!v.allFinite()) fail(n, what + " must be finite");
    return v;
  }

  /// Applies each key of the map `node` to its setter; a key without one is an error naming the known ones.
  void fields(const YAML::Node& node, const std::string& what,
              std::initializer_list<std::pair<const char*, Setter>> setters) const {
    fields(node, what, setters, nullptr);
  }
  /// The same, and a key none of `setters` knows goes to `other` (when set), which returns false
  /// when it does not know the key either.
  void fields(const YAML::Node& node, const std::string& what,
              std::initializer_list<std::pair<const char*, Setter>> setters,
              const std::function<bool(const std::string& key, const YAML::Node& value)>& other) const {
    if (!node.IsMap()) fail(node, what + " must be a map of keys");
    no_repeated_keys(node, what);
    for (const auto& item : node) {
      const std::string key = as<std::string>(item.first, what + " key");
      const Setter* setter = nullptr;
      for (const auto& [name, s] : setters)
        if (key == name) setter = &s;
      if (!setter && other) {
        try {
          if (other(key, item.second)) continue;
        } catch (const YAML::Exception&) {
          fail(item.second, what + "." + key + " has the wrong type");
        }
      }
      if (!setter) {
        std::string known;
        for (const auto& [name, s] : setters) known += (known.empty() ? "" : ", ") + std::string(name);
        fail(item.first, "unknown key '" + key + "' in " + what + " (known: " + known + ")");
      }
      try {
        (*setter)(item.second);
      } catch (const YAML::Exception&) {
        fail(item.second, what + "." + key + " has the wrong type");
      }
    }
  }

  /// Fails at the first key of the map `node` not among `keys`, naming it and the known ones: a
  /// misspelt key must not be dropped without a word.
  void known_keys(const YAML::Node& node, const std::string& what, std::initializer_list<const char*> keys) const {
    if (!node.IsMap()) fail(node, what + " must be a map of keys");
    no_repeated_keys(node, what);
    for (const auto& item : node) {
      const std::string key = as<std::string>(item.first, what + " key");
      bool known = false;
      for (const char* k : keys) known = known || key == k;
      if (known) continue;
      std::string list;
      for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(item.first, "unknown key '" + key + "' in " + what + " (known: " + list + ")");
    }
  }

  /// yaml-cpp keeps both entries of a key given twice, and a reader would take one of them silently:
  /// a repeated key is an error at its second place, naming the first.
  void no_repeated_keys(const YAML::Node& node, const std::string& what) const {
    std::unordered_map<std::string, int> seen;  // key → line; hashed: a sphere file may list 1e5 links
    for (const auto& item : node) {
      if (!item.first.IsScalar()) continue;  // reported as a wrong key type by the caller
      const std::string key = item.first.Scalar();
      const auto [at, fresh] = seen.emplace(key, item.first.Mark().line + 1);
      if (!fresh)
        fail(item.first,
             "key '" + key + "' appears twice in " + what + " (first at line " + std::to_string(at->second) + ")");
    }
  }

  // Setters for fields(): each writes one typed value.
  Setter real(double& out) const {
    return [&out](const YAML::Node& n) { out = n.as<double>(); };
  }
  Setter integer(int& out) const {
    return [&out](const YAML::Node& n) { out = n.as<int>(); };
  }
  /// A count: yaml-cpp refuses a minus sign or a fraction for an unsigned type (it takes `+1` and hex).
  Setter count(std::size_t& out) const {
    return [&out](const YAML::Node& n) { out = n.as<std::size_t>(); };
  }
  Setter flag(bool& out) const {
    return [&out](const YAML::Node& n) { out = n.as<bool>(); };
  }
  Setter name(std::string& out) const {
    return [&out](const YAML::Node& n) { out = n.as<std::string>(); };
  }
  Setter names(std::vector<std::string>& out) const {
    return [&out](const YAML::Node& n) { out = n.as<std::vector<std::string>>(); };
  }
  /// A file path; a relative one is taken from the folder of the file being read.
  Setter path(std::string& out) const {
    return [this, &out](const YAML::Node& n) {
      const std::filesystem::path p(n.as<std::string>());
      out = p.is_absolute() ? p.string() : (std::filesystem::path(file_).parent_path() / p).string();
    };
  }

  /// Runs f; a yaml-cpp exception that escapes it (a value of the wrong kind somewhere not checked
  /// field by field) becomes Error at the line yaml-cpp names.
  template <class F>
  auto guarded(F&& f) const {
    try {
      return f();
    } catch (const YAML::Exception& e) {
      throw Error(file_ + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
  }

 private:
  std::string file_;
  YAML::Node root_;
};

}  // namespace contactfuse

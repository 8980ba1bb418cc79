// JSON files: read with the file named in every error, typed field access
// whose errors name the field's path ("frames[3].legs[1].u_camera"), and
// atomic writes (a temporary file in the same folder, then a rename).
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "scenes/geometry.h"

namespace sgcal {

// Limits on what sgcal reads (docs/limits.md).
inline constexpr std::uintmax_t kMaxJsonBytes = 512ull << 20;  // 512 MiB
inline constexpr int kMaxJsonDepth = 64;                       // nesting levels

// The bytes of an input file: InputError naming the file when it does not
// exist, is not a regular file (a folder, FIFO or device), or is larger than
// `max_bytes`; `what` says what was expected ("a scene file").
std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

// Reads a JSON file (ReadInputFile, at most kMaxJsonBytes). InputError naming
// the file when it cannot be read, is not valid JSON (numbers out of range
// included), nests deeper than kMaxJsonDepth, or, when `format` is not
// empty, is not an object whose "format" is `format`.
nlohmann::json ReadJsonFile(const std::string& path, const std::string& format = "");

// Writes `content` to `path` atomically: a reader sees the old file or the
// whole new one. RunError when it cannot.
void WriteTextFileAtomic(const std::string& path, const std::string& content);

// A value for an error message: its JSON text, cut to `max_chars`.
std::string ShortJson(const nlohmann::json& value, size_t max_chars = 60);

// Typed access to the fields of one JSON file; every error is an InputError
// "FILE: field 'PATH': expected E, got G".
struct JsonReader {
  std::string file;

  // Member `key` of the object `j` found at `path` ("" for the top level).
  const nlohmann::json& Get(const nlohmann::json& j, const std::string& key, const std::string& path) const;
  bool Has(const nlohmann::json& j, const std::string& key) const { return j.is_object() && j.contains(key); }
  double Number(const nlohmann::json& j, const std::string& path) const;  // finite
  int Integer(const nlohmann::json& j, const std::string& path) const;
  std::string String(const nlohmann::json& j, const std::string& path) const;
  // A string that will name a file or folder: PortableNameProblem (scenes/errors.h) must find nothing.
  std::string Name(const nlohmann::json& j, const std::string& path) const;
  Vec3 Vector3(const nlohmann::json& j, const std::string& path) const;
  Eigen::Matrix3d Matrix3(const nlohmann::json& j, const std::string& path) const;  // 3 rows of 3
  Eigen::Matrix4d Matrix4(const nlohmann::json& j, const std::string& path) const;  // 4 rows of 4
  // An object with "format": `format` and "version": `version`.
  void CheckFormat(const nlohmann::json& root, const std::string& format, int version) const;
};

// Row-major matrices and vectors as JSON arrays (conventions.md).
nlohmann::json ToJson(const Vec3& v);
nlohmann::json ToJson(const Eigen::Matrix3d& m);
nlohmann::json ToJson(const Eigen::Matrix4d& m);

}  // namespace sgcal

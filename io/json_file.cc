#include "io/json_file.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "io/atomic_file.h"
#include "scenes/errors.h"

namespace sgcal {

namespace fs = std::filesystem;
using nlohmann::json;

nlohmann::json ReadJsonFile(const std::string& path, const std::string& format) {
  std::ifstream in(path);
  if (!in)
    throw InputError(fmt::format("{}: cannot open (expected {} JSON file)", path,
                                 format.empty() ? std::string("a") : "an " + format));
  std::stringstream ss;
  ss << in.rdbuf();
  json j;
  try {
    j = json::parse(ss.str());
  } catch (const json::exception& e) {  // syntax errors, and numbers out of range (1e999)
    throw InputError(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
  if (!format.empty() && (!j.is_object() || j.value("format", "") != format))
    throw InputError(path, "format", "\"" + format + "\"",
                     j.is_object() && j.contains("format") ? ShortJson(j["format"]) : "nothing");
  return j;
}

void WriteTextFileAtomic(const std::string& path, const std::string& content) {
  const std::string tmp = TemporaryPathBeside(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw RunError(fmt::format("{}: cannot write", path));
    }
  }
  CommitTemporary(tmp, path);
}

std::string ShortJson(const json& value, size_t max_chars) {
  std::string s = value.dump();
  return s.size() > max_chars ? s.substr(0, max_chars > 3 ? max_chars - 3 : 0) + "..." : s;
}

const json& JsonReader::Get(const json& j, const std::string& key, const std::string& path) const {
  if (!j.is_object()) throw InputError(file, path.empty() ? "(top level)" : path, "an object", ShortJson(j));
  auto it = j.find(key);
  if (it == j.end()) throw InputError(file, path + (path.empty() ? "" : ".") + key, "the field", "nothing (missing)");
  return *it;
}

double JsonReader::Number(const json& j, const std::string& path) const {
  if (!j.is_number()) throw InputError(file, path, "a number", ShortJson(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InputError(file, path, "a finite number", ShortJson(j));
  return v;
}

int JsonReader::Integer(const json& j, const std::string& path) const {
  if (!j.is_number_integer()) throw InputError(file, path, "an integer", ShortJson(j));
  return j.get<int>();
}

std::string JsonReader::String(const json& j, const std::string& path) const {
  if (!j.is_string()) throw InputError(file, path, "a string", ShortJson(j));
  return j.get<std::string>();
}

Vec3 JsonReader::Vector3(const json& j, const std::string& path) const {
  if (!j.is_array() || j.size() != 3) throw InputError(file, path, "3 numbers", ShortJson(j));
  Vec3 v;
  for (int i = 0; i < 3; ++i) v[i] = Number(j[static_cast<size_t>(i)], fmt::format("{}[{}]", path, i));
  return v;
}

Eigen::Matrix3d JsonReader::Matrix3(const json& j, const std::string& path) const {
  if (!j.is_array() || j.size() != 3) throw InputError(file, path, "3 rows of 3 numbers", ShortJson(j));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) m.row(r) = Vector3(j[static_cast<size_t>(r)], fmt::format("{}[{}]", path, r)).transpose();
  return m;
}

Eigen::Matrix4d JsonReader::Matrix4(const json& j, const std::string& path) const {
  if (!j.is_array() || j.size() != 4) throw InputError(file, path, "4 rows of 4 numbers", ShortJson(j));
  Eigen::Matrix4d m;
  for (size_t r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4) throw InputError(file, path, "4 rows of 4 numbers", ShortJson(j));
    for (size_t c = 0; c < 4; ++c)
      m(static_cast<int>(r), static_cast<int>(c)) = Number(j[r][c], fmt::format("{}[{}][{}]", path, r, c));
  }
  return m;
}

void JsonReader::CheckFormat(const json& root, const std::string& format, int version) const {
  if (!root.is_object()) throw InputError(file, "(top level)", "an object", ShortJson(root));
  const std::string f = String(Get(root, "format", ""), "format");
  if (f != format) throw InputError(file, "format", "\"" + format + "\"", "\"" + f + "\"");
  const int v = Integer(Get(root, "version", ""), "version");
  if (v != version) throw InputError(file, "version", std::to_string(version), std::to_string(v));
}

json ToJson(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json ToJson(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

json ToJson(const Eigen::Matrix4d& m) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2), m(r, 3)}));
  return rows;
}

}  // namespace sgcal

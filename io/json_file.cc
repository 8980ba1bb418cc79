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

std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(fmt::format("{}: cannot open (expected {})", path, what));
  // FIFOs, devices (/dev/zero) and folders would hang, exhaust memory or fail obscurely.
  if (!fs::is_regular_file(st)) throw InputError(fmt::format("{}: not a regular file (expected {})", path, what));
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(fmt::format("{}: cannot open (expected {}): {}", path, what, ec.message()));
  if (size > max_bytes)
    throw InputError(fmt::format("{}: {} bytes, more than the {} bytes sgcal reads for {} (docs/limits.md)", path, size,
                                 max_bytes, what));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open (expected {})", path, what));
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size)
    throw InputError(fmt::format("{}: cannot read the whole file (expected {})", path, what));
  return text;
}

nlohmann::json ReadJsonFile(const std::string& path, const std::string& format) {
  const std::string text =
      ReadInputFile(path, kMaxJsonBytes, format.empty() ? std::string("a JSON file") : "an " + format + " JSON file");
  json j;
  try {
    // Nesting deeper than kMaxJsonDepth is refused while parsing: nothing sgcal reads nests that deep,
    // and a value of 100,000 nested arrays would overflow the stack when printed.
    j = json::parse(text, [&](int depth, json::parse_event_t, json&) {
      if (depth > kMaxJsonDepth)
        throw InputError(fmt::format("{}: not valid sgcal JSON: nested deeper than {} levels (docs/limits.md)", path,
                                     kMaxJsonDepth));
      return true;
    });
  } catch (const json::exception& e) {  // syntax errors, and numbers out of range (1e999)
    throw InputError(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
  if (!format.empty() && (!j.is_object() || !j.contains("format") || !j["format"].is_string() ||
                          j["format"].get_ref<const std::string&>() != format))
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
  // Containers are described, never dumped whole (they may be huge).
  if (value.is_array()) {
    if (value.empty()) return "[]";
    bool flat = value.size() <= 16;
    for (const json& v : value) flat = flat && v.is_primitive();
    if (!flat) return fmt::format("an array of {} elements", value.size());
  } else if (value.is_object()) {
    return value.empty() ? "{}" : fmt::format("an object with {} keys", value.size());
  } else if (value.is_string() && value.get_ref<const std::string&>().size() > max_chars) {
    return json(value.get_ref<const std::string&>().substr(0, max_chars)).dump(-1, ' ', false, json::error_handler_t::replace) + "...";
  }
  std::string s = value.dump(-1, ' ', false, json::error_handler_t::replace);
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
  // Range-checked before narrowing: 4294967297 is not leg 1.
  const bool fits = j.is_number_unsigned() ? j.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT32_MAX)
                                           : j.get<std::int64_t>() >= INT32_MIN && j.get<std::int64_t>() <= INT32_MAX;
  if (!fits) throw InputError(file, path, "an integer in -2147483648..2147483647", ShortJson(j));
  return static_cast<int>(j.get<std::int64_t>());
}

std::string JsonReader::String(const json& j, const std::string& path) const {
  if (!j.is_string()) throw InputError(file, path, "a string", ShortJson(j));
  return j.get<std::string>();
}

std::string JsonReader::Name(const json& j, const std::string& path) const {
  const std::string s = String(j, path);
  if (const std::string bad = PortableNameProblem(s); !bad.empty()) throw InputError(file, path, kPortableNameRule, bad);
  return s;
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

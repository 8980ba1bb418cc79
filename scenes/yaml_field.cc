#include "scenes/yaml_field.h"

#include <cmath>
#include <set>

#include <fmt/format.h>

#include "scenes/errors.h"

namespace sgcal {

YamlField YamlField::Parse(const std::string& text, const std::string& file) {
  try {
    return YamlField(YAML::Load(text), "", file);
  } catch (const YAML::ParserException& e) {
    throw InputError(fmt::format("{}:{}:{}: not valid YAML: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

bool YamlField::has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

YamlField YamlField::operator[](const std::string& key) const {
  const std::string path = path_.empty() ? key : path_ + "." + key;
  if (!node_.IsMap()) return YamlField(YAML::Node(YAML::NodeType::Undefined), path, file_);
  return YamlField(node_[key], path, file_);
}

YamlField YamlField::operator[](size_t index) const {
  const std::string path = fmt::format("{}[{}]", path_, index);
  if (!node_.IsSequence() || index >= node_.size())
    return YamlField(YAML::Node(YAML::NodeType::Undefined), path, file_);
  return YamlField(node_[index], path, file_);
}

YamlField YamlField::Find(const std::string& relative_path) const {
  YamlField where = *this;
  std::string rest = relative_path;
  while (!rest.empty()) {
    const size_t cut = rest.find_first_of(".[");
    if (cut == 0 && rest[0] == '[') {
      const size_t close = rest.find(']');
      if (close == std::string::npos) break;
      where = where[static_cast<size_t>(std::stoul(rest.substr(1, close - 1)))];
      rest = rest.substr(close + 1);
    } else if (cut == 0) {
      rest = rest.substr(1);
    } else {
      where = where[rest.substr(0, cut)];
      rest = cut == std::string::npos ? "" : rest.substr(cut);
    }
  }
  return where;
}

void YamlField::FailWithMessage(const std::string& message) const {
  const size_t colon = message.find(": ");
  const std::string field = colon == std::string::npos ? "" : message.substr(0, colon);
  std::string rest = colon == std::string::npos ? message : message.substr(colon + 2);
  if (rest.rfind("expected ", 0) == 0) rest = rest.substr(9);
  const YamlField where = field.empty() ? *this : Find(field);
  const size_t got = rest.rfind(", got ");
  if (got == std::string::npos) where.Fail(rest);
  where.Fail(rest.substr(0, got), rest.substr(got + 6));
}

std::string YamlField::Describe() const {
  if (!node_.IsDefined()) return "nothing (the field is missing)";
  if (node_.IsNull()) return "an empty value";
  if (node_.IsScalar()) return "'" + node_.Scalar() + "'";
  if (node_.IsSequence()) return fmt::format("a list of {} item{}", node_.size(), node_.size() == 1 ? "" : "s");
  if (node_.IsMap()) return "a map";
  return "an unknown YAML node";
}

void YamlField::Fail(const std::string& expected) const { Fail(expected, Describe()); }

void YamlField::Fail(const std::string& expected, const std::string& got) const {
  std::string field = path_.empty() ? "(document)" : path_;
  if (node_.IsDefined() && node_.Mark().line >= 0) field += fmt::format("' (line {})", node_.Mark().line + 1);
  else field += "'";
  throw InputError(fmt::format("{}: field '{}: expected {}, got {}", file_, field, expected, got));
}

double YamlField::Double() const {
  if (!node_.IsDefined() || !node_.IsScalar()) Fail("a number");
  double v = 0.0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    Fail("a number");
  }
  if (!std::isfinite(v)) Fail("a finite number");
  return v;
}

double YamlField::PositiveDouble() const {
  const double v = Double();
  if (!(v > 0.0)) Fail("a number > 0");
  return v;
}

double YamlField::DoubleOr(double fallback) const { return node_.IsDefined() ? Double() : fallback; }

int YamlField::Int() const {
  if (!node_.IsDefined() || !node_.IsScalar()) Fail("an integer");
  try {
    return node_.as<int>();
  } catch (const YAML::Exception&) {
    Fail("an integer");
  }
}

std::uint64_t YamlField::UInt64() const {
  if (!node_.IsDefined() || !node_.IsScalar()) Fail("a non-negative integer");
  const std::string& s = node_.Scalar();
  if (s.empty() || s[0] == '-') Fail("a non-negative integer");
  try {
    return node_.as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    Fail("a non-negative integer");
  }
}

std::string YamlField::String() const {
  if (!node_.IsDefined() || !node_.IsScalar()) Fail("a string");
  return node_.Scalar();
}

size_t YamlField::ListSize() const {
  if (!node_.IsDefined() || !node_.IsSequence()) Fail("a list");
  return node_.size();
}

void YamlField::RequireList(size_t n) const {
  if (!node_.IsDefined() || !node_.IsSequence() || node_.size() != n) Fail(fmt::format("a list of {} items", n));
}

std::vector<double> YamlField::Doubles(size_t n) const {
  if (!node_.IsDefined() || !node_.IsSequence() || node_.size() != n) Fail(fmt::format("a list of {} numbers", n));
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = (*this)[i].Double();
  return v;
}

std::vector<int> YamlField::Ints() const {
  const size_t n = ListSize();
  std::vector<int> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = (*this)[i].Int();
  return v;
}

Vec3 YamlField::Vector3() const {
  const auto v = Doubles(3);
  return {v[0], v[1], v[2]};
}

Eigen::Matrix4d YamlField::Matrix4() const {
  if (!node_.IsDefined() || !node_.IsSequence() || node_.size() != 4) Fail("4 rows of 4 numbers");
  Eigen::Matrix4d M;
  for (size_t r = 0; r < 4; ++r) {
    const auto row = (*this)[r].Doubles(4);
    for (size_t c = 0; c < 4; ++c) M(static_cast<int>(r), static_cast<int>(c)) = row[c];
  }
  return M;
}

void YamlField::RequireMap(std::initializer_list<const char*> allowed) const {
  RequireMap(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlField::RequireMap(const std::vector<std::string>& allowed) const {
  if (!node_.IsDefined() || !node_.IsMap()) Fail("a map");
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) {
      const YAML::Mark m = kv.first.Mark();
      throw InputError(fmt::format("{}: field '{}' (line {}): expected keys that are words, got a list or map as a key",
                                   file_, path_.empty() ? "(document)" : path_, m.line + 1));
    }
    const std::string key = kv.first.Scalar();
    // yaml-cpp keeps the first of two equal keys: a silent edit lost. Refuse it.
    if (!seen.insert(key).second) {
      const YAML::Mark m = kv.first.Mark();
      throw InputError(fmt::format("{}: field '{}' (line {}): expected each key once, got a second '{}'", file_,
                                   path_.empty() ? key : path_ + "." + key, m.line + 1, key));
    }
    bool known = false;
    for (const std::string& a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      (*this)[key].Fail("one of the keys " + list, "an unknown key '" + key + "'");
    }
  }
}

}  // namespace sgcal

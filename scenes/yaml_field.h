// A YAML node that knows where it is (file and field path), so that every
// error names the file, the field and what was expected versus what was found:
//   scene.yaml: field 'platform.leg.radius_m' (line 12): expected a number > 0, got '-0.01'
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "scenes/geometry.h"

namespace sgcal {

class YamlField {
 public:
  YamlField(YAML::Node node, std::string path, std::string file)
      : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)) {}

  // Parses YAML text; syntax errors become InputError with the line and column.
  static YamlField Parse(const std::string& text, const std::string& file);

  bool present() const { return node_.IsDefined() && !node_.IsNull(); }
  bool has(const std::string& key) const;
  YamlField operator[](const std::string& key) const;
  YamlField operator[](size_t index) const;
  const std::string& path() const { return path_; }
  // Walks a relative path such as "cameras[1].placement" or "leg.radius_m"
  // ([i] counts from 0) as far as the document has it.
  YamlField Find(const std::string& relative_path) const;
  // Fails with an Options-style message "<field>: expected <E>[, got <G>]",
  // naming <field> relative to this node.
  [[noreturn]] void FailWithMessage(const std::string& message) const;
  const std::string& file() const { return file_; }

  // Typed reads; each throws InputError when the node is missing or of the wrong kind.
  double Double() const;                 // a finite number
  double PositiveDouble() const;         // a finite number > 0
  double DoubleOr(double fallback) const;
  int Int() const;
  std::uint64_t UInt64() const;
  std::string String() const;
  Vec3 Vector3() const;                  // [x, y, z]
  std::vector<double> Doubles(size_t n) const;  // exactly n numbers
  std::vector<int> Ints() const;         // a list of integers
  Eigen::Matrix4d Matrix4() const;       // 4 rows of 4 numbers
  size_t ListSize() const;               // requires a list, returns its length
  void RequireList(size_t n) const;      // a list of exactly n items

  // Requires a map whose keys are all among `allowed` (catches typos).
  void RequireMap(std::initializer_list<const char*> allowed) const;
  void RequireMap(const std::vector<std::string>& allowed) const;

  [[noreturn]] void Fail(const std::string& expected) const;  // "got" describes the node
  [[noreturn]] void Fail(const std::string& expected, const std::string& got) const;

 private:
  std::string Describe() const;
  YAML::Node node_;
  std::string path_;
  std::string file_;
};

}  // namespace sgcal

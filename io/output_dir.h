// Where sgcal writes: output folders that appear complete or not at all, and
// never at the cost of files sgcal did not make (docs/output-folders.md).
//
// StagedOutputDir(OUT, options):
//  - everything is written into a staging folder beside OUT
//    (".NAME.sgcal-staging-PID-N", unique per output) that holds the marker
//    file ".sgcal-output" naming the command; Commit() moves it into place.
//    Without Commit() (an error) the staging folder is removed and OUT is left
//    as it was.
//  - an existing OUT is replaced only when it is empty or holds the marker of
//    the same command (an earlier output of it); any other folder is refused
//    (InputError) unless `force`, when the new entries are moved into OUT
//    beside what is there, replacing only entries of the same names.
//  - OUT may not be, or contain, any of `inputs` (a scene, a dataset, ...).
//  - the parent folder must exist; OUT is never created elsewhere.
//  - staging and half-replaced folders left by a killed run (their marker, a
//    process no longer alive) are removed when the next run for OUT starts.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sgcal {

struct OutputOptions {
  std::string option = "--out";     // the CLI option, for messages
  std::string command;              // what writes it ("render", "run", ...): recorded in the marker
  bool force = false;               // write into a folder that is not an earlier output of `command`
  std::vector<std::string> inputs;  // files and folders the run reads: OUT may not be or contain them
};

inline constexpr const char* kOutputMarker = ".sgcal-output";

class StagedOutputDir {
 public:
  // InputError when OUT is not usable (see above).
  StagedOutputDir(const std::string& out_dir, const OutputOptions& options);
  ~StagedOutputDir();
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  const std::filesystem::path& path() const { return staging_; }  // write here
  std::string file(const std::string& name) const { return (staging_ / name).string(); }
  const std::filesystem::path& final_path() const { return out_; }
  void Commit();  // RunError when the move fails

 private:
  std::filesystem::path out_, staging_;
  OutputOptions options_;
  bool committed_ = false;
};

// A single output file (`option` names it in messages): InputError when it is
// an existing folder, when its folder does not exist, or when it is one of
// `inputs` (the same file by another name included). Removes the temporary
// files that killed runs left beside it (".STEM.tmp-PID.EXT" of a dead PID).
void PrepareOutputFile(const std::string& path, const std::string& option, const std::vector<std::string>& inputs);

// True when a and b name the same file or folder, or b lies inside a.
bool PathContains(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace sgcal

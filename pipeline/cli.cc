#include "pipeline/cli.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "pipeline/calibrate_command.h"
#include "pipeline/compare_command.h"
#include "pipeline/plan_poses_command.h"
#include "pipeline/detect_command.h"
#include "pipeline/import_command.h"
#include "pipeline/log.h"
#include "pipeline/scene_command.h"
#include "pipeline/simulate_command.h"
#include "scenes/errors.h"
#if SGCAL_HAVE_RENDER
#include "pipeline/dataset_command.h"
#include "pipeline/evaluate_detector_command.h"
#include "pipeline/render_command.h"
#include "pipeline/run_command.h"
#endif

#ifndef SGCAL_HAVE_RENDER
#define SGCAL_HAVE_RENDER 1
#endif
#ifndef SGCAL_VERSION
#define SGCAL_VERSION "0.0.0"
#endif

namespace sgcal {

namespace {

// Checks every option of a type gets, whatever the sub-command: numbers must
// be finite (CLI11 reads "nan" and "inf", and its ranges let NaN through), and
// unsigned ones (seeds) must be written as such and fit in 64 bits (CLI11
// would read -1 as 2^64 - 1).
void AddTypeChecks(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) AddTypeChecks(*sub);
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    if (type.rfind("FLOAT", 0) == 0) {
      o->check(CLI::Validator(
          [](std::string& v) {
            char* end = nullptr;
            errno = 0;
            const double d = std::strtod(v.c_str(), &end);
            if (end == v.c_str() || *end != '\0' || !std::isfinite(d) || errno == ERANGE)
              return "expected a finite number, got '" + v + "'";
            return std::string();
          },
          "FINITE"));
    } else if (type.rfind("UINT", 0) == 0) {
      o->check(CLI::Validator(
          [](std::string& v) {
            const bool digits = !v.empty() && v.find_first_not_of("0123456789") == std::string::npos;
            errno = 0;
            if (digits) std::strtoull(v.c_str(), nullptr, 10);
            if (!digits || errno == ERANGE) return "expected an integer in 0..18446744073709551615, got '" + v + "'";
            return std::string();
          },
          "UINT64"));
    }
  }
}

}  // namespace

int RunCli(int argc, char** argv) {
  CLI::App app{
      "sgcal: vision-based kinematic calibration of Stewart-Gough platforms (Renaud et al. 2003), proven end to end "
      "on photoreal synthetic images with exact ground truth.\n"
      "Results go to files and a short summary to stdout; logs and progress to stderr.\n"
      "Exit codes: 0 success, 2 bad usage or bad input, 1 a run that could not succeed.",
      "sgcal"};
  app.set_version_flag("--version", std::string("sgcal ") + SGCAL_VERSION);
  app.require_subcommand(1);
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "More detail on stderr");
  app.add_flag("-q,--quiet", quiet, "Only errors on stderr");
  app.parse_complete_callback([&] { SetLogLevel(quiet ? LogLevel::kQuiet : verbose ? LogLevel::kDebug : LogLevel::kInfo); });
  AddSceneCommand(app);
#if SGCAL_HAVE_RENDER
  AddRenderCommand(app);
#endif
  AddImportCommand(app);
  AddDetectCommand(app);
#if SGCAL_HAVE_RENDER
  AddEvaluateDetectorCommand(app);
#endif
  AddCalibrateCommand(app);
#if SGCAL_HAVE_RENDER
  AddRunCommand(app);
#endif
  AddCompareCommand(app);
  AddSimulateCommand(app);
  AddPlanPosesCommand(app);
#if SGCAL_HAVE_RENDER
  AddDatasetCommand(app);
#endif
  AddTypeChecks(app);

  // The first word that is not a top-level flag must be a sub-command: say which it is not.
  int word = 1;
  while (word < argc && argv[word][0] == '-') ++word;
  std::string names;
  bool known = false;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    names += (names.empty() ? "" : ", ") + sub->get_name();
    known = known || (word < argc && sub->get_name() == argv[word]);
  }
  if (word < argc && !known) {
    std::fprintf(stderr, "sgcal: error: unknown sub-command '%s' (expected one of: %s; see sgcal --help)\n", argv[word],
                 names.c_str());
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message and usage hint to stderr
    return kExitBadInput;
  } catch (const InputError& e) {
    std::fprintf(stderr, "sgcal: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const RunError& e) {
    std::fprintf(stderr, "sgcal: failed: %s\n", e.what());
    return kExitRunFailed;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "sgcal: failed: out of memory\n");
    return kExitRunFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sgcal: failed: %s\n", e.what());
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace sgcal

#include "pipeline/cli.h"

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "pipeline/calibrate_command.h"
#include "pipeline/compare_command.h"
#include "pipeline/detect_command.h"
#include "pipeline/import_command.h"
#include "pipeline/log.h"
#include "pipeline/scene_command.h"
#include "pipeline/simulate_command.h"
#include "scenes/errors.h"
#if SGCAL_HAVE_RENDER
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

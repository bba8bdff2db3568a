/// @file
/// hosmo's command line as a library call (run_main), so that tests drive
/// every verb in-process.  Exit codes: 0 ok, 2 bad input or usage, 1 failure.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/io/output.hpp"

namespace hosmo::cli {
bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) != 0; }
std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> v;
  std::size_t p = 0;
  while (true) {
    const std::size_t q = s.find(',', p);
    v.push_back(s.substr(p, q == std::string::npos ? std::string::npos : q - p));
    if (q == std::string::npos) return v;
    p = q + 1;
  }
}
}  // namespace hosmo::cli

namespace hosmo::cli {

int run_main(int argc, char** argv) {
  CLI::App app{
      "hosmo: actuator fault diagnosis of robot manipulators with higher-order sliding-mode "
      "observers.\nStages: identify (model.yaml) -> tune/export (observer.yaml) -> observe.\n"
      "Run 'hosmo VERB --help' for a verb's options and an example.",
      "hosmo"};
  app.set_version_flag("--version", std::string("hosmo ") + HOSMO_VERSION);
  app.require_subcommand(1);
  Action action;
  add_simulate(app, action);
  add_identify(app, action);
  add_predict(app, action);
  add_excite(app, action);
  add_tune(app, action);
  add_export(app, action);
  add_observe(app, action);
  add_evaluate(app, action);
  add_report(app, action);
  install_cleanup_handlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    return action ? action() : 2;
  } catch (const hosmo::InputError& e) {
    std::cerr << "hosmo: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hosmo: failure: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace hosmo::cli

// wsmoe: wake-sleep mixtures of experts from the command line.
#include <iostream>

#include "cli/commands.hpp"
#include "cli/isa.hpp"
#include "experiment/version.hpp"

int main(int argc, char** argv) {
  // The portable build runs the widest of its variants this CPU runs (cli/isa.hpp); returns here otherwise.
  if (const int refused = wsmoe::cli::exec_widest_variant(argv)) return refused;
  CLI::App app{"wsmoe " + wsmoe::version() + ": wake-sleep mixtures of experts"};
  app.set_version_flag("--version", wsmoe::version() + " (" + wsmoe::git_commit() + ", " + wsmoe::build_kind() + ")");
  app.require_subcommand(1);
  std::function<int()> dispatch;
  wsmoe::cli::register_commands(app, dispatch);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // bad input
  }
  return dispatch ? dispatch() : 2;
}

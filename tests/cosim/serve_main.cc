// A minimal `aeroblocks` with only the serve command, so the co-simulation tests can run the
// real command in child processes before (and independently of) the full CLI.
#include <iostream>

#include "editor-cli/commands.h"
#include "runtime/core/errors.h"

int main(int argc, char** argv) {
  CLI::App app("aeroblocks (serve only, for tests)");
  app.require_subcommand(1);
  aeroblocks::cli::add_cosim_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const aeroblocks::InputError& e) {
    std::cerr << "error: " << e.what() << std::endl;
    return 2;
  } catch (const aeroblocks::RunError& e) {
    std::cerr << "error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

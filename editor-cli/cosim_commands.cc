// `aeroblocks serve`: hosts blocks for diagrams that mark them "remote" (docs/cosim.md).
#include <iostream>
#include <memory>
#include <string>

#include "cosim/remote_block.h"
#include "cosim/server.h"
#include "editor-cli/commands.h"
#include "runtime/core/errors.h"

namespace aeroblocks::cli {

void add_cosim_commands(CLI::App& app) {
  // Every command of this program (run above all) can then host a block remotely.
  cosim::install_remote_blocks();
  struct Options {
    int port = 0;
    std::string bind = "127.0.0.1";
    bool once = false;
    double handshake_timeout_s = 10.0;
    std::string data_dir;
  };
  auto options = std::make_shared<Options>();
  CLI::App* serve = app.add_subcommand(
      "serve",
      "Host blocks for remote diagrams: a diagram block with \"remote\": {\"host\", \"port\", \"timeout_s\"} "
      "runs here, stepped over TCP in lockstep with the client's simulation");
  serve->add_option("--port,-p", options->port, "TCP port to listen on (0: any free port, printed at start)")
      ->required()
      ->check(CLI::Range(0, 65535));
  serve->add_option("--bind", options->bind,
                    "address to listen on (127.0.0.1: this machine only; 0.0.0.0: every interface)")
      ->capture_default_str();
  serve->add_flag("--once", options->once, "serve one client, then exit (exit status 1 if its session failed)");
  serve->add_option("--handshake-timeout", options->handshake_timeout_s,
                    "seconds a connected client has to send its handshake")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  serve->add_option("--data-dir", options->data_dir,
                    "directory of reference data files (\"reference\": \"bact\"); default $AEROBLOCKS_DATA_DIR, "
                    "then the built-in one");
  serve->callback([options] {
    cosim::ServerOptions server_options;
    server_options.bind_address = options->bind;
    server_options.port = options->port;
    server_options.once = options->once;
    server_options.handshake_timeout_s = options->handshake_timeout_s;
    if (!options->data_dir.empty()) server_options.data_dirs = {options->data_dir};
    server_options.stop_on_signals = true;
    cosim::Server server(server_options);
    // The first line is machine-readable: scripts and tests read the port from it.
    std::cout << "aeroblocks serve: listening on " << server.address() << std::endl;
    const cosim::ServeSummary summary = server.run();
    std::cout << "aeroblocks serve: stopped after " << summary.sessions_ok << " clean and "
              << summary.sessions_failed << " failed sessions" << std::endl;
    if (options->once && summary.sessions_failed > 0) {
      throw RunError("the client's session failed: " + summary.last_error);
    }
  });
}

}  // namespace aeroblocks::cli

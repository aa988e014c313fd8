// The co-simulation server behind `aeroblocks serve`: listens on one TCP port, and for each
// client builds the requested block from the registry, checks the handshake, and steps the
// block on request (each client in its own thread, with its own block instance). A client
// that fails (dies, stalls, sends garbage) ends its own session only; the server goes on.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace aeroblocks::cosim {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";  // "0.0.0.0" listens on every interface
  int port = 0;                            // 0: any free port (read it back with port())
  bool once = false;                       // serve one client, then return
  double handshake_timeout_s = 10.0;       // a connected client must say HELLO within this
  // Where "reference": "bact" is looked up; empty: $AEROBLOCKS_DATA_DIR, then the built-in
  // data directory.
  std::vector<std::filesystem::path> data_dirs;
  std::function<void(const std::string&)> log;  // one line per event; empty: stderr
  bool stop_on_signals = false;                 // SIGINT/SIGTERM stop run() (the CLI)
};

struct ServeSummary {
  int sessions_ok = 0;
  int sessions_failed = 0;
  std::string last_error;  // of the last failed session
};

class Server {
 public:
  // Binds and listens. RunError if the address is in use or cannot be bound, InputError
  // (field "--bind") if bind_address is not an IP address.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;
  std::string address() const;  // "127.0.0.1:5555"

  // Serves until stop() (or, with `once`, until the first client's session ends). Joins
  // every session thread before returning.
  ServeSummary run();
  // Thread-safe; ends run() and interrupts the sessions in progress.
  void stop();

  struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace aeroblocks::cosim

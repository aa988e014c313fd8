// Channel's Asio state, shared by channel.cc and server.cc (which accepts sockets into it).
#pragma once

#include <asio.hpp>

#include <string>

#include "cosim/channel.h"

namespace aeroblocks::cosim {

struct Channel::Impl {
  asio::io_context io;
  asio::ip::tcp::socket socket{io};
  std::string peer;
};

std::string endpoint_text(const asio::ip::tcp::endpoint& endpoint);

}  // namespace aeroblocks::cosim

// tests/support/scripted_server.h: an HTTP/1.1 server on 127.0.0.1 that answers as a test
// scripts it, for the clients of OpenAI-compatible servers (embeddings, vision-language models).
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace lost3dsg::testing {

using namespace std::chrono_literals;

struct ScriptedRequest {
  std::string method;
  std::string target;
  std::map<std::string, std::string> headers;  // names lower-cased
  std::string body;
};

struct ScriptedReply {
  int status = 200;
  std::string body;
  std::string extra_headers;           // full lines, each ending in "\r\n"
  std::chrono::milliseconds delay{0};  // before answering
};

// An HTTP/1.1 server on 127.0.0.1 (port chosen by the system) in a thread of its own. It answers
// at most `max_requests` requests, one per connection, with `handler(request, number)` after the
// reply's delay (cut short when the client hangs up), and stops by itself after those requests
// or 10 s, or when destroyed.
class ScriptedServer {
 public:
  using Handler = std::function<ScriptedReply(const ScriptedRequest&, int)>;

  ScriptedServer(int max_requests, Handler handler)
      : max_requests_(max_requests), handler_(std::move(handler)) {
    listener_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    if (listener_ < 0 || ::bind(listener_, reinterpret_cast<sockaddr*>(&address), length) != 0 ||
        ::listen(listener_, 8) != 0 ||
        ::getsockname(listener_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
      throw std::runtime_error("test server: cannot listen on 127.0.0.1");
    }
    port_ = ntohs(address.sin_port);
    thread_ = std::thread([this] { serve(); });
  }

  ~ScriptedServer() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    thread_.join();
    ::close(listener_);
  }

  std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_); }

  std::vector<ScriptedRequest> requests() const {
    std::lock_guard lock(mutex_);
    return requests_;
  }

 private:
  void serve() {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    for (int served = 0; served < max_requests_ && std::chrono::steady_clock::now() < deadline;) {
      if (stopping()) return;
      pollfd waiting{listener_, POLLIN, 0};
      if (::poll(&waiting, 1, 50) <= 0) continue;
      const int connection = ::accept(listener_, nullptr, nullptr);
      if (connection < 0) continue;
      const std::optional<ScriptedRequest> request = read_request(connection);
      if (request) {
        {
          std::lock_guard lock(mutex_);
          requests_.push_back(*request);
        }
        const ScriptedReply reply = handler_(*request, served++);
        if (wait_unless_abandoned(connection, reply.delay)) {
          const std::string response =
              "HTTP/1.1 " + std::to_string(reply.status) + " Scripted\r\nContent-Type: " +
              "application/json\r\nContent-Length: " + std::to_string(reply.body.size()) +
              "\r\nConnection: close\r\n" + reply.extra_headers + "\r\n" + reply.body;
          (void)!::send(connection, response.data(), response.size(), MSG_NOSIGNAL);
        }
      }
      ::close(connection);
    }
  }

  // Waits `delay`; false if the client hung up (it timed out) or the server is stopping first.
  bool wait_unless_abandoned(int connection, std::chrono::milliseconds delay) const {
    const auto until = std::chrono::steady_clock::now() + delay;
    while (std::chrono::steady_clock::now() < until) {
      if (stopping()) return false;
      pollfd hangup{connection, POLLIN, 0};
      char byte;
      if (::poll(&hangup, 1, 10) > 0 && ::recv(connection, &byte, 1, MSG_PEEK) <= 0) return false;
    }
    return true;
  }

  bool stopping() const {
    std::lock_guard lock(mutex_);
    return stopping_;
  }

  static std::optional<ScriptedRequest> read_request(int connection) {
    std::string data;
    size_t header_end = std::string::npos, content_length = 0;
    ScriptedRequest request;
    for (;;) {
      pollfd readable{connection, POLLIN, 0};
      if (::poll(&readable, 1, 2000) <= 0) return std::nullopt;
      char buffer[65536];
      const ssize_t got = ::recv(connection, buffer, sizeof buffer, 0);
      if (got <= 0) return std::nullopt;
      data.append(buffer, static_cast<size_t>(got));
      if (header_end == std::string::npos &&
          (header_end = data.find("\r\n\r\n")) != std::string::npos) {
        std::istringstream lines(data.substr(0, header_end));
        std::string line;
        std::getline(lines, line);
        std::istringstream(line) >> request.method >> request.target;
        while (std::getline(lines, line)) {
          if (!line.empty() && line.back() == '\r') line.pop_back();
          const size_t colon = line.find(':');
          if (colon == std::string::npos) continue;
          std::string name = line.substr(0, colon);
          for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
          request.headers[name] = line.substr(line.find_first_not_of(' ', colon + 1));
        }
        if (request.headers.count("content-length")) {
          content_length = std::stoul(request.headers["content-length"]);
        }
      }
      if (header_end != std::string::npos && data.size() >= header_end + 4 + content_length) {
        request.body = data.substr(header_end + 4, content_length);
        return request;
      }
    }
  }

  const int max_requests_;
  const Handler handler_;
  int listener_ = -1;
  int port_ = 0;
  mutable std::mutex mutex_;
  bool stopping_ = false;
  std::vector<ScriptedRequest> requests_;
  std::thread thread_;
};

}  // namespace lost3dsg::testing

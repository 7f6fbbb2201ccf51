// engine/embedding/http_client.cpp: JSON POSTs with libcurl (loaded on first use,
// curl_library.h), retries, bounded replies, keys kept out of messages.
#include "engine/embedding/http_client.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "engine/embedding/curl_library.h"

namespace lost3dsg {
namespace {

using nlohmann::json;

constexpr size_t kMaxReplyBytes = size_t{256} << 20;  // far above any sane batch of vectors

struct CurlDeleter {
  void operator()(CURL* handle) const { curl().easy_cleanup(handle); }
  void operator()(curl_slist* list) const { curl().slist_free_all(list); }
};

// What one POST gave: a status and body, or a transport error.
struct Reply {
  CURLcode transport = CURLE_OK;
  std::string transport_error;
  long status = 0;
  std::string body;
  bool too_large = false;
  std::optional<long> retry_after_seconds;
};

size_t append_body(char* data, size_t size, size_t count, void* user) {
  auto* reply = static_cast<Reply*>(user);
  const size_t bytes = size * count;
  if (reply->body.size() + bytes > kMaxReplyBytes) {
    reply->too_large = true;
    return 0;  // makes curl stop with CURLE_WRITE_ERROR
  }
  reply->body.append(data, bytes);
  return bytes;
}

size_t read_header(char* data, size_t size, size_t count, void* user) {
  auto* reply = static_cast<Reply*>(user);
  const std::string_view line(data, size * count);
  constexpr std::string_view kRetryAfter = "retry-after:";
  if (line.starts_with("HTTP/")) reply->retry_after_seconds.reset();  // a new response begins
  if (line.size() > kRetryAfter.size() &&
      std::equal(kRetryAfter.begin(), kRetryAfter.end(), line.begin(),
                 [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); })) {
    const std::string value(line.substr(kRetryAfter.size()));
    char* end = nullptr;
    const long seconds = std::strtol(value.c_str(), &end, 10);
    if (end != value.c_str() && seconds >= 0) reply->retry_after_seconds = seconds;
  }
  return size * count;
}

}  // namespace

std::string excerpt(std::string_view body) {
  std::string out;
  for (char c : body.substr(0, 200)) out += std::isprint(static_cast<unsigned char>(c)) ? c : ' ';
  if (body.size() > 200) out += "...";
  return out.empty() ? "(empty body)" : out;
}

namespace {

// The error message servers put in their replies: OpenAI {"error": {"message": ...}}, llama.cpp
// and Ollama {"error": "..."}, FastAPI (vLLM) {"detail": ...}, others {"message": ...}.
std::string server_message(const std::string& body) {
  const json j = json::parse(body, nullptr, false);
  if (j.is_object()) {
    if (const auto e = j.find("error"); e != j.end()) {
      if (e->is_string()) return e->get<std::string>();
      if (e->is_object() && e->contains("message") && (*e)["message"].is_string()) {
        return (*e)["message"].get<std::string>();
      }
    }
    for (const char* key : {"message", "detail"}) {
      if (const auto m = j.find(key); m != j.end()) {
        return m->is_string() ? m->get<std::string>() : excerpt(m->dump());
      }
    }
  }
  return excerpt(body);
}

bool retryable_transport(CURLcode code) {
  switch (code) {
    case CURLE_OPERATION_TIMEDOUT:
    case CURLE_COULDNT_CONNECT:
    case CURLE_SEND_ERROR:
    case CURLE_RECV_ERROR:
    case CURLE_GOT_NOTHING:
    case CURLE_PARTIAL_FILE:
      return true;
    default:
      return false;
  }
}

bool retryable_status(long status) { return status == 408 || status == 429 || status >= 500; }

}  // namespace

std::string normalised_base(std::string base) {
  while (!base.empty() && base.back() == '/') base.pop_back();
  if (base.ends_with("/v1")) base.resize(base.size() - 3);
  while (!base.empty() && base.back() == '/') base.pop_back();
  return base;
}

namespace {

// One curl handle set up for the endpoint, reused (with its connection) by the requests of one
// embed() call. Not movable: curl keeps a pointer to `error`.
struct Connection {
  Connection(const std::string& endpoint, const HttpPolicy& config, const std::string& api_key) {
    if (!handle) throw HttpError(endpoint + ": no curl handle", 0);
    curl_slist* list = curl().slist_append(nullptr, "Content-Type: application/json");
    list = curl().slist_append(list, "Accept: application/json");
    list = curl().slist_append(list, "Expect:");  // no 100-continue round trip
    if (!api_key.empty())
      list = curl().slist_append(list, ("Authorization: Bearer " + api_key).c_str());
    headers.reset(list);
    CURL* h = handle.get();
    curl().easy_setopt(h, CURLOPT_URL, endpoint.c_str());
    curl().easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http,https");
    curl().easy_setopt(h, CURLOPT_HTTPHEADER, headers.get());
    curl().easy_setopt(h, CURLOPT_USERAGENT, "lost3dsg");
    curl().easy_setopt(h, CURLOPT_ACCEPT_ENCODING, "");
    curl().easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
    curl().easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS,
                       static_cast<long>(config.connect_timeout.count()));
    curl().easy_setopt(h, CURLOPT_TIMEOUT_MS, static_cast<long>(config.request_timeout.count()));
    curl().easy_setopt(h, CURLOPT_WRITEFUNCTION, append_body);
    curl().easy_setopt(h, CURLOPT_HEADERFUNCTION, read_header);
    curl().easy_setopt(h, CURLOPT_ERRORBUFFER, error);
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  std::unique_ptr<CURL, CurlDeleter> handle{curl().easy_init()};
  std::unique_ptr<curl_slist, CurlDeleter> headers;
  char error[CURL_ERROR_SIZE] = {};
};

// `text` with every occurrence of `key` replaced: a server's error message may echo the
// Authorization header it was sent.
std::string without_key(std::string text, const std::string& key) {
  if (key.empty()) return text;
  constexpr std::string_view kShown = "[key]";
  for (std::size_t at = text.find(key); at != std::string::npos;
       at = text.find(key, at + kShown.size())) {
    text.replace(at, key.size(), kShown);
  }
  return text;
}

// POSTs `body` until it succeeds, fails for good (HttpError prefixed with `where`) or
// the retries run out. Returns the successful reply.
Reply post_with_retries(Connection& connection, const std::string& body, const HttpPolicy& config,
                        const std::string& api_key, const std::string& api_key_env,
                        const std::string& where) {
  CURL* h = connection.handle.get();
  curl().easy_setopt(h, CURLOPT_POSTFIELDS, body.c_str());
  curl().easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  for (int attempt = 0;; ++attempt) {
    Reply reply;
    connection.error[0] = '\0';
    curl().easy_setopt(h, CURLOPT_WRITEDATA, &reply);
    curl().easy_setopt(h, CURLOPT_HEADERDATA, &reply);
    reply.transport = curl().easy_perform(h);
    if (reply.transport == CURLE_OK) curl().easy_getinfo(h, CURLINFO_RESPONSE_CODE, &reply.status);
    std::string problem;
    bool retry = false;
    if (reply.too_large) {
      problem = "reply larger than " + std::to_string(kMaxReplyBytes >> 20) + " MiB";
    } else if (reply.transport == CURLE_OPERATION_TIMEDOUT) {
      problem = "timed out (connect timeout " + std::to_string(config.connect_timeout.count()) +
                " ms, request timeout " + std::to_string(config.request_timeout.count()) + " ms)";
      retry = true;
    } else if (reply.transport != CURLE_OK) {
      problem = std::string(curl().easy_strerror(reply.transport)) +
                (connection.error[0] != '\0' ? std::string(": ") + connection.error : "");
      retry = retryable_transport(reply.transport);
    } else if (reply.status < 200 || reply.status >= 300) {
      problem = "HTTP " + std::to_string(reply.status) + ": " + server_message(reply.body);
      if ((reply.status == 401 || reply.status == 403) && api_key.empty()) {
        problem += api_key_env.empty() ? " (no API key configured)"
                                       : " (environment variable " + api_key_env + " is not set)";
      }
      retry = retryable_status(reply.status);
    } else {
      return reply;
    }
    if (!retry || attempt == config.max_retries) {
      if (attempt > 0) problem += " (after " + std::to_string(attempt + 1) + " attempts)";
      throw HttpError(where + without_key(problem, api_key), reply.status);
    }
    auto wait = std::min(config.max_backoff,
                         config.initial_backoff * (int64_t{1} << std::min(attempt, 20)));
    if (reply.retry_after_seconds) {
      wait =
          std::min(config.max_backoff, std::max<std::chrono::milliseconds>(
                                           wait, std::chrono::seconds(*reply.retry_after_seconds)));
    }
    std::this_thread::sleep_for(wait);
  }
}

// `url` as libcurl's parser reads it, freed whatever happens; `parsed` false when it is no URL.
struct UrlHandle {
  explicit UrlHandle(const std::string& url)
      : parsed(handle && curl().url_set(handle.get(), CURLUPART_URL, url.c_str(), 0) == CURLUE_OK) {
  }
  std::unique_ptr<CURLU, void (*)(CURLU*)> handle{curl().url(), curl().url_cleanup};
  const bool parsed;
  // Whether `part` is present (libcurl answers CURLUE_NO_USER, CURLUE_NO_QUERY, ... when not).
  bool has(CURLUPart part) const {
    char* value = nullptr;
    const bool present = curl().url_get(handle.get(), part, &value, 0) == CURLUE_OK;
    curl().free(value);
    return present;
  }
};

}  // namespace

std::string url_without_secrets(const std::string& url) {
  const UrlHandle u(url);
  if (!u.parsed) return "(a URL that cannot be parsed)";
  for (CURLUPart part :
       {CURLUPART_USER, CURLUPART_PASSWORD, CURLUPART_OPTIONS, CURLUPART_QUERY, CURLUPART_FRAGMENT})
    curl().url_set(u.handle.get(), part, nullptr, 0);
  char* text = nullptr;
  if (curl().url_get(u.handle.get(), CURLUPART_URL, &text, 0) != CURLUE_OK) {
    return "(a URL that cannot be parsed)";
  }
  std::string shown(text);
  curl().free(text);
  return shown;
}

void refuse_secrets_in_url(const std::string& url, const std::string& api_key_env,
                           const std::string& what, const std::string& key_option) {
  const UrlHandle u(url);
  if (!u.parsed) return;  // not a URL: the caller's own checks say so
  const bool credentials = u.has(CURLUPART_USER) || u.has(CURLUPART_PASSWORD);
  if (!credentials && !u.has(CURLUPART_QUERY)) return;
  throw std::invalid_argument(
      what + ": the URL " + url_without_secrets(url) + " carries " +
      (credentials ? "credentials" : "a query") +
      ", which would be printed and stored with the model id; give the server's root URL and put "
      "the key in the environment variable " +
      (api_key_env.empty() ? "named by " + key_option : api_key_env) +
      " (sent as Authorization: Bearer)");
}

std::string api_key_from(const std::string& name) {
  if (name.empty()) return "";
  const char* key = std::getenv(name.c_str());
  return key != nullptr ? key : "";
}

struct JsonPoster::Link {
  Link(const std::string& endpoint, const HttpPolicy& policy, const std::string& api_key)
      : connection(endpoint, policy, api_key) {}
  Connection connection;
};

JsonPoster::JsonPoster(const std::string& endpoint, const HttpPolicy& policy, std::string api_key,
                       std::string api_key_env)
    : link_(std::make_unique<Link>(endpoint, policy, api_key)),
      policy_(policy),
      api_key_(std::move(api_key)),
      api_key_env_(std::move(api_key_env)) {}

JsonPoster::~JsonPoster() = default;

HttpReply JsonPoster::post(const std::string& body, const std::string& where) {
  Reply reply = post_with_retries(link_->connection, body, policy_, api_key_, api_key_env_, where);
  return {reply.status, std::move(reply.body)};
}

}  // namespace lost3dsg

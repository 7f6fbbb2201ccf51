// engine/embedding/http_client.h: JSON POSTs to an OpenAI-compatible server with libcurl
// (loaded on first use, curl_library.h): retries after HTTP 408, 429 and 5xx, a timeout or a
// failed connection (waiting at least what Retry-After asks), a reply of at most 256 MiB, and
// the API key never in a message. The embedding encoder (http_encoder.h) and the
// vision-language model adapter (ingest/vlm_adapter.h) post through it.
#pragma once

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

namespace lost3dsg {

//! How a poster waits and retries.
struct HttpPolicy {
  std::chrono::milliseconds connect_timeout{5000};
  //! Limit for one whole request (connect, send, wait, receive).
  std::chrono::milliseconds request_timeout{60000};
  //! Further attempts after HTTP 408, 429 or 5xx, a timeout or a failed connection.
  int max_retries = 3;
  //! Wait before the first retry, doubled before each next one (at least Retry-After), at most
  //! max_backoff.
  std::chrono::milliseconds initial_backoff{500};
  std::chrono::milliseconds max_backoff{8000};
};

//! A request that failed for good. what() names where it went, the HTTP status or transport
//! error and the server's own error message.
class HttpError : public std::runtime_error {
 public:
  HttpError(const std::string& message, long status)
      : std::runtime_error(message), status_(status) {}
  //! HTTP status of the last reply; 0 if there was none (timeout, no connection, bad config).
  long status() const { return status_; }

 private:
  long status_;
};

//! A successful (2xx) reply.
struct HttpReply {
  long status = 0;
  std::string body;
};

//! One connection to `endpoint`, reused by its posts. Not thread-safe: one poster a thread.
class JsonPoster {
 public:
  //! `api_key` is sent as "Authorization: Bearer <key>" (no header when empty); `api_key_env`
  //! names the variable it came from, for the message of a 401 or 403 without a key.
  JsonPoster(const std::string& endpoint, const HttpPolicy& policy, std::string api_key,
             std::string api_key_env);
  ~JsonPoster();
  JsonPoster(const JsonPoster&) = delete;
  JsonPoster& operator=(const JsonPoster&) = delete;

  //! POSTs `body` (JSON) until a 2xx reply, which it returns, or a failure for good: HttpError
  //! whose message is `where` and the problem, a server's text that echoes the key showing
  //! "[key]" instead.
  HttpReply post(const std::string& body, const std::string& where);

 private:
  struct Link;
  std::unique_ptr<Link> link_;
  HttpPolicy policy_;
  std::string api_key_, api_key_env_;
};

//! The printable beginning of a reply body (200 characters), for messages.
std::string excerpt(std::string_view body);

//! A server's root URL without trailing "/" or "/v1".
std::string normalised_base(std::string base);

//! The key in environment variable `name`; "" when `name` is empty or the variable unset.
std::string api_key_from(const std::string& name);

//! `url` without what may be a secret: its user, password, query and fragment (libcurl's URL
//! parser reads it). What messages show of a URL; "(a URL that cannot be parsed)" if it is none.
std::string url_without_secrets(const std::string& url);

//! Throws std::invalid_argument when `url` carries credentials (user or password) or a query
//! (where keys such as ?api_key= travel): a key in a URL is printed, logged and stored. The
//! message begins with `what`, shows url_without_secrets(url) and names `api_key_env`, the
//! environment variable the key belongs in (or the option `key_option` that names one).
void refuse_secrets_in_url(const std::string& url, const std::string& api_key_env,
                           const std::string& what = "embedding server",
                           const std::string& key_option = "embedding_api_key_env");

}  // namespace lost3dsg

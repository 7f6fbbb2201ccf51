// engine/embedding/http_encoder.h: sentence embeddings from an OpenAI-compatible HTTP server.
#pragma once

#include <atomic>
#include <chrono>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/embedding/http_client.h"
#include "engine/embedding/sentence_encoder.h"

namespace lost3dsg {

//! Where and how to reach a `/v1/embeddings` server (llama.cpp, Ollama, vLLM, OpenAI...).
struct HttpEncoderConfig {
  //! Server root, e.g. "http://127.0.0.1:8080" or "https://api.openai.com"; a trailing "/" or
  //! "/v1" is dropped. Requests go to <base_url>/v1/embeddings.
  std::string base_url;
  //! The request's "model", e.g. "text-embedding-3-small" or "nomic-embed-text".
  std::string model;
  //! NAME of the environment variable that holds the API key, read once at construction and
  //! sent as "Authorization: Bearer <key>"; empty name or unset variable: no Authorization header.
  //! The key never appears in messages.
  std::string api_key_env = "LOST3DSG_EMBEDDING_API_KEY";
  //! Expected vector length; 0: whatever the first reply has (later replies must agree).
  int dimension = 0;
  //! Texts per request; a call with more texts sends several requests, in order.
  int max_inputs_per_request = 64;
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

//! A request that failed for good (http_client.h): what() names the endpoint, model, the texts
//! of the failed request (their positions in the embed() call), the HTTP status or transport
//! error and the server's own error message.
using HttpEmbeddingError = HttpError;

//! SentenceEncoder over HTTP (libcurl). Vectors are L2-normalised here, whatever the server does.
//! Texts are sent as they are (invalid UTF-8 bytes become U+FFFD); some servers (OpenAI) reject
//! an empty text with HTTP 400. Thread safety: embed() may be called from several threads at
//! once (one connection per call).
class HttpEncoder final : public SentenceEncoder {
 public:
  //! Throws std::invalid_argument for an empty base_url or model, a base_url that is not
  //! http(s):// or carries credentials or a query (refuse_secrets_in_url), or a non-positive
  //! max_inputs_per_request or timeout, or negative retries. The key is never in a message: a
  //! server's error text that echoes it shows "[key]" instead.
  explicit HttpEncoder(HttpEncoderConfig config);

  //! "http:" + base URL (normalised) + "/" + model.
  const std::string& model_id() const override { return model_id_; }
  //! config.dimension, or the length seen in the first reply; 0 before that.
  int dimension() const override { return dimension_.load(); }
  //! Throws HttpEmbeddingError if a request fails after its retries or a reply is malformed or
  //! of the wrong dimension.
  std::vector<std::vector<float>> embed(std::span<const std::string> texts) override;

  //! The URL requests are POSTed to.
  const std::string& endpoint() const { return endpoint_; }

 private:
  HttpEncoderConfig config_;
  std::string api_key_;
  std::string endpoint_;
  std::string model_id_;
  std::atomic<int> dimension_;
};

}  // namespace lost3dsg

// engine/embedding/http_encoder.cpp: POST /v1/embeddings with libcurl (loaded on first use,
// curl_library.h), retries, reply checks.
#include "engine/embedding/http_encoder.h"

#include "engine/embedding/curl_library.h"
#include "engine/embedding/http_client.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

namespace lost3dsg {
namespace {

using nlohmann::json;

// Checks a reply to a request of out.size() texts and stores its unit vectors in `out`, in
// request order. `dimension` is the expected length, set from this reply if still 0.
void read_vectors(const HttpReply& reply, const std::string& where, bool dimension_configured,
                  std::atomic<int>& dimension, std::span<std::vector<float>> out) {
  const size_t count = out.size();
  const auto malformed = [&](const std::string& why) {
    return HttpEmbeddingError(where + "malformed reply: " + why, reply.status);
  };
  const json answer = json::parse(reply.body, nullptr, false);
  if (answer.is_discarded()) throw malformed("not JSON: " + excerpt(reply.body));
  const auto data = answer.is_object() ? answer.find("data") : answer.end();
  if (!answer.is_object() || data == answer.end() || !data->is_array()) {
    throw malformed("no \"data\" array: " + excerpt(reply.body));
  }
  if (data->size() != count) {
    throw malformed(std::to_string(data->size()) + " vectors for " + std::to_string(count) +
                    " texts");
  }
  std::vector<bool> seen(count, false);
  for (size_t i = 0; i < count; ++i) {
    const json& item = (*data)[i];
    if (!item.is_object()) throw malformed("data[" + std::to_string(i) + "] is not an object");
    size_t index = i;
    if (const auto it = item.find("index"); it != item.end()) {
      if (!it->is_number_integer() || it->get<int64_t>() < 0 ||
          it->get<int64_t>() >= static_cast<int64_t>(count) || seen[it->get<size_t>()]) {
        throw malformed("data[" + std::to_string(i) + "].index " + it->dump() +
                        " is not a new position in the request");
      }
      index = it->get<size_t>();
    }
    seen[index] = true;
    const auto embedding = item.find("embedding");
    if (embedding == item.end() || !embedding->is_array() || embedding->empty()) {
      throw malformed("data[" + std::to_string(i) + "].embedding is not an array of numbers");
    }
    std::vector<float> vector;
    vector.reserve(embedding->size());
    for (const json& x : *embedding) {
      if (!x.is_number() || !std::isfinite(x.get<double>())) {
        throw malformed("data[" + std::to_string(i) + "].embedding holds " + x.dump());
      }
      vector.push_back(x.get<float>());
    }
    int expected = 0;
    const int length = static_cast<int>(vector.size());
    if (!dimension.compare_exchange_strong(expected, length) && expected != length) {
      throw HttpEmbeddingError(
          where + "vector of dimension " + std::to_string(length) + ", expected " +
              std::to_string(expected) +
              (dimension_configured ? " (configured)" : " (as in the first reply)"),
          reply.status);
    }
    l2_normalise(vector);
    out[index] = std::move(vector);
  }
}

}  // namespace

HttpEncoder::HttpEncoder(HttpEncoderConfig config)
    : config_(std::move(config)), dimension_(config_.dimension) {
  const std::string base = normalised_base(config_.base_url);
  if (!base.starts_with("http://") && !base.starts_with("https://")) {
    throw std::invalid_argument("embedding server: base_url '" +
                                url_without_secrets(config_.base_url) +
                                "' must start with http:// or https://");
  }
  refuse_secrets_in_url(config_.base_url, config_.api_key_env);
  if (config_.model.empty()) throw std::invalid_argument("embedding server: model is empty");
  if (config_.max_inputs_per_request < 1 || config_.dimension < 0 || config_.max_retries < 0 ||
      config_.connect_timeout.count() <= 0 || config_.request_timeout.count() <= 0 ||
      config_.initial_backoff.count() < 0 || config_.max_backoff.count() < 0) {
    throw std::invalid_argument(
        "embedding server: max_inputs_per_request and timeouts must be positive, dimension, "
        "retries and backoffs not negative");
  }
  api_key_ = api_key_from(config_.api_key_env);
  endpoint_ = base + "/v1/embeddings";
  model_id_ = "http:" + base + "/" + config_.model;
  curl();  // loaded now: a missing libcurl is said when the encoder is made, not at its first use
}

std::vector<std::vector<float>> HttpEncoder::embed(std::span<const std::string> texts) {
  std::vector<std::vector<float>> vectors(texts.size());
  if (texts.empty()) return vectors;

  JsonPoster poster(endpoint_,
                    {config_.connect_timeout, config_.request_timeout, config_.max_retries,
                     config_.initial_backoff, config_.max_backoff},
                    api_key_, config_.api_key_env);
  const auto batch_size = static_cast<size_t>(config_.max_inputs_per_request);
  for (size_t first = 0; first < texts.size(); first += batch_size) {
    const size_t count = std::min(batch_size, texts.size() - first);
    const std::string where = "embedding server " + endpoint_ + " (model '" + config_.model +
                              "'), texts [" + std::to_string(first) + ", " +
                              std::to_string(first + count) + ") of " +
                              std::to_string(texts.size()) + ": ";
    json request = {{"model", config_.model}, {"input", json::array()}};
    for (size_t i = first; i < first + count; ++i) request["input"].push_back(texts[i]);
    const std::string body = request.dump(-1, ' ', false, json::error_handler_t::replace);
    const HttpReply reply = poster.post(body, where);
    read_vectors(reply, where, config_.dimension != 0, dimension_,
                 std::span(vectors).subspan(first, count));
  }
  return vectors;
}

}  // namespace lost3dsg

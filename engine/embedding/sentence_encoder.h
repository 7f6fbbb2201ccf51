// engine/embedding/sentence_encoder.h: the interface of every sentence-embedding model.
#pragma once

#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace lost3dsg {

//! Turns texts into unit vectors whose dot product is their semantic similarity (cosine).
//! Vectors of different model_id() values live in different spaces and are never compared.
//! Each implementation states its own thread safety.
class SentenceEncoder {
 public:
  virtual ~SentenceEncoder() = default;

  //! Stable identity of the model, the cache key of its vectors, e.g. "minilm-l6-v2-q4" or
  //! "http:http://127.0.0.1:8080/nomic-embed-text".
  virtual const std::string& model_id() const = 0;

  //! Length of every vector; 0 while not yet known (a remote model before its first reply).
  virtual int dimension() const = 0;

  //! One L2-normalised vector per text, in the order of `texts` (an all-zero vector stays zero).
  //! Texts are embedded as a batch: pass all texts of a frame in one call. Any UTF-8 (or not)
  //! text is accepted, the empty text too. Throws std::runtime_error when the model cannot run
  //! (remote server unreachable, bad reply); then no vector of the call is returned.
  virtual std::vector<std::vector<float>> embed(std::span<const std::string> texts) = 0;
};

//! Scales `v` to unit Euclidean length in place; leaves an all-zero vector as it is.
inline void l2_normalise(std::vector<float>& v) {
  double squares = 0;
  for (float x : v) squares += static_cast<double>(x) * x;
  if (squares == 0) return;
  const auto inverse = static_cast<float>(1.0 / std::sqrt(squares));
  for (float& x : v) x *= inverse;
}

}  // namespace lost3dsg

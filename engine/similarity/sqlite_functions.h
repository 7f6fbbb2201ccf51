// engine/similarity/sqlite_functions.h: the similarity functions as SQLite SQL functions.
// Registered (deterministic, innocuous, UTF-8) on a connection:
//   cosine(a BLOB, b BLOB)                  cosine of two little-endian float32 vectors; NULL if
//                                           either is NULL or has zero length; error if their
//                                           sizes differ or are not a multiple of 4 bytes
//   colour_similarity(a TEXT, b TEXT)       the LSF colour component
//   label_similarity(a TEXT, b TEXT)        the LSF label component
//   material_similarity(a TEXT, b TEXT)     the LSF material component
//   lsf(label_a, colour_a, material_a, desc_vec_a, label_b, colour_b, material_b, desc_vec_b)
//                                           the LSF total (texts and float32 BLOBs)
//   lsf_components(same arguments)          JSON text: {"total":..,"label":{"similarity":..,
//                                           "weight":..,"state":".."},..,"dropped":[..]}
// Component functions and lsf return NULL where the LSF has no evidence (dropped out); SQL NULL
// arguments are missing attributes. Word vectors needed but not loadable give an SQL error that
// names the file and says to run ./setup.sh; colours of the table need no word vectors.
// The same functions ship as the loadable extension liblost3dsg (extension/lost3dsg_extension.cpp),
// which compiles this file with LOST3DSG_SQLITE_EXTENSION so that it calls SQLite through the
// host's sqlite3_api table; the inline namespace keeps the two builds' symbols apart.
// Thread safety: each registration keeps its own cache of encoded texts; SQLite serialises calls
// on one connection, so register once per connection and share nothing else.
#pragma once

#include "engine/similarity/lsf.h"

struct sqlite3;

namespace lost3dsg {

class WordVectors;
class WordNet;

//! What the SQL functions compare with. Pointers must outlive the connection.
struct SimilarityContext {
  //! null: WordVectors::shared_default(), loaded on first use.
  const WordVectors* word_vectors = nullptr;
  //! null: WordNet::shared_default() when options.lexical_knowledge (none if not installed).
  const WordNet* wordnet = nullptr;
  //! Weights, colour metric and profile (LsfOptions::paper() for the paper-faithful functions).
  LsfOptions options;
};

#ifdef LOST3DSG_SQLITE_EXTENSION
inline namespace sqlite_extension {
#else
inline namespace sqlite_core {
#endif

//! Registers the functions above on `db`. Throws std::runtime_error with SQLite's message if
//! SQLite refuses one.
void register_similarity_functions(sqlite3* db, const SimilarityContext& context);

}  // namespace sqlite_core / sqlite_extension
}  // namespace lost3dsg

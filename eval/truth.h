// eval/truth.h: the ground truth of a scenario (truth.json, docs/evaluation.md): its
// reading, validation and writing.
// Beyond the contract, the simulator records for every event "in_view_seqs": the frame seqs, from
// the event up to (not including) the same object's next event, at which the event's place
// (the new box of a place or move, the last box of a remove) was in view: inside the camera's
// frustum and range and not occluded (docs/evaluation.md's "in view at least once after the
// event"). A truth file without it is still valid; eval then judges visibility from the frames'
// cameras and depth grids (visibility.h, place_in_view). Places and moves also get
// "occluded_seqs": the frames of the same span at which the object was inside the frustum and
// range but hidden, so not detected (the "kept while occluded" metric; without it that metric
// counts nothing). Places get "clear_seq": the first frame of that span at which the object was
// in clear view (kClearView of its sample points seen), when it was ever. Also optional, for
// people:
// objects' "color", "material", "description" and events' "witnessed" (the change itself
// happened in view). Unknown fields are ignored.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/base/geometry.h"

namespace lost3dsg::sim {

inline constexpr const char* kTruthFormat = "lost3dsg.truth/1";
inline constexpr double kClearView = 0.9;  //!< visible fraction of a clear view (clear_seq)

struct TruthObject {
  std::string id;
  std::string label;
  bool support = false;                      //!< layer "support" (else "object")
  std::string color, material, description;  //!< optional, informative only
};

enum class EventKind { kPlace, kMove, kRemove };
const char* to_string(EventKind kind);

struct TruthEvent {
  std::int64_t seq = 0;
  EventKind kind = EventKind::kPlace;
  std::string id;
  Box box;  //!< place and move: the new box; remove: the object's last box (filled on reading)
  std::optional<std::vector<std::int64_t>> in_view_seqs;  //!< ascending; see the file comment
  std::optional<bool> witnessed;
  std::optional<std::vector<std::int64_t>> occluded_seqs;  //!< ascending; see the file comment
  std::optional<std::int64_t> clear_seq;                   //!< places only; see the file comment
};

struct Truth {
  std::string scenario;
  int level = 0;  //!< 0 when the file gives none
  std::vector<TruthObject> objects;
  std::vector<TruthEvent> events;                   //!< ordered by seq (stable)
  nlohmann::json extra = nlohmann::json::object();  //!< "seed", "noise": kept for the record

  //! Index of the object with this id, -1 if none.
  int find(std::string_view id) const;
};

//! A malformed truth file; what() reads "<name>:<line>: <field>: <problem>, got <value>".
class TruthError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! Parses and validates truth.json text. `name` prefixes messages. Checks: the format string,
//! types, unique ids, known event kinds and ids, finite boxes with max >= min, and a coherent
//! life of every object (placed before moved or removed, never placed twice while present).
//! Throws TruthError naming the line, the field and the value.
Truth parse_truth(std::string_view text, const std::string& name = "truth.json");
//! Reads and parses a file; throws TruthError (also when it cannot be read).
Truth read_truth_file(const std::filesystem::path& path);

//! The file text: an object, one truth object or event per line (diff-friendly).
std::string format_truth(const Truth& truth);

}  // namespace lost3dsg::sim

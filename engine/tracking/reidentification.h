// engine/tracking/reidentification.h: one object seen at two places, never together, is one node
// when the evidence allows it (config "reidentify", with match's tau_recover and
// move_ambiguity_margin): the node that stays takes the other's place, the other is removed as
// merged into it. Private to engine/tracking.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/store/scene_graph.h"
#include "engine/tracking/tracker.h"
#include "engine/tracking/update_config.h"

namespace lost3dsg {

class Reidentification {
 public:
  //! `tracker` and `config` are borrowed: they must outlive this object.
  Reidentification(Tracker& tracker, const UpdateConfig& config)
      : tracker_(tracker), config_(config) {}

  //! nodes()[n] was just matched by a detection of a tracking frame of revision `rev`
  //! (`first_description`: the detection described it for the first time). A removed node
  //! described alike becomes it: asked when the node is described for the first time (an object
  //! moved unobserved, first seen again by a failed VLM call, which cannot claim a move), or in
  //! its first reidentify.within revisions, among the nodes removed at most that long before it
  //! was first seen (an object moved in sight, its old place seen empty before its new one).
  //! Returns the node that took nodes()[n]'s place, if one did: it was seen in this frame too.
  std::optional<std::size_t> seen(RevisionWriter& writer, std::size_t n, bool first_description,
                                  std::int64_t rev);

  //! nodes()[n] is gone from its place (`why`: the evidence). It becomes the node it may have
  //! moved to — the far node linked to it (moved_to), or, with reidentify enabled, the one live
  //! node first seen since and described alike — or, with none, it is removed with `details`.
  void gone(RevisionWriter& writer, std::size_t n, std::string why, const nlohmann::json& details);

 private:
  struct SameObject {
    std::size_t node;
    LsfComponents components;
  };
  //! The one node (removed or live, as asked) described alike, never seen together with
  //! nodes()[index]; `within`: the later was first seen at most this many revisions after the
  //! earlier was last seen.
  std::optional<SameObject> same_object(std::size_t index, bool among_removed,
                                        std::optional<std::int64_t> within);
  //! nodes()[index]'s place was seen empty and nodes()[found] is the node it may have become.
  void merge_moved(RevisionWriter& writer, std::size_t index, std::size_t found,
                   const std::string& why);

  Tracker& tracker_;
  const UpdateConfig& config_;
};

}  // namespace lost3dsg

// tests/support/two_room_scene.h: a small scene written revision by revision through
// RevisionWriter, for the tests of the exports: two rooms, two surfaces, six objects, a move,
// an attribute change, an uncertain node, a removal and a spawn.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "engine/store/scene_graph.h"
#include "engine/store/store.h"
#include "tests/support/scene_writing.h"
#include "tests/support/test_support.h"

namespace lost3dsg::testing {

inline EventRecord event(EventKind kind) { return {kind, "test", std::nullopt, nullptr}; }

//! rev 1 map: a kitchen with a table, an office with a desk. rev 2 (seq 1, stamp 1010): a mug
//! and a plate on the table, a box on the kitchen floor, a book on the desk, a ball in no room.
//! rev 3 (seq 2, stamp 1020): the mug moves to the desk, the ball is uncertain, the book turns
//! out green. rev 4 (seq 3, stamp 1030): the plate is removed, a lamp appears on the desk.
class TwoRoomScene : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_unique<Store>(Store::open(dir_ / "scene.db", OpenMode::kCreate));
    RevisionInfo map;
    map.kind = "map";
    write(map, [&](RevisionWriter& writer) {
      kitchen_ = spawn(writer, Layer::kRoom, "kitchen", box(0, 0, 0, 5, 4, 3), std::nullopt);
      office_ = spawn(writer, Layer::kRoom, "office", box(5, 0, 0, 9, 4, 3), std::nullopt);
      table_ = spawn(writer, Layer::kSupport, "table", box(1, 1, 0, 2, 2, 0.75), kitchen_.id);
      desk_ = spawn(writer, Layer::kSupport, "desk", box(6, 1, 0, 7.5, 1.8, 0.7), office_.id);
    });
    write(frame(1), [&](RevisionWriter& writer) {
      mug_ = seen(writer, "mug", box(1.2, 1.2, 0.75, 1.3, 1.3, 0.85), table_.id, 0);
      plate_ = seen(writer, "plate", box(1.5, 1.5, 0.75, 1.75, 1.75, 0.77), table_.id, 1);
      box_ = seen(writer, "box", box(3, 3, 0, 3.5, 3.5, 0.5), kitchen_.id, 2);
      book_ = seen(writer, "book", box(6.2, 1.2, 0.7, 6.4, 1.5, 0.74), desk_.id, 3);
      ball_ = seen(writer, "ball", box(20, 20, 0, 20.2, 20.2, 0.2), std::nullopt, 4);
    });
    write(frame(2), [&](RevisionWriter& writer) {
      mug_.box = box(6.8, 1.3, 0.7, 6.9, 1.4, 0.8);
      mug_.parent_id = desk_.id;
      writer.update(mug_, event(EventKind::kMove));
      writer.add_observation(0, Detection{}, mug_.id, "update", {});
      ball_.state = NodeState::kUncertain;
      writer.update(ball_, event(EventKind::kUncertain));
      book_.color = "green";
      writer.update(book_, event(EventKind::kUpdate));
    });
    write(frame(3), [&](RevisionWriter& writer) {
      writer.remove(plate_.id, event(EventKind::kRemove));
      lamp_ = seen(writer, "lamp", box(7, 1.2, 0.7, 7.2, 1.4, 1.1), desk_.id, 0);
    });
  }

  void write(const RevisionInfo& info, const std::function<void(RevisionWriter&)>& body) {
    RevisionWriter writer(*store_, info);
    body(writer);
    writer.commit();
  }

  Node spawn(RevisionWriter& writer, Layer layer, const std::string& name, const Box& place,
             std::optional<std::int64_t> parent) {
    Node node;
    node.layer = layer;
    node.name = node.label = name;
    node.box = place;
    node.parent_id = parent;
    writer.spawn(node, event(EventKind::kMap));
    return node;
  }

  //! An object spawned from detection `index` of the writer's frame.
  Node seen(RevisionWriter& writer, const std::string& label, const Box& place,
            std::optional<std::int64_t> parent, int index) {
    Node node;
    node.label = label;
    node.color = "red";
    node.material = "ceramic";
    node.description = "a " + label + " with a chipped rim";
    node.box = place;
    node.parent_id = parent;
    writer.spawn(node, event(EventKind::kSpawn));
    writer.add_observation(index, Detection{}, node.id, "spawn", {});
    return node;
  }

  testing::TempDir dir_;
  std::unique_ptr<Store> store_;
  Node kitchen_, office_, table_, desk_, mug_, plate_, box_, book_, ball_, lamp_;
};

}  // namespace lost3dsg::testing

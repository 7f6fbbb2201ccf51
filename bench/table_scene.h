// bench/table_scene.h: the scene of the perception benchmark and pictures: a table of 10
// objects in a kitchen, seen from about 1.6 m and 17 degrees down by the simulator's RGB-D camera.
#pragma once

#include "eval/rgbd.h"
#include "eval/sim_visibility.h"
#include "eval/world.h"

namespace lost3dsg::bench {

inline constexpr const char* kTableKinds[] = {"mug",   "book", "bottle", "apple", "bowl",
                                              "phone", "can",  "vase",   "glass", "wallet"};

//! The world: entity 0 the table, entities 1..10 the objects of kTableKinds in two rows.
inline sim::World table_world() {
  sim::World world;
  world.rooms.push_back({"kitchen", Box{{0, 0, 0}, {5, 5, 2.6}}});
  sim::Random random(7);
  world.entities.push_back({"table-1",
                            sim::random_appearance(sim::catalogue().kind("table"), 0, random), true,
                            Box{{1.5, 2, 0}, {3.5, 3, 0.75}}, true, -1});
  for (int i = 0; i < 10; ++i) {
    const double x = 1.65 + 0.36 * (i % 5), y = 2.15 + 0.45 * (i / 5);
    world.entities.push_back(
        {std::string(kTableKinds[i]) + "-1",
         sim::random_appearance(sim::catalogue().kind(kTableKinds[i]), 0, random), false,
         Box{{x, y, 0.75}, {x + 0.12, y + 0.12, 0.9}}, true, 0});
  }
  return world;
}

//! The camera that looks at the table.
inline Camera table_camera() {
  return sim::look_at({2.5, 0.9, 1.3}, {2.5, 2.5, 0.8}, {}, 0.3, 4.0);
}

}  // namespace lost3dsg::bench

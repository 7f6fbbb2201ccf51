// eval/world.h: the simulated world: rooms, walls, supporting surfaces and objects.
// Geometry is axis-aligned, in the world (map) frame, z up, metres. Surfaces and objects are
// both "entities" (ground-truth instances with an id); an object rests on a surface's top.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/base/geometry.h"
#include "eval/catalogue.h"
#include "eval/random.h"

namespace lost3dsg::sim {

struct SimRoom {
  std::string name;
  Box box;
};

//! A ground-truth instance: a supporting surface or an object.
struct Entity {
  std::string id;  //!< "mug-2", "table-1": the truth id of its detections
  Appearance look;
  bool support = false;  //!< a supporting surface (layer "support")
  Box box;
  bool present = false;  //!< in the world now (placed and not removed)
  int surface = -1;      //!< for objects: the entity index of the surface it rests on
};

struct World {
  std::vector<SimRoom> rooms;
  std::vector<Box> walls;  //!< opaque inner walls (between rooms), occluders
  std::vector<Entity> entities;

  //! The bounding box of all rooms: the outer walls, floor and ceiling.
  Box shell() const;
  //! Index of the room containing the point (x, y only), -1 if none.
  int room_of(const Eigen::Vector3d& world_P) const;
  //! Indices of the present supporting surfaces.
  std::vector<int> surfaces() const;
  //! Indices of the present objects resting on `surface`.
  std::vector<int> objects_on(int surface) const;
  //! A new entity id "<label>-<n>" unique in this world.
  std::string next_id(const std::string& label) const;

  //! A box of `footprint_size` resting on `surface` that overlaps no present object on it
  //! (except `ignore`) and keeps `min_distance` between its centre and `away_from` when given.
  //! nullopt when no spot was found after a bounded number of random trials.
  std::optional<Box> free_spot(int surface, const Eigen::Vector3d& size, Random& random,
                               int ignore = -1,
                               std::optional<Eigen::Vector3d> away_from = std::nullopt,
                               double min_distance = 0) const;
  //! Whether a robot of radius `radius` can stand at (x, y): inside a room, clear of walls
  //! and surfaces.
  bool standable(const Eigen::Vector3d& world_P, double radius) const;
};

//! Adds a floor of widths.size() x depths.size() rooms (column widths along x, row depths along
//! y, from the origin, `height` tall) named row by row from `names`, and an inner wall between
//! every two adjacent rooms with a door of kDoorWidth at a random place along it: every room is
//! reachable and seen into through its doors only. `names` holds at least one name per room.
void add_floor(World& world, const std::vector<double>& widths, const std::vector<double>& depths,
               const std::vector<std::string>& names, double height, Random& random);
inline constexpr double kDoorWidth = 1.0;  //!< metres
inline constexpr double kWallHalf = 0.05;  //!< half an inner wall's thickness, metres

//! A size with a random quarter turn about z (x and y swapped half the time).
Eigen::Vector3d turned(const Eigen::Vector3d& size, Random& random);
//! Rounds every coordinate to 0.1 mm, the precision of the files.
Box rounded(const Box& box);
double round_to(double value, double step);

}  // namespace lost3dsg::sim

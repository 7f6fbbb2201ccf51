#include "eval/scenario.h"

#include "engine/image/png.h"
#include "ingest/instance_mask.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <numeric>
#include <set>
#include <stdexcept>

#include "eval/sim_visibility.h"
#include "eval/world.h"

namespace lost3dsg::sim {

namespace {

using ordered_json = nlohmann::ordered_json;

// Random streams, one per concern (derive_seed's `stream`).
enum Stream : std::uint64_t {
  kWorldStream = 1,
  kDetectionStream,
  kFalseStream,
  kDepthStream,
  kRgbdStream
};

constexpr double kStampOrigin = 1765650000.0;
constexpr double kFramePeriod = 0.5;  // seconds between frames
constexpr double kRobotRadius = 0.3;  // clearance of a viewpoint from walls and furniture
constexpr double kMinMove = 0.6;      // a move changes the centre by at least this much
constexpr double kMaxDepth = 6.0;     // the depth sensor reads 0 beyond
constexpr int kMinMaskPixels = 20;    // the segmenter reports no smaller mask (pixels with depth)

struct EventPlan {
  EventKind kind;
  bool in_view;
};

ordered_json point_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

ordered_json box_fields(ordered_json out, const Box& box) {
  out["min"] = point_json(box.min);
  out["max"] = point_json(box.max);
  return out;
}

void check_rate(double value, const char* name) {
  if (!(value >= 0 && value <= 1))
    throw std::invalid_argument(std::string("sim: ") + name + " must be in [0, 1], got " +
                                std::to_string(value));
}

// The camera as written: position to 0.1 mm, quaternion to 1e-7; the in-memory camera is the
// written one, so that a reader recomputes exactly what the simulator used.
struct WrittenCamera {
  Camera camera;
  Eigen::Vector3d position;
  Eigen::Vector4d quaternion;  // qx qy qz qw
};

WrittenCamera written(const Camera& exact) {
  WrittenCamera out;
  Eigen::Quaterniond q(exact.world_T_camera.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  for (int i = 0; i < 4; ++i) out.quaternion[i] = round_to(q.coeffs()[i], 1e-7);
  for (int i = 0; i < 3; ++i)
    out.position[i] = round_to(exact.world_T_camera.translation()[i], 1e-4);
  Eigen::Quaterniond stored(out.quaternion[3], out.quaternion[0], out.quaternion[1],
                            out.quaternion[2]);
  out.camera = exact;
  out.camera.world_T_camera = Eigen::Isometry3d::Identity();
  out.camera.world_T_camera.linear() = stored.normalized().toRotationMatrix();
  out.camera.world_T_camera.translation() = out.position;
  return out;
}

class Generator {
 public:
  Generator(const ScenarioOptions& options, const RgbdSink& sink)
      : options_(options), sink_(sink), random_(derive_seed(options.seed, kWorldStream)) {}

  Scenario run() {
    switch (options_.level) {
      case 1:
        build_level1();
        break;
      case 2:
        build_level2();
        break;
      case 3:
        build_level3();
        break;
      case 4:
        build_level4();
        break;
      default:
        throw std::invalid_argument("sim: --level must be 1, 2, 3 or 4, got " +
                                    std::to_string(options_.level));
    }
    lines_.push_back(map_line());
    explore();
    tracking_ = true;
    if (options_.level == 4) {
      track_day();
    } else {
      for (const EventPlan& plan : plans_) {
        track(plan);
        if (random_.chance(0.5)) visit(random_.pick(world_.surfaces()), 2);
      }
    }
    std::vector<int> tour = world_.surfaces();
    random_.shuffle(tour);
    for (int surface : tour) visit(surface, 2);

    Scenario scenario;
    scenario.name =
        "level" + std::to_string(options_.level) + "-seed" + std::to_string(options_.seed);
    truth_.scenario = scenario.name;
    truth_.level = options_.level;
    truth_.extra["seed"] = options_.seed;
    truth_.extra["noise"] = to_json(options_.noise);
    truth_.extra["generator"] = "lost3dsg sim";
    for (const Entity& e : world_.entities) {
      const Attributes words = canonical_attributes(e.look);
      truth_.objects.push_back(
          {e.id, words.label, e.support, words.color, words.material, words.description});
    }
    scenario.truth = std::move(truth_);
    scenario.lines = std::move(lines_);
    return scenario;
  }

 private:
  // ---- world layout -------------------------------------------------------------------------
  void add_room(const std::string& name, const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
    world_.rooms.push_back({name, Box{min, max}});
  }

  // A surface of catalogue kind `label` centred at (x, y), jittered by up to 0.1 m.
  int add_surface(const std::string& label, double x, double y, bool quarter_turn) {
    const int kind = catalogue().kind(label);
    Eigen::Vector3d size = catalogue().kinds[kind].size;
    if (quarter_turn) std::swap(size.x(), size.y());
    Entity e;
    e.look = random_appearance(kind, 1, random_);
    e.support = true;
    const Eigen::Vector3d centre(x + random_.uniform(-0.1, 0.1), y + random_.uniform(-0.1, 0.1), 0);
    e.box = rounded(Box{centre - Eigen::Vector3d(size.x() / 2, size.y() / 2, 0),
                        centre + Eigen::Vector3d(size.x() / 2, size.y() / 2, size.z())});
    return place_new(std::move(e), label);
  }

  // Places `look` on `surface` (or, when full, on another surface); returns the entity index.
  int add_object(int surface, const Appearance& look) {
    Entity e;
    e.look = look;
    const Eigen::Vector3d size = turned(catalogue().kinds[look.kind].size, random_);
    std::vector<int> candidates = {surface};
    for (int s : world_.surfaces())
      if (s != surface) candidates.push_back(s);
    for (int s : candidates)
      if (auto spot = world_.free_spot(s, size, random_)) {
        e.box = *spot;
        e.surface = s;
        return place_new(std::move(e), catalogue().kinds[look.kind].labels.front());
      }
    throw std::logic_error("sim: no room left on any surface");
  }

  int place_new(Entity e, const std::string& label) {
    e.id = world_.next_id(label);
    e.present = false;
    world_.entities.push_back(std::move(e));
    const int index = static_cast<int>(world_.entities.size()) - 1;
    apply({EventKind::kPlace, index, world_.entities[index].box, world_.entities[index].surface});
    return index;
  }

  // Distinct object kinds, drawn without replacement (then with, if more are needed).
  std::vector<int> object_kinds(int n) {
    std::vector<int> kinds;
    for (std::size_t i = 0; i < catalogue().kinds.size(); ++i)
      if (!catalogue().kinds[i].support) kinds.push_back(static_cast<int>(i));
    random_.shuffle(kinds);
    std::vector<int> out;
    out.reserve(n);
    for (int i = 0; i < n; ++i) out.push_back(kinds[i % kinds.size()]);
    return out;
  }

  // `n` appearances of which `twins` are look-alikes of others (same kind, colour, material;
  // different details), the hard case for association.
  std::vector<Appearance> appearances(int n, int twins) {
    std::vector<Appearance> looks;
    for (int kind : object_kinds(n - twins)) looks.push_back(random_appearance(kind, 2, random_));
    for (int i = 0; i < twins; ++i) looks.push_back(look_alike(looks[i], random_));
    random_.shuffle(looks);
    return looks;
  }

  void populate(const std::vector<int>& surfaces, const std::vector<int>& counts, int twins) {
    int total = 0;
    for (int c : counts) total += c;
    const std::vector<Appearance> looks = appearances(total, twins);
    std::size_t next = 0;
    for (std::size_t s = 0; s < surfaces.size(); ++s)
      for (int i = 0; i < counts[s]; ++i) add_object(surfaces[s], looks[next++]);
  }

  std::vector<EventPlan> shuffled_plans(int moves, int moves_in_view, int removes,
                                        int removes_in_view, int places, int places_in_view) {
    std::vector<EventPlan> early, late;
    for (int i = 0; i < moves; ++i) early.push_back({EventKind::kMove, i < moves_in_view});
    for (int i = 0; i < places; ++i) early.push_back({EventKind::kPlace, i < places_in_view});
    for (int i = 0; i < removes; ++i) late.push_back({EventKind::kRemove, i < removes_in_view});
    random_.shuffle(early);
    // Removals happen in the second half, once the graph has been tracked for a while.
    const std::size_t head = early.size() / 2;
    std::vector<EventPlan> rest(early.begin() + static_cast<std::ptrdiff_t>(head), early.end());
    rest.insert(rest.end(), late.begin(), late.end());
    random_.shuffle(rest);
    std::vector<EventPlan> out(early.begin(), early.begin() + static_cast<std::ptrdiff_t>(head));
    out.insert(out.end(), rest.begin(), rest.end());
    return out;
  }

  // Level 1: one room, two tables, three objects that each move, then all disappear.
  void build_level1() {
    add_room("lab", {0, 0, 0}, {5, 4, 2.8});
    const int table = add_surface("table", 1.5, 1.3, false);
    const int desk = add_surface("desk", 3.5, 2.8, true);
    populate({table, desk}, {2, 1}, 0);
    plans_ = {{EventKind::kMove, true}, {EventKind::kMove, false}, {EventKind::kMove, true}};
    std::vector<EventPlan> removes = {
        {EventKind::kRemove, true}, {EventKind::kRemove, false}, {EventKind::kRemove, false}};
    random_.shuffle(removes);
    plans_.insert(plans_.end(), removes.begin(), removes.end());
    revisit_rate_ = 0.8;
    move_each_once_ = true;
  }

  // Level 2: a kitchen and a living room joined by a door, five surfaces, 21 objects of which
  // three are look-alikes; a few moves, removals out of view and new objects.
  void build_level2() {
    add_room("kitchen", {0, 0, 0}, {6, 5, 2.8});
    add_room("living room", {6, 0, 0}, {11, 5, 2.8});
    world_.walls.push_back(Box{{5.95, 0, 0}, {6.05, 2.0, 2.8}});
    world_.walls.push_back(Box{{5.95, 3.0, 0}, {6.05, 5, 2.8}});
    const int table = add_surface("table", 2.2, 2.6, false);
    const int counter = add_surface("counter", 3.8, 0.35, false);
    const int coffee = add_surface("coffee table", 8.4, 2.3, false);
    const int desk = add_surface("desk", 10.2, 4.2, false);
    const int shelf = add_surface("shelf", 7.2, 4.75, false);
    populate({table, counter, coffee, desk, shelf}, {6, 5, 3, 4, 3}, 3);
    plans_ = shuffled_plans(3, 1, 3, 0, 2, 1);
    revisit_rate_ = 0.6;
  }

  // Level 3: a small, highly dynamic room: nine objects, fourteen moves, many unobserved.
  void build_level3() {
    add_room("studio", {0, 0, 0}, {4, 3.5, 2.8});
    const int table = add_surface("table", 1.3, 1.5, false);
    const int desk = add_surface("desk", 3.1, 0.4, false);
    const int shelf = add_surface("shelf", 3.3, 3.25, false);
    populate({table, desk, shelf}, {4, 3, 2}, 1);
    plans_ = shuffled_plans(14, 5, 3, 1, 2, 1);
    revisit_rate_ = 0.35;
  }

  // Level 4: a floor of ten rooms in two rows joined by doors, up to three surfaces each, one
  // table crowded with a dozen objects, look-alike groups of 3 to 5, 200 objects and more; a
  // long day of tracking (track_day).
  void build_level4() {
    add_floor(world_, {5.0, 4.5, 5.5, 4.5, 5.0}, {4.5, 4.5},
              {"kitchen", "dining room", "living room", "study", "office", "pantry", "hall",
               "meeting room", "workshop", "storage room"},
              2.8, random_);
    std::vector<int> capacities;  // objects per surface, by area; the first table crowded
    for (std::size_t room = 0; room < world_.rooms.size(); ++room)
      for (const std::string& label : furniture(room == 0)) {
        const std::optional<int> surface = furnish(static_cast<int>(room), label);
        if (surface) capacities.push_back(capacities.empty() ? kCrowdedTable : capacity(*surface));
      }
    // At least kLevel4Objects at the start: the surfaces but the crowded one take turns at one
    // more.
    for (std::size_t s = 1;
         std::accumulate(capacities.begin(), capacities.end(), 0) < kLevel4Objects;
         s = s + 1 < capacities.size() ? s + 1 : 1)
      ++capacities[s];
    populate(world_.surfaces(), capacities, 0);
    for (int room : look_alike_rooms())
      add_look_alike_group(room, 3 + static_cast<int>(random_.index(3)));
    plans_ = shuffled_plans(150, 50, 20, 6, 20, 8);
    revisit_rate_ = 0.5;
  }

  static constexpr int kCrowdedTable = 12;    // objects on the first table of level 4
  static constexpr int kLevel4Objects = 205;  // objects at the start, before the look-alikes

  // The surface labels of a room: a table first in the first room, then kinds drawn at random.
  std::vector<std::string> furniture(bool first_room) {
    static const std::vector<std::string> kinds = {"table", "counter", "coffee table", "desk",
                                                   "shelf"};
    std::vector<std::string> out;
    if (first_room) out.push_back("table");
    while (out.size() < 3) out.push_back(random_.pick(kinds));
    return out;
  }

  // Objects a surface holds on a busy day: about one per 0.12 m2 of its top.
  int capacity(int surface) const {
    const Eigen::Vector3d size = world_.entities[surface].box.size();
    return std::max(3, static_cast<int>(size.x() * size.y() / 0.12));
  }

  // A surface of kind `label` at a random place of `room`, clear of its walls and at least a
  // robot's width from the room's other surfaces; nullopt when none fits.
  std::optional<int> furnish(int room, const std::string& label) {
    constexpr double kAisle = 0.7;  // free floor between two surfaces: room for the robot
    const Box& r = world_.rooms[room].box;
    const bool quarter_turn = random_.chance(0.5);
    Eigen::Vector3d size = catalogue().kinds[catalogue().kind(label)].size;
    if (quarter_turn) std::swap(size.x(), size.y());
    const Eigen::Vector2d half = size.head<2>() / 2 + Eigen::Vector2d::Constant(0.25);
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::Vector2d centre(random_.uniform(r.min.x() + half.x(), r.max.x() - half.x()),
                                   random_.uniform(r.min.y() + half.y(), r.max.y() - half.y()));
      bool clear = true;
      for (int s : world_.surfaces()) {
        const Box& other = world_.entities[s].box;
        if (room_of_entity(s) == room &&
            std::abs(other.center().x() - centre.x()) < other.size().x() / 2 + half.x() + kAisle &&
            std::abs(other.center().y() - centre.y()) < other.size().y() / 2 + half.y() + kAisle)
          clear = false;
      }
      if (clear) return add_surface(label, centre.x(), centre.y(), quarter_turn);
    }
    return std::nullopt;
  }

  // Rooms that hold a look-alike group, one group each: four of the ten, the first included
  // (its crowded table makes the hardest case).
  std::vector<int> look_alike_rooms() {
    std::vector<int> rooms;
    for (std::size_t room = 1; room < world_.rooms.size(); ++room)
      rooms.push_back(static_cast<int>(room));
    random_.shuffle(rooms);
    rooms.resize(3);
    rooms.insert(rooms.begin(), 0);
    return rooms;
  }

  // `size` look-alikes in `room`: one of its objects and size - 1 new ones with the same kind,
  // colours and material and details none of the others has, on the room's surfaces.
  void add_look_alike_group(int room, int size) {
    std::vector<int> surfaces, objects;
    for (int s : world_.surfaces())
      if (room_of_entity(s) == room) surfaces.push_back(s);
    for (int s : surfaces)
      for (int o : world_.objects_on(s)) objects.push_back(o);
    if (objects.empty()) return;
    std::vector<Appearance> group = {world_.entities[random_.pick(objects)].look};
    while (static_cast<int>(group.size()) < size) {
      group.push_back(look_alike_of_all(group, random_));
      add_object(random_.pick(surfaces), group.back());
    }
  }

  std::string map_line() const {
    ordered_json line = {{"type", "map"}};
    line["rooms"] = ordered_json::array();
    for (const SimRoom& room : world_.rooms)
      line["rooms"].push_back(box_fields({{"name", room.name}}, room.box));
    if (options_.surfaces_in_map) {
      line["surfaces"] = ordered_json::array();
      for (int s : world_.surfaces()) {
        const Entity& e = world_.entities[s];
        line["surfaces"].push_back(
            box_fields({{"name", e.id}, {"label", canonical_attributes(e.look).label}}, e.box));
      }
    }
    return line.dump();
  }

  // ---- camera path --------------------------------------------------------------------------
  int room_of_entity(int entity) const {
    return world_.room_of(world_.entities[entity].box.center());
  }

  // A viewpoint in `room` from which `target` (a point of entity `self`) is in view.
  Camera viewpoint(const Eigen::Vector3d& target, int room, int self) {
    Camera fallback =
        look_at({0, 0, 1.2}, target, options_.intrinsics, options_.near, options_.far);
    bool have_fallback = false;
    for (int trial = 0; trial < 120; ++trial) {
      const double reach = trial < 60 ? 1.5 : 2.3;
      const double azimuth = random_.uniform(0, 2 * std::numbers::pi);
      const double distance = random_.uniform(0.9, reach);
      const Eigen::Vector3d eye(target.x() + distance * std::cos(azimuth),
                                target.y() + distance * std::sin(azimuth),
                                random_.uniform(1.1, 1.25));
      if (!world_.standable(eye, kRobotRadius) || world_.room_of(eye) != room) continue;
      Camera camera = look_at(eye, target, options_.intrinsics, options_.near, options_.far);
      if (!have_fallback) {
        fallback = camera;
        have_fallback = true;
      }
      const Box probe{target - Eigen::Vector3d::Constant(0.02),
                      target + Eigen::Vector3d::Constant(0.02)};
      if (visible_fraction(world_, camera, probe, self) > 0.5) return camera;
    }
    return fallback;
  }

  // Whether the camera sees any of `places` (entity `self` does not hide them).
  bool sees_any(const Camera& camera, const std::vector<Box>& places, int self) const {
    for (const Box& box : places)
      if (visible_fraction(world_, camera, box, self) > 0) return true;
    return false;
  }

  // A viewpoint in `room` that sees none of `avoid` (the places an out-of-view event touches).
  Camera away_view(int room, const std::vector<Box>& avoid, int self) {
    const Box& r = world_.rooms[room].box;
    Camera camera = look_at(r.center(), r.max, options_.intrinsics, options_.near, options_.far);
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::Vector3d eye(random_.uniform(r.min.x(), r.max.x()),
                                random_.uniform(r.min.y(), r.max.y()), 1.2);
      if (!world_.standable(eye, kRobotRadius)) continue;
      Eigen::Vector3d target(random_.uniform(r.min.x(), r.max.x()),
                             random_.uniform(r.min.y(), r.max.y()), 1.0);
      const std::size_t axis = random_.index(2);
      target[axis] = random_.chance(0.5) ? r.min[axis] : r.max[axis];
      if ((target - eye).head<2>().norm() < 0.5) continue;
      camera = look_at(eye, target, options_.intrinsics, options_.near, options_.far);
      if (!sees_any(camera, avoid, self)) return camera;
    }
    return camera;
  }

  // A point to look at on `surface`: one of its objects, or somewhere on its top.
  Eigen::Vector3d target_on(int surface, int* self) {
    const std::vector<int> objects = world_.objects_on(surface);
    if (!objects.empty() && random_.chance(0.6)) {
      *self = random_.pick(objects);
      return world_.entities[*self].box.center();
    }
    *self = surface;
    const Box& top = world_.entities[surface].box;
    return {top.min.x() + random_.uniform(0.25, 0.75) * top.size().x(),
            top.min.y() + random_.uniform(0.25, 0.75) * top.size().y(), top.max.z() + 0.03};
  }

  Eigen::Vector3d top_centre(int surface) const {
    const Box& box = world_.entities[surface].box;
    return {box.center().x(), box.center().y(), box.max.z()};
  }

  void visit(int surface, int frames) {
    for (int i = 0; i < frames; ++i) {
      int self = -1;
      const Eigen::Vector3d target = target_on(surface, &self);
      emit(viewpoint(target, room_of_entity(surface), self));
    }
  }

  // Exploration: every surface from a view of its top, then one view per object on it.
  void explore() {
    for (int surface : world_.surfaces()) {
      const int room = room_of_entity(surface);
      emit(viewpoint(top_centre(surface), room, surface));
      std::vector<int> objects = world_.objects_on(surface);
      random_.shuffle(objects);
      for (int object : objects)
        emit(viewpoint(world_.entities[object].box.center(), room, object));
    }
  }

  // ---- events -------------------------------------------------------------------------------
  struct Change {
    EventKind kind;
    int entity;
    Box box;      // the new box (place, move)
    int surface;  // the new surface (place, move)
  };

  int pick_object(EventKind kind) {
    std::vector<int> candidates;
    for (std::size_t i = 0; i < world_.entities.size(); ++i) {
      const Entity& e = world_.entities[i];
      if (e.support || !e.present) continue;
      if (move_each_once_ && kind == EventKind::kMove && moved_.count(static_cast<int>(i)))
        continue;
      if (!focus_.empty() && !focus_.count(room_of_entity(static_cast<int>(i)))) continue;
      candidates.push_back(static_cast<int>(i));
    }
    return candidates.empty() ? -1 : random_.pick(candidates);
  }

  // A new place for `object` at least kMinMove away: on another surface when possible, or, on
  // level 4's day, in the same room half of the time.
  std::optional<std::pair<int, Box>> destination(int object) {
    const Entity& e = world_.entities[object];
    const std::vector<int> surfaces =
        options_.level == 4 ? same_room_or_not(e.surface) : other_surfaces_first(e.surface);
    for (int s : surfaces)
      if (auto spot = world_.free_spot(s, e.box.size(), random_, object, e.box.center(), kMinMove))
        return std::make_pair(s, *spot);
    return std::nullopt;
  }

  // Every surface, shuffled: other surfaces first, `own` early only now and then.
  std::vector<int> other_surfaces_first(int own) {
    std::vector<int> shuffled = world_.surfaces();
    random_.shuffle(shuffled);
    std::vector<int> surfaces, later;
    for (int s : shuffled) (s != own || random_.chance(0.3) ? surfaces : later).push_back(s);
    surfaces.insert(surfaces.end(), later.begin(), later.end());
    return surfaces;
  }

  // Every surface, shuffled: those of `own`'s room (itself included) first half of the time,
  // those of the other rooms first otherwise.
  std::vector<int> same_room_or_not(int own) {
    std::vector<int> same, other;
    for (int s : world_.surfaces())
      (room_of_entity(s) == room_of_entity(own) ? same : other).push_back(s);
    random_.shuffle(same);
    random_.shuffle(other);
    if (random_.chance(0.5)) std::swap(same, other);
    other.insert(other.end(), same.begin(), same.end());
    return other;
  }

  // A change about to happen: what changes, the surface the camera watches during it when it
  // happens in view, and the boxes it touches.
  struct Staged {
    Change change{};
    int watch_surface = -1;
    std::vector<Box> touched;
  };

  // A new object, like another one half of the time, on a free spot of a random surface.
  std::optional<Staged> stage_placement() {
    const bool twin = random_.chance(0.5);
    const int like = pick_object(EventKind::kMove);
    const Appearance look = twin && like >= 0
                                ? look_alike(world_.entities[like].look, random_)
                                : random_appearance(object_kinds(1).front(), 2, random_);
    Entity e;
    e.look = look;
    const Eigen::Vector3d size = turned(catalogue().kinds[look.kind].size, random_);
    std::vector<int> surfaces = world_.surfaces();
    random_.shuffle(surfaces);
    for (int s : surfaces)
      if (auto spot = world_.free_spot(s, size, random_)) {
        e.box = *spot;
        e.surface = s;
        break;
      }
    if (e.surface < 0) return std::nullopt;
    e.id = world_.next_id(catalogue().kinds[look.kind].labels.front());
    world_.entities.push_back(std::move(e));
    Staged staged;
    staged.change = {EventKind::kPlace, -1, {}, -1};
    staged.change.entity = static_cast<int>(world_.entities.size()) - 1;
    staged.change.box = world_.entities[staged.change.entity].box;
    staged.change.surface = world_.entities[staged.change.entity].surface;
    staged.watch_surface = staged.change.surface;
    staged.touched = {staged.change.box};
    return staged;
  }

  // A move or a removal of an object that may change.
  std::optional<Staged> stage_change(EventKind kind) {
    Staged staged;
    staged.change = {kind, -1, {}, -1};
    Change& change = staged.change;
    change.entity = pick_object(kind);
    if (change.entity < 0) return std::nullopt;
    const Entity& e = world_.entities[change.entity];
    staged.touched = {e.box};
    staged.watch_surface = e.surface;
    if (kind == EventKind::kMove) {
      const auto to = destination(change.entity);
      if (!to) return std::nullopt;
      change.surface = to->first;
      change.box = to->second;
      staged.touched.push_back(change.box);
      moved_.insert(change.entity);
    }
    return staged;
  }

  // The change happens while the camera watches it, then the camera visits where it went.
  void happen_in_view(const Staged& staged) {
    const Change& change = staged.change;
    int self = change.entity;
    const Box watched = change.kind == EventKind::kPlace ? change.box : staged.touched.front();
    const Camera camera = viewpoint(watched.center(), room_of_entity(staged.watch_surface),
                                    world_.entities[self].present ? self : staged.watch_surface);
    emit(camera);
    pending_.push_back(change);
    emit(camera);
    emit(camera);
    if (change.kind == EventKind::kMove && change.surface != staged.watch_surface)
      for (int i = 0; i < 2; ++i)
        emit(viewpoint(change.box.center(), room_of_entity(change.surface), change.entity));
  }

  // The change happens while the camera looks at another surface, or away.
  void happen_out_of_view(const Staged& staged) {
    const Change& change = staged.change;
    std::vector<int> others;
    for (int s : world_.surfaces())
      if (s != staged.watch_surface && s != change.surface) others.push_back(s);
    random_.shuffle(others);
    std::optional<Camera> camera;
    for (int s : others) {
      const Camera candidate = viewpoint(top_centre(s), room_of_entity(s), s);
      if (!sees_any(candidate, staged.touched, change.entity)) {
        camera = candidate;
        break;
      }
    }
    if (!camera)
      camera = away_view(room_of_entity(staged.watch_surface), staged.touched, change.entity);
    emit(*camera);
    pending_.push_back(change);
    emit(*camera);
  }

  void track(const EventPlan& plan) {
    const std::optional<Staged> staged =
        plan.kind == EventKind::kPlace ? stage_placement() : stage_change(plan.kind);
    if (!staged) return;
    if (plan.in_view) {
      happen_in_view(*staged);
    } else {
      happen_out_of_view(*staged);
    }
    if (random_.chance(revisit_rate_)) {
      const Change& change = staged->change;
      if (change.surface >= 0) visit(change.surface, 2);
      if (plan.kind != EventKind::kPlace && staged->watch_surface != change.surface)
        visit(staged->watch_surface, 1);
    }
  }

  // Level 4's day in kDayPhases phases: the robot works in one column of the floor (two rooms
  // joined by a door) at a time, moving on along it. Changes it watches happen where it works,
  // unseen ones anywhere, so that a room left early is seen again hundreds of frames later, when
  // an unseen change elsewhere sends the camera there or on the final tour. Between changes it
  // patrols where it works; the day lasts at least kDayFrames frames before the tour.
  void track_day() {
    constexpr int kDayPhases = 5;
    constexpr std::int64_t kDayFrames = 2000;
    std::vector<int> patrol;
    for (std::size_t i = 0; i < plans_.size(); ++i) {
      const int phase = static_cast<int>(i * kDayPhases / plans_.size());
      patrol = surfaces_in({phase, phase + kDayPhases});
      focus_ = plans_[i].in_view ? std::set<int>{phase, phase + kDayPhases} : std::set<int>{};
      track(plans_[i]);
      focus_.clear();
      for (int n = 0; n < 3 && !patrol.empty(); ++n) visit(random_.pick(patrol), 2);
    }
    while (next_seq_ < kDayFrames && !patrol.empty()) visit(random_.pick(patrol), 2);
  }

  std::vector<int> surfaces_in(const std::set<int>& rooms) const {
    std::vector<int> out;
    for (int s : world_.surfaces())
      if (rooms.count(room_of_entity(s))) out.push_back(s);
    return out;
  }

  // Applies a change to the world and the truth (the event carries the next frame's seq).
  void apply(const Change& change) {
    Entity& e = world_.entities[change.entity];
    TruthEvent event;
    event.seq = next_seq_;
    event.kind = change.kind;
    event.id = e.id;
    if (change.kind == EventKind::kRemove) {
      event.box = e.box;
      e.present = false;
    } else {
      event.box = change.box;
      e.box = change.box;
      e.surface = change.surface;
      e.present = true;
    }
    event.in_view_seqs.emplace();
    if (event.kind != EventKind::kRemove) event.occluded_seqs.emplace();
    // The entity's previous event stops collecting views: its place is no longer current.
    std::erase_if(open_, [&](const Open& open) { return open.entity == change.entity; });
    truth_.events.push_back(std::move(event));
    open_.push_back({truth_.events.size() - 1, change.entity});
  }

  // ---- frames -------------------------------------------------------------------------------
  void emit(const Camera& exact) {
    const WrittenCamera cam = written(exact);
    const std::int64_t seq = next_seq_;
    std::vector<Box> before;  // old places of this frame's changes, for "witnessed"
    const std::size_t first_new = truth_.events.size();
    for (const Change& change : pending_) {
      before.push_back(world_.entities[change.entity].box);
      apply(change);
    }
    pending_.clear();

    const double min_visible = options_.noise.min_visible;
    for (std::size_t i = first_new; i < truth_.events.size(); ++i) {
      TruthEvent& event = truth_.events[i];
      const int entity = entity_of(event.id);
      bool seen = visible_fraction(world_, cam.camera, event.box,
                                   event.kind == EventKind::kRemove ? -1 : entity) >= min_visible;
      if (event.kind == EventKind::kMove)
        seen =
            seen || visible_fraction(world_, cam.camera, before[i - first_new], -1) >= min_visible;
      event.witnessed = seen;
    }
    for (const Open& open : open_) {
      TruthEvent& event = truth_.events[open.event];
      const int self = event.kind == EventKind::kRemove ? -1 : open.entity;
      const Sighting place = sighting(world_, cam.camera, event.box, self);
      if (event.kind == EventKind::kPlace && !event.clear_seq && place.visible >= kClearView)
        event.clear_seq = seq;
      if (place.visible >= min_visible) {
        event.in_view_seqs->push_back(seq);
      } else if (event.occluded_seqs && place.in_frustum >= min_visible) {
        event.occluded_seqs->push_back(seq);  // in the picture, hidden: not detected
      }
    }

    ordered_json line = {{"type", "frame"},
                         {"seq", seq},
                         {"stamp", kStampOrigin + kFramePeriod * static_cast<double>(seq)},
                         {"source", "sim"},
                         {"mode", tracking_ ? "tracking" : "exploration"}};
    const Intrinsics& k = cam.camera.intrinsics;
    line["camera"] = {
        {"position", point_json(cam.position)},
        {"orientation",
         {cam.quaternion[0], cam.quaternion[1], cam.quaternion[2], cam.quaternion[3]}},
        {"intrinsics",
         {{"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy}}},
        {"range", {cam.camera.near, cam.camera.far}}};
    std::optional<RgbdFrame> pixels;
    if (options_.rgbd) {
      pixels =
          render_rgbd(world_, cam.camera, options_.rgbd_faults, kMaxDepth,
                      derive_seed(options_.seed, kRgbdStream, static_cast<std::uint64_t>(seq)));
      char name[32];
      std::snprintf(name, sizeof name, "%06lld.png", static_cast<long long>(seq));
      const std::string depth_path = std::string("depth/") + name,
                        rgb_path = std::string("rgb/") + name;
      line["images"] = {{"depth", {{"path", depth_path}, {"scale", 0.001}}},
                        {"rgb", {{"path", rgb_path}}}};
      sink_(*pixels, depth_path, rgb_path);
    } else if (options_.depth_cols > 0 && options_.depth_rows > 0) {
      line["depth"] = depth_json(cam.camera, seq);
    }
    line["detections"] = detections_json(cam.camera, seq, pixels ? &*pixels : nullptr);
    lines_.push_back(line.dump());
    ++next_seq_;
  }

  ordered_json depth_json(const Camera& camera, std::int64_t seq) const {
    DepthGrid grid =
        render_depth(world_, camera, options_.depth_cols, options_.depth_rows, kMaxDepth);
    Random noise(derive_seed(options_.seed, kDepthStream, static_cast<std::uint64_t>(seq)));
    ordered_json data = ordered_json::array();
    for (float cell : grid.data) {
      const double scale = noise.normal(1.0, options_.noise.depth_noise);
      const bool dropped = noise.chance(options_.noise.depth_dropout);
      data.push_back(dropped || cell <= 0 ? 0.0 : round_to(cell * scale, 1e-3));
    }
    return {{"cols", grid.cols}, {"rows", grid.rows}, {"data", data}};
  }

  // `region`, when given, replaces the box: an instance mask ("mask") or a pixel box ("bbox_px").
  ordered_json detection_json(const Attributes& words, const Box& box, double confidence,
                              bool support, const std::string* truth,
                              const ordered_json* region = nullptr) const {
    ordered_json d = {{"label", words.label},
                      {"color", words.color},
                      {"material", words.material},
                      {"description", words.description}};
    if (region) {
      d.update(*region);
    } else {
      d = box_fields(d, box);
    }
    d["confidence"] = round_to(confidence, 1e-3);
    d["layer"] = support ? "support" : "object";
    d["truth"] = truth ? ordered_json(*truth) : ordered_json(nullptr);
    return d;
  }

  // `pixels`: the frame's RGB-D images; objects are then detected by their masks.
  ordered_json detections_json(const Camera& camera, std::int64_t seq,
                               const RgbdFrame* pixels) const {
    const NoiseOptions& noise = options_.noise;
    std::vector<ordered_json> out;
    std::vector<int> visible_surfaces;
    for (std::size_t i = 0; i < world_.entities.size(); ++i) {
      const Entity& e = world_.entities[i];
      if (!e.present) continue;
      const double seen = visible_fraction(world_, camera, e.box, static_cast<int>(i));
      if (seen < noise.min_visible) continue;  // its draws are its own: skipping changes no other
      Random random(
          derive_seed(options_.seed, kDetectionStream, static_cast<std::uint64_t>(seq), i));
      // The same draws whatever the outcome (common random numbers across noise settings).
      const bool missed = random.chance(noise.miss_rate);
      Eigen::Vector3d centre = e.box.center(), size = e.box.size();
      for (int a = 0; a < 3; ++a) centre[a] += random.normal(0, noise.box_jitter);
      for (int a = 0; a < 3; ++a) size[a] *= std::max(0.3, random.normal(1, noise.size_jitter));
      const Attributes words = vlm_attributes(e.look, noise.wording, random);
      const double confidence = std::clamp(0.5 + 0.45 * seen + random.normal(0, 0.05), 0.05, 0.99);
      if (e.support) visible_surfaces.push_back(static_cast<int>(i));
      if (missed) continue;
      const Box box = rounded(Box{centre - size / 2, centre + size / 2});
      if (pixels && !e.support) {
        const auto mask = pixels->masks.find(static_cast<int>(i));
        // Merged into another's mask, or too small in the picture for the segmenter.
        if (mask == pixels->masks.end() || measured_pixels(*pixels, mask->second) < kMinMaskPixels)
          continue;
        const ordered_json region = {{"mask",
                                      {{"size", {mask->second.rows, mask->second.cols}},
                                       {"counts", coco_string(counts_of(mask->second))}}}};
        out.push_back(detection_json(words, box, confidence, false, &e.id, &region));
        continue;
      }
      out.push_back(detection_json(words, box, confidence, e.support, &e.id));
    }

    Random random(derive_seed(options_.seed, kFalseStream, static_cast<std::uint64_t>(seq)));
    const double whole = std::floor(noise.false_rate);
    const int false_count =
        static_cast<int>(whole) + (random.chance(noise.false_rate - whole) ? 1 : 0);
    std::vector<int> kinds;
    for (std::size_t i = 0; i < catalogue().kinds.size(); ++i)
      if (!catalogue().kinds[i].support) kinds.push_back(static_cast<int>(i));
    for (int n = 0; n < false_count; ++n) {
      const Appearance look = random_appearance(random.pick(kinds), 1, random);
      const Eigen::Vector3d size = catalogue().kinds[look.kind].size;
      Eigen::Vector3d base;
      if (!visible_surfaces.empty()) {
        const Box& top = world_.entities[random.pick(visible_surfaces)].box;
        base = {random.uniform(top.min.x(), top.max.x()), random.uniform(top.min.y(), top.max.y()),
                top.max.z()};
      } else {
        base = camera.world_T_camera * Eigen::Vector3d(random.uniform(-0.5, 0.5), 0, 1.5);
        base.z() = 0;
      }
      const Box box = rounded(Box{base - Eigen::Vector3d(size.x() / 2, size.y() / 2, 0),
                                  base + Eigen::Vector3d(size.x() / 2, size.y() / 2, size.z())});
      const Attributes words = vlm_attributes(look, noise.wording, random);
      const double confidence = random.uniform(0.3, 0.7);
      if (pixels) {  // a segmenter's false positive: the pixels where the box would be
        const auto image = image_rectangle(camera, camera.world_T_camera.inverse(), box, 0.1);
        if (!image) continue;
        const Eigen::Vector2d lo = image->first.array().round(), hi = image->second.array().round();
        if (measured_pixels(*pixels, mask_from_pixel_box(pixels->rows, pixels->cols, lo.x(), lo.y(),
                                                         hi.x(), hi.y())) < kMinMaskPixels)
          continue;
        const ordered_json region = {{"bbox_px", {lo.x(), lo.y(), hi.x(), hi.y()}}};
        out.push_back(detection_json(words, box, confidence, false, nullptr, &region));
        continue;
      }
      out.push_back(detection_json(words, box, confidence, false, nullptr));
    }
    random.shuffle(out);
    return ordered_json(out);
  }

  // The pixels of `mask` with depth.
  static int measured_pixels(const RgbdFrame& frame, const perception::Mask& mask) {
    int count = 0;
    for (std::size_t i = 0; i < mask.pixels.size(); ++i)
      count += mask.pixels[i] != 0 && frame.depth_mm[i] != 0 ? 1 : 0;
    return count;
  }

  int entity_of(const std::string& id) const {
    for (std::size_t i = 0; i < world_.entities.size(); ++i)
      if (world_.entities[i].id == id) return static_cast<int>(i);
    return -1;
  }

  struct Open {
    std::size_t event;  // index into truth_.events
    int entity;
  };

  ScenarioOptions options_;
  const RgbdSink& sink_;
  Random random_;  // the world and the camera path
  World world_;
  Truth truth_;
  std::vector<std::string> lines_;
  std::vector<EventPlan> plans_;
  std::vector<Change> pending_;  // applied right before the next frame
  std::vector<Open> open_;       // events whose place is current: collecting in-view seqs
  std::set<int> moved_;
  std::set<int> focus_;  // rooms an object to change is picked in (level 4's day); empty: any
  double revisit_rate_ = 0.5;
  bool move_each_once_ = false;
  bool tracking_ = false;
  std::int64_t next_seq_ = 0;
};

}  // namespace

std::optional<NoiseOptions> noise_preset(std::string_view name) {
  NoiseOptions noise;
  if (name == "default") return noise;
  if (name == "none") {
    noise.wording = {0, 0, 0, 0, 0, 0};
    noise.miss_rate = noise.false_rate = 0;
    noise.box_jitter = noise.size_jitter = noise.depth_noise = noise.depth_dropout = 0;
    return noise;
  }
  if (name == "low") {
    noise.wording = {0.1, 0.1, 0.1, 0.2, 0.01, 0.0};
    noise.miss_rate = 0.03;
    noise.false_rate = 0.01;
    noise.box_jitter = 0.01;
    noise.size_jitter = 0.02;
    return noise;
  }
  if (name == "high") {
    noise.wording = {0.5, 0.5, 0.5, 0.9, 0.15, 0.05};
    noise.miss_rate = 0.25;
    noise.false_rate = 0.2;
    noise.box_jitter = 0.04;
    noise.size_jitter = 0.1;
    noise.depth_noise = 0.03;
    noise.depth_dropout = 0.05;
    return noise;
  }
  return std::nullopt;
}

nlohmann::json to_json(const NoiseOptions& n) {
  return {{"synonym_rate", n.wording.synonym_rate},
          {"color_variant_rate", n.wording.color_variant_rate},
          {"material_variant_rate", n.wording.material_variant_rate},
          {"paraphrase_rate", n.wording.paraphrase_rate},
          {"unknown_rate", n.wording.unknown_rate},
          {"wrong_color_rate", n.wording.wrong_color_rate},
          {"miss_rate", n.miss_rate},
          {"false_rate", n.false_rate},
          {"box_jitter", n.box_jitter},
          {"size_jitter", n.size_jitter},
          {"depth_noise", n.depth_noise},
          {"depth_dropout", n.depth_dropout},
          {"min_visible", n.min_visible}};
}

Scenario generate_scenario(const ScenarioOptions& options, const RgbdSink& sink) {
  const NoiseOptions& n = options.noise;
  for (auto [value, name] : {std::pair{n.wording.synonym_rate, "synonym rate"},
                             {n.wording.color_variant_rate, "colour variant rate"},
                             {n.wording.material_variant_rate, "material variant rate"},
                             {n.wording.paraphrase_rate, "paraphrase rate"},
                             {n.wording.unknown_rate, "unknown rate"},
                             {n.wording.wrong_color_rate, "wrong colour rate"},
                             {n.miss_rate, "miss rate"},
                             {n.depth_dropout, "depth dropout"},
                             {n.min_visible, "minimum visible fraction"}})
    check_rate(value, name);
  for (auto [value, name] : {std::pair{n.false_rate, "false rate"},
                             {n.box_jitter, "box jitter"},
                             {n.size_jitter, "size jitter"},
                             {n.depth_noise, "depth noise"}})
    if (!(value >= 0 && value <= 100))
      throw std::invalid_argument(std::string("sim: ") + name + " must be >= 0, got " +
                                  std::to_string(value));
  if (options.depth_cols < 0 || options.depth_rows < 0 || options.depth_cols > 640 ||
      options.depth_rows > 480)
    throw std::invalid_argument("sim: depth grid size must be within 0..640 x 0..480");
  if (options.rgbd && !sink) throw std::invalid_argument("sim: RGB-D frames need a sink");
  return Generator(options, sink).run();
}

RgbdSink png_sink(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "depth");
  std::filesystem::create_directories(dir / "rgb");
  return [dir](const RgbdFrame& frame, const std::string& depth_path, const std::string& rgb_path) {
    image::write_png_grey16(dir / depth_path, frame.rows, frame.cols, frame.depth_mm.data(),
                            image::PngCompression::kFast);
    image::write_png_rgb8(dir / rgb_path, frame.rows, frame.cols, frame.rgb.data(),
                          image::PngCompression::kFast);
  };
}

void write_scenario(const Scenario& scenario, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  auto write = [](const std::filesystem::path& path, auto&& body) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path.string() + ": cannot be written");
    body(out);
    out.flush();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  };
  write(dir / "frames.jsonl", [&](std::ostream& out) {
    for (const std::string& line : scenario.lines) out << line << '\n';
  });
  write(dir / "truth.json", [&](std::ostream& out) { out << format_truth(scenario.truth); });
}

}  // namespace lost3dsg::sim

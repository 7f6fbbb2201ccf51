#include "eval/world.h"

#include <cmath>

namespace lost3dsg::sim {

namespace {
bool overlap_xy(const Box& a, const Box& b, double gap) {
  return a.min.x() < b.max.x() + gap && b.min.x() < a.max.x() + gap &&
         a.min.y() < b.max.y() + gap && b.min.y() < a.max.y() + gap;
}
// The wall across `axis` at `at` from `from` to `to` along the other axis, with a door.
void add_wall_with_door(World& world, int axis, double at, double from, double to, double height,
                        Random& random) {
  constexpr double kDoorMargin = 0.5;  // from the wall's ends
  const int along = 1 - axis;
  const double door = random.uniform(from + kDoorMargin, to - kDoorMargin - kDoorWidth);
  for (auto [lo, hi] : {std::pair{from, door}, {door + kDoorWidth, to}}) {
    Box wall{{0, 0, 0}, {0, 0, height}};
    wall.min[axis] = at - kWallHalf;
    wall.max[axis] = at + kWallHalf;
    wall.min[along] = lo;
    wall.max[along] = hi;
    world.walls.push_back(rounded(wall));
  }
}

}  // namespace

double round_to(double value, double step) {
  // Scaling by the integer 1/step and dividing back gives the double nearest to the decimal,
  // which prints in its shortest form (1.434, not 1.4340000000000002).
  const double scale = std::round(1.0 / step);
  return std::round(value * scale) / scale;
}

Box rounded(const Box& box) {
  Box out;
  for (int i = 0; i < 3; ++i) {
    out.min[i] = round_to(box.min[i], 1e-4);
    out.max[i] = round_to(box.max[i], 1e-4);
  }
  return out;
}

Eigen::Vector3d turned(const Eigen::Vector3d& size, Random& random) {
  return random.chance(0.5) ? Eigen::Vector3d(size.y(), size.x(), size.z()) : size;
}

void add_floor(World& world, const std::vector<double>& widths, const std::vector<double>& depths,
               const std::vector<std::string>& names, double height, Random& random) {
  std::vector<double> x = {0}, y = {0};
  for (double w : widths) x.push_back(x.back() + w);
  for (double d : depths) y.push_back(y.back() + d);
  const std::size_t columns = widths.size(), rows = depths.size();
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < columns; ++c)
      world.rooms.push_back(
          {names.at(r * columns + c), Box{{x[c], y[r], 0}, {x[c + 1], y[r + 1], height}}});
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c + 1 < columns; ++c)
      add_wall_with_door(world, 0, x[c + 1], y[r], y[r + 1], height, random);
  for (std::size_t r = 0; r + 1 < rows; ++r)
    for (std::size_t c = 0; c < columns; ++c)
      add_wall_with_door(world, 1, y[r + 1], x[c], x[c + 1], height, random);
}

Box World::shell() const {
  Box out = rooms.front().box;
  for (const SimRoom& room : rooms) {
    out.min = out.min.cwiseMin(room.box.min);
    out.max = out.max.cwiseMax(room.box.max);
  }
  return out;
}

int World::room_of(const Eigen::Vector3d& p) const {
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    const Box& b = rooms[i].box;
    if (p.x() >= b.min.x() && p.x() <= b.max.x() && p.y() >= b.min.y() && p.y() <= b.max.y())
      return static_cast<int>(i);
  }
  return -1;
}

std::vector<int> World::surfaces() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < entities.size(); ++i)
    if (entities[i].support && entities[i].present) out.push_back(static_cast<int>(i));
  return out;
}

std::vector<int> World::objects_on(int surface) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < entities.size(); ++i)
    if (!entities[i].support && entities[i].present && entities[i].surface == surface)
      out.push_back(static_cast<int>(i));
  return out;
}

std::string World::next_id(const std::string& label) const {
  std::string base = label;
  for (char& ch : base)
    if (ch == ' ') ch = '-';
  int n = 1;
  for (const Entity& e : entities)
    if (e.id.rfind(base + "-", 0) == 0 && e.id.find('-', base.size() + 1) == std::string::npos)
      n = std::max(n, std::atoi(e.id.c_str() + base.size() + 1) + 1);
  return base + "-" + std::to_string(n);
}

std::optional<Box> World::free_spot(int surface, const Eigen::Vector3d& size, Random& random,
                                    int ignore, std::optional<Eigen::Vector3d> away_from,
                                    double min_distance) const {
  constexpr double kMargin = 0.03;  // from the surface's edge
  constexpr double kGap = 0.04;     // between objects
  const Box& top = entities[surface].box;
  const double x_lo = top.min.x() + kMargin, x_hi = top.max.x() - kMargin - size.x();
  const double y_lo = top.min.y() + kMargin, y_hi = top.max.y() - kMargin - size.y();
  if (x_hi <= x_lo || y_hi <= y_lo) return std::nullopt;
  for (int trial = 0; trial < 300; ++trial) {
    Box box;
    box.min = {random.uniform(x_lo, x_hi), random.uniform(y_lo, y_hi), top.max.z()};
    box.max = box.min + size;
    box = rounded(box);
    if (away_from && (box.center() - *away_from).norm() < min_distance) continue;
    bool clear = true;
    for (int other : objects_on(surface))
      if (other != ignore && overlap_xy(box, entities[other].box, kGap)) clear = false;
    if (clear) return box;
  }
  return std::nullopt;
}

bool World::standable(const Eigen::Vector3d& p, double radius) const {
  const int room = room_of(p);
  if (room < 0) return false;
  const Box& r = rooms[room].box;
  if (p.x() - radius < r.min.x() || p.x() + radius > r.max.x() || p.y() - radius < r.min.y() ||
      p.y() + radius > r.max.y())
    return false;
  Box robot;
  robot.min = {p.x() - radius, p.y() - radius, 0};
  robot.max = {p.x() + radius, p.y() + radius, 2};
  for (const Box& wall : walls)
    if (overlap_xy(robot, wall, 0)) return false;
  for (int s : surfaces())
    if (overlap_xy(robot, entities[s].box, 0)) return false;
  return true;
}

}  // namespace lost3dsg::sim

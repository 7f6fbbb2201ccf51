#include "eval/format.h"

#include <iomanip>
#include <sstream>

namespace lost3dsg::sim {

std::string fixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

std::string ratio(const Count& c) { return std::to_string(c.hit) + "/" + std::to_string(c.total); }

std::string rate(const Count& c) { return c.total ? fixed(double(c.hit) / c.total) : "-"; }

std::string cell(const Count& c) {
  return c.total ? ratio(c) + " (" + fixed(double(c.hit) / c.total, 2) + ")" : "-";
}

}  // namespace lost3dsg::sim

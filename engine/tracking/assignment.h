// engine/tracking/assignment.h: one-to-one assignment maximising total utility (Hungarian method).
#pragma once

#include <optional>
#include <vector>

namespace lost3dsg {

//! utility[r][c]: the gain of pairing row r with column c, or nullopt when they may not pair.
//! Returns, per row, the column it is paired with (nullopt: unpaired). No column is used twice,
//! only allowed cells are paired, and the total utility of the pairs is maximal (utilities are
//! meant to be positive: a pair of utility <= 0 is no better than none). Every row has the same
//! number of columns. Rows and columns joined by allowed cells are solved apart, each such
//! component by the Hungarian method in O(small^2 x large) of its sides: the cost is that of the
//! gated pairs, not of the whole matrix.
std::vector<std::optional<std::size_t>> assign_one_to_one(
    const std::vector<std::vector<std::optional<double>>>& utility);

}  // namespace lost3dsg

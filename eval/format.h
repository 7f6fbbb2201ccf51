// eval/format.h: how the evaluation's text reports (eval/run.h, eval/suites.h) write numbers,
// so that every table rounds the same way. Pure functions, safe from any thread.
#pragma once

#include <string>

#include "eval/metrics.h"

namespace lost3dsg::sim {

//! `value` with `digits` decimals ("0.957"; std::fixed, rounded as iostreams do).
std::string fixed(double value, int digits = 3);

//! "hit/total".
std::string ratio(const Count& c);

//! hit / total with 3 decimals; "-" when total is 0.
std::string rate(const Count& c);

//! "hit/total (share with 2 decimals)"; "-" when total is 0.
std::string cell(const Count& c);

}  // namespace lost3dsg::sim

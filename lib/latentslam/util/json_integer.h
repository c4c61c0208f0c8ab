// Integers read from JSON files written by someone else. nlohmann's get<int>() converts a
// floating-point value with a plain cast, which is undefined behaviour when it does not fit
// (1e97 in a damaged file: found by tests/fuzz), so readers of untrusted JSON take integers
// through JsonInteger.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "latentslam/util/utf8.h"

namespace lslam {

// `j` as an integer in [min, max] (min <= max); std::runtime_error saying why otherwise. A
// number with a fraction or an exponent ("2.0", "1e3") is not an integer.
inline long long JsonInteger(const nlohmann::json& j, long long min, long long max) {
  if (j.is_number_unsigned()) {
    const unsigned long long u = j.get<unsigned long long>();
    if (u <= static_cast<unsigned long long>(max) && static_cast<long long>(u) >= min) return static_cast<long long>(u);
  } else if (j.is_number_integer()) {
    const long long v = j.get<long long>();
    if (v >= min && v <= max) return v;
  } else {
    throw std::runtime_error("expected an integer, got " + Printable(j.dump(), 40));
  }
  throw std::runtime_error(j.dump() + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
}

}  // namespace lslam

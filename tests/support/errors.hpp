#pragma once
// Test helpers for the error messages of bad input: the text of the InputError f throws ("" if
// none), and a substring check.
#include <string>

#include "sfrcdem/core/error.hpp"

namespace sfrcdem::testing {

template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace sfrcdem::testing

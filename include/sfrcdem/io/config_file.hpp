#pragma once
// A run's config: a default (the program's own, in JSON) with the user's file merged over it
// (RFC 7386 merge patch), so a config need only name what it changes. Objects whose keys depend
// on a choice inside them (a mould's shape, a pulse's kind, a group table) are replaced whole
// instead of merged: merged, a user's {"kind": "half_sine", ...} would keep the default
// trapezoid's keys and be refused for them.
#include <fstream>
#include <initializer_list>
#include <string>
#include <string_view>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/io/json_params.hpp"

namespace sfrcdem::io {

/// `default_config` with the file at `path` (if not empty) merged over it; the top-level objects
/// named in `replaced_whole` are taken from the user's file as they are.
inline Json read_config(std::string_view default_config, const std::string& path,
                        std::initializer_list<const char*> replaced_whole = {}) {
  Json config = Json::parse(default_config);
  if (path.empty()) return config;
  std::ifstream in(path);
  if (!in) throw InputError("cannot open config " + path);
  Json user;
  try {
    user = Json::parse(in);
  } catch (const Json::exception& e) {  // parse_error, or out_of_range for a number like 1e400
    throw InputError("config " + path + " is not valid JSON: " + e.what());
  }
  if (!user.is_object()) throw InputError("config " + path + " must be a JSON object");
  config.merge_patch(user);
  for (const char* key : replaced_whole)
    if (user.contains(key)) config[key] = user[key];
  return config;
}

}  // namespace sfrcdem::io

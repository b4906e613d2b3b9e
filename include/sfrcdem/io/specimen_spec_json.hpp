#pragma once
// The specimen spec (specimen/specimen_spec.hpp) from and to JSON, through the one reader of
// io/json_params.hpp: the sections with field tables by read_object, their other keys (enums by
// name, vectors, the sieve curve, nested objects) by its key readers, and every key checked by
// its one unknown-key check.
//
//   {"description": "...", "seed": 1,
//    "domain": {"shape": "cylinder", "diameter", "height"} | {"shape": "box", "size": [x, y, z]},
//    "aggregate": {fields, "sieve_curve": [[size, percent_passing], {"size", "percent_passing"}, ...],
//                  "templates": {fields}, "pebble_fill": {fields}},
//    "fiber": {fields, "aspect_ratio" (instead of balls_per_fiber), "shape", "orientation",
//              "axis": [x, y, z], "placement", "volume_basis"},
//    "matrix": {fields}, "equilibration": {fields}, "grouping": {fields}}
//
// Absent keys keep their defaults; an unknown key, a value of the wrong type or an enum name not
// in the list is an InputError naming the full JSON path ("config.specimen.aggregate.
// sieve_curve[2][1] must be a number"), then SpecimenSpec::validate checks every value and the
// checks across fields. spec_from_json and to_json stay in namespace specimen, beside the spec.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/specimen/gradation.hpp"
#include "sfrcdem/specimen/specimen_spec.hpp"

namespace sfrcdem::io {

namespace specimen_json_detail {

using specimen::AggregateSpec;
using specimen::DomainShape;
using specimen::DomainSpec;
using specimen::FiberOrientation;
using specimen::FiberPlacement;
using specimen::FiberShape;
using specimen::FiberSpec;
using specimen::FiberVolumeBasis;
using specimen::SievePoint;

// The JSON names of the spec's enums, for reading and writing.
inline constexpr EnumNames<DomainShape, 2> kDomainShapes{{{"cylinder", DomainShape::cylinder}, {"box", DomainShape::box}}};
inline constexpr EnumNames<FiberShape, 2> kFiberShapes{{{"straight", FiberShape::straight}, {"hooked", FiberShape::hooked}}};
inline constexpr EnumNames<FiberOrientation, 2> kFiberOrientations{
    {{"isotropic", FiberOrientation::isotropic}, {"aligned", FiberOrientation::aligned}}};
inline constexpr EnumNames<FiberPlacement, 2> kFiberPlacements{
    {{"after_aggregates", FiberPlacement::after_aggregates}, {"before_aggregates", FiberPlacement::before_aggregates}}};
inline constexpr EnumNames<FiberVolumeBasis, 2> kFiberVolumeBases{
    {{"balls", FiberVolumeBasis::balls}, {"cylinder", FiberVolumeBasis::cylinder}}};

/// The domain: its keys depend on its shape (a cylinder has no size, a box no diameter).
inline void read_domain(const Json& d, const std::string& path, DomainSpec& domain) {
  require_object(d, path);
  if (const Json* v = find_member(d, "shape")) domain.shape = read_enum(*v, key_path(path, "shape"), kDomainShapes);
  if (domain.shape == DomainShape::cylinder) {
    require_keys(d, path, {"shape", "diameter", "height"});
    if (const Json* v = find_member(d, "diameter")) domain.diameter = read_number(*v, key_path(path, "diameter"));
    if (const Json* v = find_member(d, "height")) domain.height = read_number(*v, key_path(path, "height"));
  } else {
    require_keys(d, path, {"shape", "size"});
    if (const Json* v = find_member(d, "size")) domain.size = read_vec3(*v, key_path(path, "size"));
  }
}

/// Points as [size, percent_passing] pairs or {"size", "percent_passing"} objects.
inline std::vector<SievePoint> read_sieve_curve(const Json& v, const std::string& path) {
  std::vector<SievePoint> points;
  read_array(v, path, "an array of [size, percent_passing] pairs", [&](const Json& e, const std::string& where) {
    if (e.is_array()) {
      if (e.size() != 2) throw InputError(where + " must be a [size, percent_passing] pair");
      points.push_back({read_number(e[0], index_path(where, 0)), read_number(e[1], index_path(where, 1))});
    } else if (e.is_object()) {
      require_keys(e, where, {"size", "percent_passing"});
      points.push_back({number(e, where, "size"), number(e, where, "percent_passing")});
    } else {
      throw InputError(where + " must be a [size, percent_passing] pair");
    }
  });
  return points;
}

inline void read_aggregate(const Json& j, const std::string& path, AggregateSpec& a) {
  read_object(j, path, a,
              key_reader("sieve_curve", [&](const Json& v, const std::string& where) { a.sieve_curve = read_sieve_curve(v, where); }),
              object_key("templates", a.templates), object_key("pebble_fill", a.pebble_fill));
}

inline void read_fiber(const Json& j, const std::string& path, FiberSpec& f) {
  read_object(j, path, f,
              key_reader("aspect_ratio",
                         [&](const Json& v, const std::string& where) {
                           if (find_member(j, "balls_per_fiber") != nullptr)
                             throw InputError(path + ": give balls_per_fiber or aspect_ratio, not both (for touching balls they are equal)");
                           const double a = read_number(v, where);
                           // A chain of N touching balls of diameter d is N·d long: its aspect ratio is N exactly.
                           require(std::isfinite(a) && a >= 2 && a <= 1e6 && std::abs(a - std::round(a)) < 1e-9, where,
                                   "a whole number >= 2 (the number of touching balls, at most 1e6)", a);
                           f.balls_per_fiber = static_cast<int>(std::lround(a));
                         }),
              enum_key("shape", f.shape, kFiberShapes), enum_key("orientation", f.orientation, kFiberOrientations),
              vec3_key("axis", f.axis), enum_key("placement", f.placement, kFiberPlacements),
              enum_key("volume_basis", f.volume_basis, kFiberVolumeBases));
}

}  // namespace specimen_json_detail

}  // namespace sfrcdem::io

namespace sfrcdem::specimen {

/// Reads a spec from JSON: keys absent keep their defaults, unknown keys and bad values throw
/// InputError naming them; then SpecimenSpec::validate(). `path` is where the spec sits in the
/// user's file (e.g. "config.specimen"): it prefixes every key named in errors ("" = the top).
inline SpecimenSpec spec_from_json(const io::Json& j, const std::string& path = "") {
  using namespace io;
  using namespace io::specimen_json_detail;
  require_object(j, path.empty() ? std::string("specimen spec") : path);
  require_keys(j, path.empty() ? std::string("spec") : path,
               {"description", "seed", "domain", "aggregate", "fiber", "matrix", "equilibration", "grouping"});
  SpecimenSpec s;
  if (const Json* v = find_member(j, "description")) s.description = read_string(*v, key_path(path, "description"));
  if (const Json* v = find_member(j, "seed")) s.seed = read_integer<std::uint64_t>(*v, key_path(path, "seed"), "a non-negative integer");
  if (const Json* v = find_member(j, "domain")) read_domain(*v, key_path(path, "domain"), s.domain);
  if (const Json* v = find_member(j, "aggregate")) read_aggregate(*v, key_path(path, "aggregate"), s.aggregate);
  if (const Json* v = find_member(j, "fiber")) read_fiber(*v, key_path(path, "fiber"), s.fiber);
  if (const Json* v = find_member(j, "matrix")) read_object(*v, key_path(path, "matrix"), s.matrix);
  if (const Json* v = find_member(j, "equilibration")) read_object(*v, key_path(path, "equilibration"), s.equilibration);
  if (const Json* v = find_member(j, "grouping")) read_object(*v, key_path(path, "grouping"), s.grouping);
  s.validate(path.empty() ? std::string() : path + ".");
  return s;
}

/// The spec as JSON; spec_from_json(to_json(s)) gives s back.
inline io::Json to_json(const SpecimenSpec& s) {
  using namespace io;
  using namespace io::specimen_json_detail;
  Json j = Json::object();
  j["description"] = s.description;
  j["seed"] = s.seed;
  if (s.domain.shape == DomainShape::cylinder)
    j["domain"] = {{"shape", enum_name(s.domain.shape, kDomainShapes)}, {"diameter", s.domain.diameter}, {"height", s.domain.height}};
  else
    j["domain"] = {{"shape", enum_name(s.domain.shape, kDomainShapes)}, {"size", vec3_json(s.domain.size)}};
  Json a = params_to_json(s.aggregate);
  Json curve = Json::array();
  for (const SievePoint& p : s.aggregate.sieve_curve) curve.push_back(Json::array({p.size, p.percent_passing}));
  a["sieve_curve"] = curve;
  a["templates"] = params_to_json(s.aggregate.templates);
  a["pebble_fill"] = params_to_json(s.aggregate.pebble_fill);
  j["aggregate"] = a;
  Json f = params_to_json(s.fiber);
  f["shape"] = enum_name(s.fiber.shape, kFiberShapes);
  f["orientation"] = enum_name(s.fiber.orientation, kFiberOrientations);
  f["axis"] = vec3_json(s.fiber.axis);
  f["volume_basis"] = enum_name(s.fiber.volume_basis, kFiberVolumeBases);
  f["placement"] = enum_name(s.fiber.placement, kFiberPlacements);
  j["fiber"] = f;
  j["matrix"] = params_to_json(s.matrix);
  j["equilibration"] = params_to_json(s.equilibration);
  j["grouping"] = params_to_json(s.grouping);
  return j;
}

}  // namespace sfrcdem::specimen

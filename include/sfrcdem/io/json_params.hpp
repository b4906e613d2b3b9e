#pragma once
// The one JSON reader of sfrcdem (docs/architecture.md §3.1): every config and parameter object
// is read through these functions, so every reader checks types, keys and ranges the same way.
//   - A struct with a field table (detail/fields.hpp) is read by params_from_json: keys are the
//     field names, absent keys keep the defaults (or are missing, when required), then the
//     struct's own validate() checks ranges.
//   - A struct that also has members outside its field table (strings, enums, vectors, arrays,
//     nested objects) is read by read_object, with one KeyReader per such key (key_reader,
//     enum_key, vec3_key, object_key), which also makes that key known.
//   - Single values: read_bool, read_integer, read_number, read_string, read_enum, read_vec3,
//     read_array; members: find_member, required_member, required_object, optional_object,
//     required_string, number.
//   - Keys: reject_unknown_keys is the one unknown-key check, behind every reader (require_keys
//     for a fixed list of keys), so a typo never falls back to a default silently.
// Every error is an InputError naming the value by its full JSON path, as the user's file has it
// ("config.specimen.aggregate.sieve_curve[2][1] must be a number", "matrix.porsity is not a
// known key", "config.source.duration_s is missing").
#include <algorithm>
#include <array>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include <nlohmann/json.hpp>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/detail/fields.hpp"

namespace sfrcdem::io {

using Json = nlohmann::json;

// ---- paths -------------------------------------------------------------------------------------

/// The path of member `key` of the object at `path`: "path.key", or "key" at the top ("").
inline std::string key_path(const std::string& path, std::string_view key) {
  std::string out = path;
  if (!out.empty()) out += '.';
  out += key;
  return out;
}
/// The path of element `i` of the array at `path`: "path[i]".
inline std::string index_path(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// ---- objects and the one unknown-key check -----------------------------------------------------

/// An InputError "<name> must be a JSON object" unless `j` is one.
inline void require_object(const Json& j, const std::string& name) {
  if (!j.is_object()) throw InputError(name + " must be a JSON object");
}

/// The one unknown-key check of every reader: each key of object `j` (at `path`) must be one that
/// `is_known(key)` accepts, else "<path>.<key> is not a known key".
template <class Known>
void reject_unknown_keys(const Json& j, const std::string& path, const Known& is_known) {
  require_object(j, path);
  for (const auto& item : j.items()) {
    const std::string& key = item.key();  // not a structured binding: clang 14 cannot capture one
    if (!is_known(std::string_view(key))) throw InputError(key_path(path, key) + " is not a known key");
  }
}

/// Object `j` at `path` may hold only the keys in `allowed`.
inline void require_keys(const Json& j, const std::string& path, std::initializer_list<std::string_view> allowed) {
  require_object(j, path);
  reject_unknown_keys(j, path, [&](std::string_view key) { return std::find(allowed.begin(), allowed.end(), key) != allowed.end(); });
}

/// Whether `key` names a field of P's field table.
template <class P>
bool has_field(std::string_view key) {
  return std::apply([&](const auto&... f) { return ((f.name == key) || ...); }, P::fields());
}

// ---- values ------------------------------------------------------------------------------------

/// Whether `v` is a JSON integer that `T` holds (a larger one would silently wrap around).
template <class T>
bool integer_fits(const Json& v) {
  if (v.is_number_unsigned()) return std::in_range<T>(v.get<std::uint64_t>());
  return v.is_number_integer() && std::in_range<T>(v.get<std::int64_t>());
}
/// " in [min, max]" of T, for messages.
template <class T>
std::string integer_range() {
  return " in [" + std::to_string(std::numeric_limits<T>::min()) + ", " + std::to_string(std::numeric_limits<T>::max()) + "]";
}

inline bool read_bool(const Json& v, const std::string& where) {
  if (!v.is_boolean()) throw InputError(where + " must be true or false");
  return v.get<bool>();
}
/// An integer that T holds; `what` is what the message asks for (default "an integer in [min, max]").
template <class T>
T read_integer(const Json& v, const std::string& where, std::string_view what = {}) {
  if (!integer_fits<T>(v))
    throw InputError(where + " must be " + (what.empty() ? "an integer" + integer_range<T>() : std::string(what)));
  return v.get<T>();
}
/// A number; its `unit` (e.g. "m"), when given, is named in the message.
inline double read_number(const Json& v, const std::string& where, std::string_view unit = {}) {
  if (!v.is_number())
    throw InputError(where + " must be a number" + (unit.empty() ? std::string() : " [" + std::string(unit) + "]"));
  return v.get<double>();
}
inline std::string read_string(const Json& v, const std::string& where) {
  if (!v.is_string()) throw InputError(where + " must be a string");
  return v.get<std::string>();
}

/// The JSON names of an enum's values, e.g. {{{"straight", FiberShape::straight}, {"hooked", ...}}}.
template <class E, std::size_t N>
using EnumNames = std::array<std::pair<std::string_view, E>, N>;

/// The value that string `v` names; any other string is refused with the choices
/// (`fiber.shape must be "straight" or "hooked", got "crimped"`).
template <class E, std::size_t N>
E read_enum(const Json& v, const std::string& where, const EnumNames<E, N>& names) {
  const std::string name = read_string(v, where);
  for (const auto& [n, e] : names)
    if (n == name) return e;
  std::string choices;
  for (std::size_t k = 0; k < N; ++k)
    choices += std::string(k == 0 ? "" : k + 1 == N ? " or " : ", ") + "\"" + std::string(names[k].first) + "\"";
  throw InputError(where + " must be " + choices + ", got \"" + name + "\"");
}
/// The JSON name of `e`.
template <class E, std::size_t N>
std::string enum_name(E e, const EnumNames<E, N>& names) {
  for (const auto& [n, v] : names)
    if (v == e) return std::string(n);
  throw std::logic_error("an enum value without a JSON name");
}

inline Vec3 read_vec3(const Json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 3) throw InputError(where + " must be an array of 3 numbers");
  return {read_number(v[0], index_path(where, 0)), read_number(v[1], index_path(where, 1)),
          read_number(v[2], index_path(where, 2))};
}
inline Json vec3_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

/// Calls element(e, "where[i]") on each element of array `v`; otherwise "<where> must be <what>".
template <class F>
void read_array(const Json& v, const std::string& where, std::string_view what, F&& element) {
  if (!v.is_array()) throw InputError(where + " must be " + std::string(what));
  for (std::size_t i = 0; i < v.size(); ++i) element(v[i], index_path(where, i));
}

// ---- members -----------------------------------------------------------------------------------

/// Member `key` of `j`, or nullptr when absent (or when `j` is not an object).
inline const Json* find_member(const Json& j, std::string_view key) {
  const auto it = j.find(std::string(key));
  return it == j.end() ? nullptr : &*it;
}
/// Member `key` of the object `j` at `path`, or "<path>.<key> is missing".
inline const Json& required_member(const Json& j, const std::string& path, std::string_view key) {
  const Json* v = find_member(j, key);
  if (v == nullptr) throw InputError(key_path(path, key) + " is missing");
  return *v;
}
/// Member `key` as an object; it is required.
inline const Json& required_object(const Json& j, const std::string& path, std::string_view key) {
  const Json& v = required_member(j, path, key);
  require_object(v, key_path(path, key));
  return v;
}
/// Member `key` as an object, or an empty object when it is absent.
inline Json optional_object(const Json& j, const std::string& path, std::string_view key) {
  const Json* v = find_member(j, key);
  if (v == nullptr) return Json::object();
  require_object(*v, key_path(path, key));
  return *v;
}
/// Member `key` as a string; it is required.
inline std::string required_string(const Json& j, const std::string& path, std::string_view key) {
  return read_string(required_member(j, path, key), key_path(path, key));
}
/// Member `key` as a number; it is required.
inline double number(const Json& j, const std::string& path, std::string_view key) {
  return read_number(required_member(j, path, key), key_path(path, key));
}

// ---- field tables ------------------------------------------------------------------------------

/// A field's value, checked against the field's type: bool, integer (in range) or number.
template <class T>
T read_field_value(const Json& v, const std::string& where, std::string_view unit) {
  if constexpr (std::is_same_v<T, bool>) return read_bool(v, where);
  else if constexpr (std::is_integral_v<T>) return read_integer<T>(v, where);
  else return static_cast<T>(read_number(v, where, unit));
}

/// Reads the members of object `j` (at `path`) that name fields of P into `p`, in the table's
/// order. Absent ones keep their value in `p`, unless `required`: then each is "... is missing".
template <class P>
void read_fields(const Json& j, const std::string& path, P& p, bool required = false) {
  std::apply([&](const auto&... f) {
    ([&] {
      const Json* v = find_member(j, f.name);
      if (v == nullptr) {
        if (required) throw InputError(key_path(path, f.name) + " is missing");
        return;
      }
      using T = std::remove_cvref_t<decltype(p.*(f.member))>;
      p.*(f.member) = read_field_value<T>(*v, key_path(path, f.name), f.unit);
    }(), ...);
  }, P::fields());
}

template <class P>
void write_fields(Json& j, const P& p) {
  std::apply([&](const auto&... f) { ((j[std::string(f.name)] = p.*(f.member)), ...); }, P::fields());
}

/// Reads `P` from object `j`: the fields by their names (absent keys keep the values of
/// `defaults`, unless `required`: then every field must be present), no other key, then
/// P::validate.
template <class P>
P params_from_json(const Json& j, const std::string& path, const P& defaults = {}, bool required = false) {
  require_object(j, path);
  P p = defaults;
  read_fields(j, path, p, required);
  reject_unknown_keys(j, path, [](std::string_view key) { return has_field<P>(key); });
  p.validate(path + ".");
  return p;
}

template <class P>
Json params_to_json(const P& p) {
  Json j = Json::object();
  write_fields(j, p);
  return j;
}

// ---- objects with members outside their field table ---------------------------------------------

/// How read_object reads one key that is not in the field table: read(value, path of the value).
template <class F>
struct KeyReader {
  std::string_view key;
  F read;
};
template <class F>
KeyReader<F> key_reader(std::string_view key, F read) {
  return {key, std::move(read)};
}
/// `key` names a value of enum `out` (read_enum).
template <class E, std::size_t N>
auto enum_key(std::string_view key, E& out, const EnumNames<E, N>& names) {
  return key_reader(key, [&out, &names](const Json& v, const std::string& where) { out = read_enum(v, where, names); });
}
/// `key` is an array of 3 numbers.
inline auto vec3_key(std::string_view key, Vec3& out) {
  return key_reader(key, [&out](const Json& v, const std::string& where) { out = read_vec3(v, where); });
}

/// Reads object `j` at `path` into `p`. Its keys must be fields of P or keys of `readers`; then
/// the fields present are read (read_fields), then each reader's key present, in the order given.
/// Absent keys keep their values; nothing is validated (the caller validates the whole).
template <class P, class... F>
void read_object(const Json& j, const std::string& path, P& p, const KeyReader<F>&... readers) {
  reject_unknown_keys(j, path, [&](std::string_view key) { return has_field<P>(key) || ((key == readers.key) || ...); });
  read_fields(j, path, p);
  ([&] {
    if (const Json* v = find_member(j, readers.key)) readers.read(*v, key_path(path, readers.key));
  }(), ...);
}
/// `key` is a nested object read by read_object into `out` (fields only).
template <class P>
auto object_key(std::string_view key, P& out) {
  return key_reader(key, [&out](const Json& v, const std::string& where) { read_object(v, where, out); });
}

}  // namespace sfrcdem::io

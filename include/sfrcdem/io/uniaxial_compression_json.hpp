#pragma once
// The compression test's parameters from JSON (config.test of examples/compression, calibrate and
// the static-strength source): the field table of lab::UniaxialCompressionParams plus its two
// members outside the table, read by the one reader (io/json_params.hpp: read_object).
#include <string>

#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/lab/uniaxial_compression_params.hpp"

namespace sfrcdem::io {

/// lab::UniaxialCompressionParams from object `j` at `path`: the numeric fields by their names,
/// "platen_contact" (the linear law's parameters, merged over the defaults') and "itz_group" (a
/// group name); absent keys keep `defaults`, unknown keys are refused, every error names
/// `path.key`; then the whole is validated.
inline lab::UniaxialCompressionParams uniaxial_params_from_json(const Json& j, const std::string& path,
                                                                lab::UniaxialCompressionParams defaults = {}) {
  lab::UniaxialCompressionParams p = std::move(defaults);
  read_object(j, path, p,
              key_reader("platen_contact",
                         [&p](const Json& v, const std::string& where) {
                           p.platen_contact = params_from_json<contact::LinearParams>(v, where, p.platen_contact);
                         }),
              key_reader("itz_group", [&p](const Json& v, const std::string& where) { p.itz_group = read_string(v, where); }));
  p.validate(path + ".");
  return p;
}

}  // namespace sfrcdem::io

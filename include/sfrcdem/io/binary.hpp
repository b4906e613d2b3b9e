#pragma once
// Raw binary I/O of plain data for checkpoints. A checkpoint is for resuming a run with the same
// build on the same kind of machine: values are written as their bytes (Eigen fixed-size
// vectors included, which hold exactly their coefficients), and the reader checks a signature of
// the type sizes so a file from another build is refused instead of misread.
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "sfrcdem/core/error.hpp"

namespace sfrcdem::io {

template <class T>
concept PlainData = std::is_standard_layout_v<T> && !std::is_pointer_v<T>;

class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& os) : os_(os) {}
  template <PlainData T>
  void value(const T& v) {
    os_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class V>
  void vector(const V& v) {
    using T = typename V::value_type;
    static_assert(PlainData<T>);
    value(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) os_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void string(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    os_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  bool ok() const { return static_cast<bool>(os_); }

 private:
  std::ostream& os_;
};

class BinaryReader {
 public:
  explicit BinaryReader(std::istream& is, std::string source) : is_(is), source_(std::move(source)) {}
  template <PlainData T>
  void value(T& v) {
    is_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!is_) fail("truncated");
  }
  template <class V>
  void vector(V& v) {
    using T = typename V::value_type;
    static_assert(PlainData<T>);
    std::uint64_t n = 0;
    value(n);
    if (n > (1ull << 40) / sizeof(T)) fail("corrupt length");
    v.resize(n);
    if (n) is_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!is_) fail("truncated");
  }
  void string(std::string& s) {
    std::uint64_t n = 0;
    value(n);
    if (n > (1u << 20)) fail("corrupt string");
    s.resize(n);
    is_.read(s.data(), static_cast<std::streamsize>(n));
    if (!is_) fail("truncated");
  }
  /// Reads a tag written with BinaryWriter::string and checks it.
  void expect(const std::string& tag) {
    std::string got;
    string(got);
    if (got != tag) fail("expected section '" + tag + "', found '" + got + "' (written by another build or type?)");
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw InputError("checkpoint " + source_ + ": " + why);
  }

 private:
  std::istream& is_;
  std::string source_;
};

}  // namespace sfrcdem::io

#pragma once
// A VTK XML time series of a running simulation, for ParaView (docs/measurements.md §4): at each
// chosen instant one PolyData file (.vtp, ASCII) per kind of object, and one collection file
// (.pvd) that lists every complete frame with its time.
//
//   <stem>_particles_<NNNN>.vtp  one vertex per particle: radius [m], velocity [m/s],
//                                displacement since the series' first frame [m], phase, body,
//                                fiber, broken_bonds (crack-log events that name the particle)
//   <stem>_contacts_<NNNN>.vtp   one line per particle–particle contact of every law, centre 1 to
//                                centre 2: normal_force [N] (f·n, compression positive),
//                                shear_force [N] (|f − (f·n)n|), force (f, 3 comps) [N], bonded,
//                                group, law; f is the spring force on piece 2 (ContactLaw::
//                                elastic_force, dashpots left out, as observe/mean_stress.hpp)
//   <stem>_cracks_<NNNN>.vtp     one 16-gon per crack-log event (the crack disc of radius R̄ in
//                                the plane through x_c normal to n): normal, radius [m], group,
//                                mode (BreakMode value), time [s]
//   <stem>_surfaces_<NNNN>.vtp   the caller's discs (walls, platens, bar ends) as 32-gons: normal,
//                                id (index in the list), radius [m]; FieldData "name" in id order
//   <stem>.pvd                   <DataSet timestep part file/> per file: part 0 particles,
//                                1 contacts, 2 cracks, 3 surfaces (written only when given)
//
// Every file also holds a FieldData "TimeValue" [s]. Numbers are written with the shortest text
// that reads back to the same double (std::to_chars), so positions and displacements round-trip
// exactly. A frame is built whole in memory and checked first (a non-finite position, velocity,
// radius or contact force throws a SimulationError naming the particle or contact); only then
// are its files written, each with write_file_atomically, and the .pvd last: a failed or
// interrupted frame leaves the previous frames and the .pvd as they were, and the .pvd always
// lists complete frames only. resume(t) takes over a series an earlier run left on disk.
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/json_params.hpp"
#include "sfrcdem/observe/crack_log.hpp"

namespace sfrcdem::io {

/// A flat round surface drawn in the series (a wall, a platen, a bar end).
struct VtkDisc {
  Vec3 centre = Vec3::Zero();  ///< [m]
  Vec3 normal = Vec3::UnitZ(); ///< any length > 0; written unit
  double radius = 0.0;         ///< [m]
  std::string name;
};

/// The kinds of file of a frame; the value is the .pvd `part`.
enum class VtkPart : int { particles = 0, contacts = 1, cracks = 2, surfaces = 3 };

namespace vtk_detail {

inline constexpr std::array<const char*, 4> kPartNames = {"particles", "contacts", "cracks", "surfaces"};
inline constexpr int kCrackSides = 16;    // vertices of a crack disc
inline constexpr int kSurfaceSides = 32;  // vertices of a surface disc

inline void put(std::string& s, double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  s += std::string_view(buffer, static_cast<std::size_t>(r.ptr - buffer));
}
inline void put(std::string& s, std::int64_t v) {
  char buffer[24];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  s += std::string_view(buffer, static_cast<std::size_t>(r.ptr - buffer));
}
inline std::string text(double v) {
  std::string s;
  put(s, v);
  return s;
}
inline bool finite(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

/// One DataArray in the making: values one tuple per line.
struct Array {
  std::string name;
  const char* type;  // "Float64", "Int32", "String"
  int components = 1;
  std::string values;
  std::size_t tuples = 0;

  void add(double v) { values += "          ", put(values, v), values += '\n', ++tuples; }
  void add(std::int64_t v) { values += "          ", put(values, v), values += '\n', ++tuples; }
  void add(const Vec3& v) {
    values += "          ";
    put(values, v.x()), values += ' ', put(values, v.y()), values += ' ', put(values, v.z()), values += '\n';
    ++tuples;
  }
  /// VTK's ASCII encoding of a string: its character codes, then 0.
  void add(std::string_view v) {
    values += "          ";
    for (const char c : v) put(values, static_cast<std::int64_t>(static_cast<unsigned char>(c))), values += ' ';
    values += "0\n";
    ++tuples;
  }
  /// `tag` "DataArray" (numbers) or "Array" (strings); field data states its tuple count.
  void xml(std::string& out, const char* tag, const char* indent, bool field = false) const {
    out += indent, out += '<', out += tag, out += " type=\"", out += type, out += "\" Name=\"", out += name, out += '"';
    if (components != 1) out += " NumberOfComponents=\"", put(out, static_cast<std::int64_t>(components)), out += '"';
    if (field) out += " NumberOfTuples=\"", put(out, static_cast<std::int64_t>(tuples)), out += '"';
    out += " format=\"ascii\">\n", out += values, out += indent, out += "</", out += tag, out += ">\n";
  }
};

/// One PolyData piece in the making: points, one kind of cell (Verts, Lines or Polys), cell
/// offsets, point and cell arrays.
struct Piece {
  const char* cells;  // "Verts", "Lines" or "Polys"
  Array points{"Points", "Float64", 3, {}, 0};
  Array connectivity{"connectivity", "Int64", 1, {}, 0};
  Array offsets{"offsets", "Int64", 1, {}, 0};
  std::deque<Array> point_data, cell_data, field_data;  // deque: references stay valid as arrays are added
  std::int64_t end = 0;  // connectivity entries so far

  explicit Piece(const char* kind) : cells(kind) {}
  std::int64_t add_point(const Vec3& x) {
    points.add(x);
    return static_cast<std::int64_t>(points.tuples) - 1;
  }
  /// A cell of the points [first, first + count).
  void add_cell(std::int64_t first, std::int64_t count) {
    connectivity.values += "          ";
    for (std::int64_t k = 0; k < count; ++k) {
      if (k) connectivity.values += ' ';
      put(connectivity.values, first + k);
    }
    connectivity.values += '\n';
    end += count;
    offsets.add(end);
  }
  Array& point_array(std::string name, const char* type, int components = 1) {
    return point_data.emplace_back(Array{std::move(name), type, components, {}, 0});
  }
  Array& cell_array(std::string name, const char* type, int components = 1) {
    return cell_data.emplace_back(Array{std::move(name), type, components, {}, 0});
  }
  std::string xml(double time) const {
    std::string o = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
    o += "  <PolyData>\n    <FieldData>\n";
    Array t{"TimeValue", "Float64", 1, {}, 0};
    t.add(time);
    t.xml(o, "DataArray", "      ", true);
    for (const Array& a : field_data) a.xml(o, std::string_view(a.type) == "String" ? "Array" : "DataArray", "      ", true);
    o += "    </FieldData>\n";
    const std::int64_t n_cells = static_cast<std::int64_t>(offsets.tuples);
    auto count = [&](const char* kind) { return std::string_view(cells) == kind ? n_cells : 0; };
    o += "    <Piece NumberOfPoints=\"", put(o, static_cast<std::int64_t>(points.tuples));
    o += "\" NumberOfVerts=\"", put(o, count("Verts")), o += "\" NumberOfLines=\"", put(o, count("Lines"));
    o += "\" NumberOfStrips=\"0\" NumberOfPolys=\"", put(o, count("Polys")), o += "\">\n";
    o += "      <PointData>\n";
    for (const Array& a : point_data) a.xml(o, "DataArray", "        ");
    o += "      </PointData>\n      <CellData>\n";
    for (const Array& a : cell_data) a.xml(o, "DataArray", "        ");
    o += "      </CellData>\n      <Points>\n";
    points.xml(o, "DataArray", "        ");
    o += "      </Points>\n      <", o += cells, o += ">\n";
    connectivity.xml(o, "DataArray", "        ");
    offsets.xml(o, "DataArray", "        ");
    o += "      </", o += cells, o += ">\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    return o;
  }
};

/// The polygon of `sides` vertices, radius r [m], centred on c in the plane normal to the unit
/// vector n, counter-clockwise about n (so VTK's polygon normal is +n).
inline void add_disc(Piece& piece, const Vec3& c, const Vec3& n, double r, int sides) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = n.cross(helper).normalized();
  const Vec3 v = n.cross(u);
  const std::int64_t first = static_cast<std::int64_t>(piece.points.tuples);
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * std::numbers::pi * k / sides;
    piece.add_point(c + r * (std::cos(a) * u + std::sin(a) * v));
  }
  piece.add_cell(first, sides);
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("VTK series: cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The value of attribute `name` in the XML element text `element` ("" if absent).
inline std::string attribute(std::string_view element, std::string_view name) {
  std::string key(1, ' ');
  key += name;
  key += "=\"";
  const std::size_t at = element.find(key);
  if (at == std::string_view::npos) return "";
  const std::size_t begin = at + key.size(), stop = element.find('"', begin);
  return stop == std::string_view::npos ? "" : std::string(element.substr(begin, stop - begin));
}

}  // namespace vtk_detail

class VtkSeries {
 public:
  /// One listed file of the series.
  struct Entry {
    double time = 0.0;  ///< [s]
    int part = 0;       ///< VtkPart value
    std::string file;   ///< name in the folder
  };

  /// A new series in `folder` (created if needed): frame 0 is the first write_frame; files of an
  /// earlier series with the same stem are overwritten as frames are written (see resume).
  explicit VtkSeries(std::filesystem::path folder, std::string stem = "frame")
      : folder_(std::move(folder)), stem_(std::move(stem)) {
    if (stem_.empty() || stem_.find_first_of("/\"<>&") != std::string::npos)
      throw InputError("VTK series: the stem must be a plain file name, got \"" + stem_ + "\"");
    std::error_code ec;
    std::filesystem::create_directories(folder_, ec);
    if (ec) throw SimulationError("VTK series: cannot create the folder " + folder_.string() + " (" + ec.message() + ")");
  }

  const std::filesystem::path& folder() const { return folder_; }
  std::filesystem::path pvd_path() const { return folder_ / (stem_ + ".pvd"); }
  /// The file of `part` of frame `frame` (whether written or not).
  std::filesystem::path frame_file(std::size_t frame, VtkPart part) const {
    return folder_ / file_name(frame, part);
  }
  /// Frames complete and listed in the .pvd.
  std::size_t frames() const { return frame_times_.size(); }
  const std::vector<double>& frame_times() const { return frame_times_; }
  const std::vector<Entry>& entries() const { return entries_; }

  /// Takes over the series on disk for a run resumed at `time_s` [s]: the frames its .pvd lists
  /// with a time below `time_s` are kept (their files are not touched), later ones are dropped
  /// from the .pvd and their numbers reused; displacements stay relative to the kept frame 0,
  /// whose positions are read back from its particle file. No .pvd: a fresh series. Returns
  /// the number of frames kept.
  std::size_t resume(double time_s) {
    require_finite("VTK series: resume time", time_s);
    entries_.clear(), frame_times_.clear(), reference_.clear();
    if (!std::filesystem::exists(pvd_path())) return 0;
    const std::string pvd = vtk_detail::read_text(pvd_path());
    std::vector<Entry> all;
    for (std::size_t at = pvd.find("<DataSet"); at != std::string::npos; at = pvd.find("<DataSet", at + 1)) {
      const std::size_t stop = pvd.find("/>", at);
      if (stop == std::string::npos) throw InputError("VTK series: " + pvd_path().string() + " is cut short");
      const std::string_view element(pvd.data() + at, stop - at);
      Entry e;
      const std::string t = vtk_detail::attribute(element, "timestep");
      const std::string part = vtk_detail::attribute(element, "part");
      e.file = vtk_detail::attribute(element, "file");
      const auto rt = std::from_chars(t.data(), t.data() + t.size(), e.time);
      const auto rp = std::from_chars(part.data(), part.data() + part.size(), e.part);
      if (rt.ec != std::errc() || rp.ec != std::errc() || e.file.empty() || e.part < 0 || e.part > 3)
        throw InputError("VTK series: " + pvd_path().string() + " has a DataSet without a valid timestep, part or file");
      all.push_back(std::move(e));
    }
    for (const Entry& e : all) {
      if (!(e.time < time_s)) continue;
      if (frame_times_.empty() || frame_times_.back() != e.time) {
        if (!frame_times_.empty() && !(e.time > frame_times_.back()))
          throw InputError("VTK series: " + pvd_path().string() + " lists times that do not increase");
        frame_times_.push_back(e.time);
      }
      entries_.push_back(e);
    }
    if (!frame_times_.empty()) read_reference(frame_file(0, VtkPart::particles));
    if (entries_.size() != all.size()) write_file_atomically(pvd_path(), pvd_text(entries_));
    return frames();
  }

  /// Writes frame frames() of `sim` at `time_s` [s] (> the previous frame's time):
  /// `fiber_of_particle` (empty, or one entry per particle, −1 outside fibres, e.g.
  /// Specimen::fiber) and the `surfaces` to draw. Nothing is written if anything is invalid.
  template <class Sim>
  void write_frame(const Sim& sim, double time_s, std::span<const std::int32_t> fiber_of_particle = {},
                   std::span<const VtkDisc> surfaces = {}) {
    using vtk_detail::Array;
    using vtk_detail::Piece;
    const core::ParticleStore& p = sim.particles();
    const std::size_t n = p.size(), frame = frames();
    const std::string where = " (VTK frame " + std::to_string(frame) + " at t = " + vtk_detail::text(time_s) +
                              " s; no file of the frame was written)";
    require_finite("VTK series: frame time", time_s);
    if (!frame_times_.empty() && !(time_s > frame_times_.back()))
      throw InputError("VTK series: frame time must be > the previous frame's " + vtk_detail::text(frame_times_.back()) +
                       " s, got " + vtk_detail::text(time_s));
    if (!fiber_of_particle.empty() && fiber_of_particle.size() != n)
      throw InputError("VTK series: fiber_of_particle has " + std::to_string(fiber_of_particle.size()) +
                       " entries for " + std::to_string(n) + " particles");
    for (std::size_t i = 0; i < n; ++i) {
      const char* bad = !vtk_detail::finite(p.position(i)) ? "position"
                        : !vtk_detail::finite(p.velocity(i)) ? "velocity"
                        : !std::isfinite(p.radius[i])         ? "radius"
                                                              : nullptr;
      if (bad) throw SimulationError(particle_context(i) + bad + " is not finite (NaN or Inf)" + where);
    }
    const bool first = reference_.empty() && frame == 0;
    if (!first && reference_.size() != n)
      throw SimulationError("VTK series: " + std::to_string(n) + " particles, but frame 0 had " +
                            std::to_string(reference_.size()) + where);

    // Broken bonds per particle, from the crack log.
    const auto& events = sim.cracks().events();
    std::vector<std::int32_t> broken(n, 0);
    for (const observe::CrackEvent& e : events) {
      if (e.particle1 < n) ++broken[e.particle1];
      if (e.particle2 < n) ++broken[e.particle2];
    }

    // 1. particles
    Piece particles("Verts");
    {
      Array& radius = particles.point_array("radius", "Float64");
      Array& velocity = particles.point_array("velocity", "Float64", 3);
      Array& displacement = particles.point_array("displacement", "Float64", 3);
      Array& phase = particles.point_array("phase", "Int32");
      Array& body = particles.point_array("body", "Int32");
      Array& fiber = particles.point_array("fiber", "Int32");
      Array& broken_bonds = particles.point_array("broken_bonds", "Int32");
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3 x = p.position(i);
        particles.add_cell(particles.add_point(x), 1);
        radius.add(p.radius[i]);
        velocity.add(p.velocity(i));
        displacement.add(first ? Vec3::Zero() : Vec3(x - reference_[i]));
        phase.add(static_cast<std::int64_t>(p.phase[i]));
        body.add(static_cast<std::int64_t>(p.body[i]));
        fiber.add(static_cast<std::int64_t>(fiber_of_particle.empty() ? -1 : fiber_of_particle[i]));
        broken_bonds.add(static_cast<std::int64_t>(broken[i]));
      }
    }

    // 2. contacts
    Piece contacts("Lines");
    {
      Array& normal_force = contacts.cell_array("normal_force", "Float64");
      Array& shear_force = contacts.cell_array("shear_force", "Float64");
      Array& force = contacts.cell_array("force", "Float64", 3);
      Array& bonded = contacts.cell_array("bonded", "Int32");
      Array& group = contacts.cell_array("group", "Int32");
      Array& law = contacts.cell_array("law", "Int32");
      std::int64_t law_index = 0;
      sim.visit_contact_lists([&]<class L>(const auto& list, const auto& params) {
        for (std::size_t c = 0; c < list.size(); ++c) {
          const std::size_t a = list.i[c], b = list.j[c];
          const Vec3 f = L::elastic_force(params[list.params[c]], list.state[c]).force;
          const Vec3 xa = p.position(a), xb = p.position(b);
          const Vec3 nv = (xb - xa).normalized();
          const double fn = f.dot(nv);
          const double fs = (f - fn * nv).norm();
          if (!vtk_detail::finite(f) || !std::isfinite(fn) || !std::isfinite(fs))
            throw SimulationError("contact " + std::to_string(c) + " of law " + std::string(L::name) + " (particles " +
                                  std::to_string(a) + " and " + std::to_string(b) + "): " +
                                  (vtk_detail::finite(f) ? "the normal (coincident centres)" : "the force") +
                                  " is not finite (NaN or Inf)" + where);
          const std::int64_t k = contacts.add_point(xa);
          contacts.add_point(xb);
          contacts.add_cell(k, 2);
          normal_force.add(fn);
          shear_force.add(fs);
          force.add(f);
          bool is_bonded = false;
          if constexpr (L::bonded) is_bonded = L::is_bonded(list.state[c]);
          bonded.add(static_cast<std::int64_t>(is_bonded ? 1 : 0));
          group.add(static_cast<std::int64_t>(list.group[c]));
          law.add(law_index);
        }
        ++law_index;
      });
    }

    // 3. cracks
    Piece cracks("Polys");
    {
      Array& normal = cracks.cell_array("normal", "Float64", 3);
      Array& radius = cracks.cell_array("radius", "Float64");
      Array& group = cracks.cell_array("group", "Int32");
      Array& mode = cracks.cell_array("mode", "Int32");
      Array& time = cracks.cell_array("time", "Float64");
      for (std::size_t k = 0; k < events.size(); ++k) {
        const observe::CrackEvent& e = events[k];
        const double length = e.normal.norm();
        if (!vtk_detail::finite(e.position) || !std::isfinite(e.radius) || !std::isfinite(e.time) ||
            !std::isfinite(length) || length == 0.0)
          throw SimulationError("crack " + std::to_string(k) + " (particles " + std::to_string(e.particle1) + " and " +
                                std::to_string(e.particle2) + "): position, normal, radius or time is not finite" + where);
        const Vec3 u = e.normal / length;
        vtk_detail::add_disc(cracks, e.position, u, e.radius, vtk_detail::kCrackSides);
        normal.add(u);
        radius.add(e.radius);
        group.add(static_cast<std::int64_t>(e.group));
        mode.add(static_cast<std::int64_t>(e.mode));
        time.add(e.time);
      }
    }

    // 4. surfaces
    Piece walls("Polys");
    if (!surfaces.empty()) {
      Array& normal = walls.cell_array("normal", "Float64", 3);
      Array& id = walls.cell_array("id", "Int32");
      Array& radius = walls.cell_array("radius", "Float64");
      Array& name = walls.field_data.emplace_back(Array{"name", "String", 1, {}, 0});
      for (std::size_t k = 0; k < surfaces.size(); ++k) {
        const VtkDisc& d = surfaces[k];
        const double length = d.normal.norm();
        if (!vtk_detail::finite(d.centre) || !std::isfinite(d.radius) || d.radius < 0 || !std::isfinite(length) ||
            length == 0.0)
          throw InputError("VTK series: surface " + std::to_string(k) + " (" + d.name +
                           "): centre, normal and radius must be finite, the normal non-zero, the radius >= 0" + where);
        const Vec3 u = d.normal / length;
        vtk_detail::add_disc(walls, d.centre, u, d.radius, vtk_detail::kSurfaceSides);
        normal.add(u);
        id.add(static_cast<std::int64_t>(k));
        radius.add(d.radius);
        name.add(std::string_view(d.name));
      }
    }

    // Every string built: now the files, the .pvd last.
    std::vector<std::pair<VtkPart, std::string>> files = {{VtkPart::particles, particles.xml(time_s)},
                                                          {VtkPart::contacts, contacts.xml(time_s)},
                                                          {VtkPart::cracks, cracks.xml(time_s)}};
    if (!surfaces.empty()) files.emplace_back(VtkPart::surfaces, walls.xml(time_s));
    std::vector<Entry> listed = entries_;
    for (const auto& [part, contents] : files) {
      write_file_atomically(frame_file(frame, part), contents);
      listed.push_back({time_s, static_cast<int>(part), file_name(frame, part)});
    }
    write_file_atomically(pvd_path(), pvd_text(listed));
    entries_ = std::move(listed);
    frame_times_.push_back(time_s);
    if (first) {
      reference_.resize(n);
      for (std::size_t i = 0; i < n; ++i) reference_[i] = p.position(i);
    }
  }

 private:
  std::string file_name(std::size_t frame, VtkPart part) const {
    std::string number = std::to_string(frame);
    if (number.size() < 4) number.insert(0, 4 - number.size(), '0');
    return stem_ + "_" + vtk_detail::kPartNames[static_cast<std::size_t>(part)] + "_" + number + ".vtp";
  }

  static std::string pvd_text(const std::vector<Entry>& entries) {
    std::string o = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                    "  <Collection>\n";
    for (const Entry& e : entries) {
      o += "    <DataSet timestep=\"", vtk_detail::put(o, e.time), o += "\" group=\"\" part=\"";
      vtk_detail::put(o, static_cast<std::int64_t>(e.part)), o += "\" file=\"", o += e.file, o += "\"/>\n";
    }
    return o + "  </Collection>\n</VTKFile>\n";
  }

  /// Positions of frame 0 from its particle file (written exactly by to_chars).
  void read_reference(const std::filesystem::path& file) {
    const std::string s = vtk_detail::read_text(file);
    auto fail = [&](const char* what) { throw InputError("VTK series: cannot resume from " + file.string() + ": " + what); };
    const std::size_t piece = s.find("<Piece ");
    if (piece == std::string::npos) fail("no Piece");
    const std::string count = vtk_detail::attribute(std::string_view(s).substr(piece, s.find('>', piece) - piece),
                                                    "NumberOfPoints");
    std::size_t n = 0;
    if (std::from_chars(count.data(), count.data() + count.size(), n).ec != std::errc()) fail("no NumberOfPoints");
    const std::size_t points = s.find("<Points>");
    const std::size_t begin = points == std::string::npos ? points : s.find('>', s.find("<DataArray", points));
    const std::size_t stop = begin == std::string::npos ? begin : s.find("</DataArray>", begin);
    if (stop == std::string::npos) fail("no Points");
    const char* at = s.data() + begin + 1;
    const char* end = s.data() + stop;
    std::vector<Vec3> x(n);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        while (at < end && std::isspace(static_cast<unsigned char>(*at))) ++at;
        const auto r = std::from_chars(at, end, x[i][k]);
        if (r.ec != std::errc()) fail("fewer point coordinates than NumberOfPoints");
        at = r.ptr;
      }
    reference_ = std::move(x);
  }

  std::filesystem::path folder_;
  std::string stem_;
  std::vector<Entry> entries_;      // what the .pvd lists
  std::vector<double> frame_times_; // [s], one per frame
  std::vector<Vec3> reference_;     // positions at frame 0 [m]
};

/// When a test writes its frames: at chosen values of a measure that grows through the test
/// (the axial strain), and at its end. The JSON form is {"strains": [ascending values], "end":
/// true|false}; both keys optional, no key = no frame.
class FrameSchedule {
 public:
  FrameSchedule() = default;
  FrameSchedule(std::vector<double> strains, bool at_end) : targets_(std::move(strains)), at_end_(at_end) {}

  /// A frame is due when `value` has reached the next target; every target it passed is used up.
  bool due(double value) {
    bool d = false;
    while (next_ < targets_.size() && value >= targets_[next_]) ++next_, d = true;
    return d;
  }
  /// Uses up the targets a resumed run has already passed (their frames are on disk).
  void skip_to(double value) { (void)due(value); }
  bool at_end() const { return at_end_; }
  bool empty() const { return targets_.empty() && !at_end_; }

 private:
  std::vector<double> targets_;
  std::size_t next_ = 0;
  bool at_end_ = false;
};

/// The schedule of object `j` at `path` (e.g. "config.vtk"); errors name the JSON path.
inline FrameSchedule frame_schedule_from_json(const Json& j, const std::string& path) {
  require_keys(j, path, {"strains", "end"});
  std::vector<double> strains;
  if (const Json* a = find_member(j, "strains")) {
    const std::string list = path + ".strains";
    read_array(*a, list, "an array of numbers", [&](const Json& e, const std::string& at) {
      const double v = read_number(e, at);
      if (!std::isfinite(v) || v < 0) throw InputError(at + " must be finite and >= 0 (got " + std::to_string(v) + ")");
      if (!strains.empty() && !(v > strains.back()))
        throw InputError(at + " must be above " + index_path(list, strains.size() - 1));
      strains.push_back(v);
    });
  }
  bool at_end = false;
  if (const Json* e = find_member(j, "end")) at_end = read_bool(*e, path + ".end");
  return {std::move(strains), at_end};
}

/// A test's VTK frames: a FrameSchedule over a VtkSeries in `folder` (no series when the
/// schedule is empty), for a run that may be resumed. The caller says what to draw at each
/// frame; one instant never gets two frames (a scheduled strain met at the end, say).
class ScheduledFrames {
 public:
  ScheduledFrames(FrameSchedule schedule, const std::filesystem::path& folder, std::string stem)
      : schedule_(std::move(schedule)) {
    if (!schedule_.empty()) series_.emplace(folder, std::move(stem));
  }
  /// A resumed run at `time_s` and measure `value`: the frames written before that instant are
  /// kept, and the targets already passed are used up.
  void resume(double time_s, double value) {
    if (!series_) return;
    series_->resume(std::nextafter(time_s, std::numeric_limits<double>::infinity()));
    schedule_.skip_to(value);
  }
  /// Whether a frame is due at measure `value` (FrameSchedule::due), or at the end.
  bool due(double value) { return series_ && schedule_.due(value); }
  bool at_end() const { return series_ && schedule_.at_end(); }
  /// Frame of `sim` at its time, unless this instant has its frame already.
  template <class Sim>
  void write(const Sim& sim, std::span<const std::int32_t> fiber_of_particle, std::span<const VtkDisc> surfaces) {
    if (series_->frames() > 0 && !(sim.time() > series_->frame_times().back())) return;
    series_->write_frame(sim, sim.time(), fiber_of_particle, surfaces);
  }

 private:
  FrameSchedule schedule_;
  std::optional<VtkSeries> series_;
};

}  // namespace sfrcdem::io

// sfrcdem_bench: the peer-comparison workloads of docs/peers.md, timed the way the peers were
// (stepping loop only, after untimed warm-up steps; peak resident set size from the kernel).
//
//   sfrcdem_bench [--workload NAME] [--n N] [--steps S] [--threads T] [--json FILE]
//                 [--seed K] [--warmup W] [--skin METRES] [--no-split] [--heap-columns] [--quiet]
//
// Workloads are entries of a table (name → default step count, run function); add one by
// writing a run function that fills a Report and listing it in workloads(). Implemented:
//   granular_settle     (W1)
//   bonded_compression  (W2)
//   dense_frictional    (W3)
//   sfrc_shpb           (W4; --specimen FILE, a saved study-size specimen; --config FILE, default
//                        examples/configs/shpb_study_37x75.json)
//   neighbor_rebuild    (--specimen FILE: the specimen's neighbour list rebuilt --steps times)
//
// Each run prints a human-readable summary and writes the same figures to FILE as JSON
// (written to FILE.tmp first, then renamed, so a reader never sees half a file).
// Exit codes: 0 success, 1 the run failed (engine error, file not writable), 2 bad command line.
#include <sfrcdem/boundary/gravity.hpp>
#include <sfrcdem/boundary/wall.hpp>
#include <sfrcdem/contact/linear.hpp>
#include <sfrcdem/contact/linear_parallel_bond.hpp>
#include <sfrcdem/core/group_table.hpp>
#include <sfrcdem/core/particle_store.hpp>
#include <sfrcdem/detail/simd.hpp>
#include <sfrcdem/integrator/velocity_verlet.hpp>
#include <sfrcdem/io/shpb_config_json.hpp>
#include <sfrcdem/shpb/specimen_test.hpp>
#include <sfrcdem/simulation.hpp>
#include <sfrcdem/specimen/specimen.hpp>
#include <sfrcdem/version.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <malloc.h>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using sfrcdem::Vec3;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// ---- command line ---------------------------------------------------------------------------

/// A command-line problem: reported on one line, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string workload = "granular_settle";
  std::size_t n = 20000;
  std::optional<std::size_t> steps;  ///< default: the workload's (docs/peers.md)
  std::size_t threads = 1;
  std::string json = "results.json";
  std::uint64_t seed = 1;
  std::size_t warmup = 10;
  std::optional<double> skin;  ///< Verlet skin [m]; default: the workload's
  bool split = true;           ///< run the instrumented pass for the time split
  bool quiet = false;
  bool heap_columns = false;   ///< diagnostic: large blocks from the heap, never mmap
  std::string specimen;        ///< W4: the saved specimen (specimen.json of build_specimen)
  std::string config = SFRCDEM_W4_CONFIG;  ///< W4: the SHPB config (the shpb program's form)
  std::size_t baseline_rss = 0;  ///< VmRSS at program start [B] (not a flag)
};

constexpr const char* kUsage =
    "usage: sfrcdem_bench [--workload NAME] [--n N] [--steps S] [--threads T] [--json FILE]\n"
    "                     [--seed K] [--warmup W] [--skin METRES] [--no-split] [--heap-columns] [--quiet]\n"
    "                     [--specimen FILE] [--config FILE (sfrc_shpb)]\n";

template <class T>
T parse_unsigned(std::string_view flag, std::string_view text, T min_value) {
  T v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc{} || end != text.data() + text.size() || text.empty())
    throw UsageError("bad value for " + std::string(flag) + ": '" + std::string(text) + "' (expected an integer)");
  if (v < min_value)
    throw UsageError("bad value for " + std::string(flag) + ": " + std::string(text) + " (must be >= " +
                     std::to_string(min_value) + ")");
  return v;
}

double parse_positive_double(std::string_view flag, std::string_view text) {
  std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || !(v > 0))
    throw UsageError("bad value for " + std::string(flag) + ": '" + s + "' (expected a number > 0)");
  return v;
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string_view flag = argv[k];
    if (flag == "--help" || flag == "-h") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (flag == "--no-split") { o.split = false; continue; }
    if (flag == "--quiet") { o.quiet = true; continue; }
    if (flag == "--heap-columns") { o.heap_columns = true; continue; }
    static const std::vector<std::string_view> valued = {"--workload", "--n", "--steps", "--threads", "--json",
                                                         "--seed", "--warmup", "--skin", "--specimen", "--config"};
    if (std::find(valued.begin(), valued.end(), flag) == valued.end())
      throw UsageError("unknown option '" + std::string(flag) + "'");
    if (k + 1 >= argc) throw UsageError("option " + std::string(flag) + " needs a value");
    const std::string_view value = argv[++k];
    if (flag == "--workload") o.workload = value;
    else if (flag == "--n") o.n = parse_unsigned<std::size_t>(flag, value, 1);
    else if (flag == "--steps") o.steps = parse_unsigned<std::size_t>(flag, value, 1);
    else if (flag == "--threads") o.threads = parse_unsigned<std::size_t>(flag, value, 1);
    else if (flag == "--json") {
      if (value.empty()) throw UsageError("bad value for --json: empty file name");
      o.json = value;
    } else if (flag == "--seed") o.seed = parse_unsigned<std::uint64_t>(flag, value, 0);
    else if (flag == "--warmup") o.warmup = parse_unsigned<std::size_t>(flag, value, 0);
    else if (flag == "--skin") o.skin = parse_positive_double(flag, value);
    else if (flag == "--specimen") o.specimen = value;
    else if (flag == "--config") o.config = value;
  }
  return o;
}

// ---- report: an ordered JSON object, also printed for humans ---------------------------------

class Report {
 public:
  struct Entry;
  using Value = std::variant<double, std::int64_t, std::string, bool, std::vector<Entry>>;
  struct Entry {
    std::string key;
    Value value;
    std::string unit;  ///< for the human-readable print only
  };

  void add(std::string key, double v, std::string unit = "") { entries_.push_back({std::move(key), v, std::move(unit)}); }
  void add(std::string key, std::size_t v, std::string unit = "") {
    entries_.push_back({std::move(key), static_cast<std::int64_t>(v), std::move(unit)});
  }
  void add(std::string key, std::string v) { entries_.push_back({std::move(key), std::move(v), ""}); }
  void add(std::string key, const char* v) { add(std::move(key), std::string(v)); }
  void add(std::string key, bool v) { entries_.push_back({std::move(key), v, ""}); }
  void add(std::string key, const Report& sub) { entries_.push_back({std::move(key), sub.entries_, ""}); }

  std::string json() const {
    std::ostringstream out;
    write_json(out, entries_, 0);
    out << '\n';
    return out.str();
  }
  void print(std::ostream& out) const { print_entries(out, entries_, 0); }

 private:
  static std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    char b[40];
    std::snprintf(b, sizeof b, "%.10g", v);
    return b;
  }
  static std::string quoted(const std::string& s) {
    std::string r = "\"";
    for (const char c : s) {
      if (c == '"' || c == '\\') r += '\\', r += c;
      else if (c == '\n') r += "\\n";
      else if (static_cast<unsigned char>(c) < 0x20) {
        char b[8];
        std::snprintf(b, sizeof b, "\\u%04x", c);
        r += b;
      } else r += c;
    }
    return r + "\"";
  }
  static void write_json(std::ostream& out, const std::vector<Entry>& entries, int depth) {
    const std::string pad(2 * (depth + 1), ' ');
    out << "{\n";
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const Entry& e = entries[k];
      out << pad << quoted(e.key) << ": ";
      std::visit([&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) out << number(v);
        else if constexpr (std::is_same_v<T, std::int64_t>) out << v;
        else if constexpr (std::is_same_v<T, std::string>) out << quoted(v);
        else if constexpr (std::is_same_v<T, bool>) out << (v ? "true" : "false");
        else write_json(out, v, depth + 1);
      }, e.value);
      out << (k + 1 < entries.size() ? ",\n" : "\n");
    }
    out << std::string(2 * depth, ' ') << "}";
  }
  static void print_entries(std::ostream& out, const std::vector<Entry>& entries, int depth) {
    const std::string pad(2 * depth, ' ');
    for (const Entry& e : entries) {
      out << pad << e.key << ':';
      std::visit([&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::vector<Entry>>) {
          out << '\n';
          print_entries(out, v, depth + 1);
        } else {
          out << ' ';
          if constexpr (std::is_same_v<T, double>) {
            char b[40];
            std::snprintf(b, sizeof b, "%.4g", v);
            out << b;
          } else if constexpr (std::is_same_v<T, bool>) out << (v ? "true" : "false");
          else out << v;
          if (!e.unit.empty()) out << ' ' << e.unit;
          out << '\n';
        }
      }, e.value);
    }
  }

  std::vector<Entry> entries_;
};

/// Writes `text` to `path` atomically: `path`.tmp first, then rename.
void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot open " + tmp + " for writing");
    f << text;
    f.flush();
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path);
  }
}

// ---- process facts --------------------------------------------------------------------------

/// A "VmXXX:  1234 kB" line of /proc/self/status, in bytes (0 if unavailable).
std::size_t proc_status_bytes(std::string_view key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.compare(0, key.size(), key) == 0 && line.size() > key.size() && line[key.size()] == ':') {
      std::istringstream in(line.substr(key.size() + 1));
      std::size_t kb = 0;
      in >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

Report build_info() {
  Report b;
  b.add("sfrcdem_version", sfrcdem::version_string);
  b.add("compiler", std::string("GCC-compatible ") + __VERSION__);
#ifdef NDEBUG
  b.add("ndebug", true);
#else
  b.add("ndebug", false);
#endif
#if defined(__AVX512F__)
  b.add("isa", "avx512f");
#elif defined(__AVX2__)
  b.add("isa", "avx2");
#elif defined(__AVX__)
  b.add("isa", "avx");
#else
  b.add("isa", "sse2");
#endif
  b.add("simd_batch_doubles", sfrcdem::detail::kBatchSize);
  return b;
}

// ---- what every workload reports ------------------------------------------------------------

/// The figures of a run that every workload reports (common_report).
struct RunFigures {
  const char* workload = "";
  std::size_t steps = 0;           ///< timed steps
  double loop_s = 0.0;             ///< the timed stepping loop [s]
  double setup_s = 0.0;            ///< scene and simulation set-up [s]
  std::optional<double> warmup_s;  ///< the untimed warm-up steps [s], reported when measured
  std::size_t peak_rss = 0;        ///< VmHWM after the timed loop [B]
  bool marginal_rss = false;       ///< also report the start-up RSS and the peak above it
  std::size_t bytes = 0;           ///< Simulation::bytes() [B]
  double final_kinetic_energy = 0.0;  ///< [J]
};

/// The opening of a workload's report: run, throughput, time, memory and final energy, in one
/// order for all workloads; each adds its own figures after these.
Report common_report(const Options& o, const RunFigures& f) {
  const double n = static_cast<double>(o.n);
  Report r;
  r.add("workload", f.workload);
  r.add("n", o.n);
  r.add("steps", f.steps);
  r.add("warmup_steps", o.warmup);
  r.add("threads", o.threads);
  r.add("threads_used", static_cast<std::size_t>(sfrcdem::core::threads_used(static_cast<int>(o.threads))));
  r.add("particle_steps_per_s", n * static_cast<double>(f.steps) / f.loop_s, "particle-steps/s");
  r.add("loop_s", f.loop_s, "s");
  r.add("setup_s", f.setup_s, "s");
  if (f.warmup_s) r.add("warmup_s", *f.warmup_s, "s");
  r.add("peak_rss_bytes", f.peak_rss, "B");
  r.add("peak_rss_bytes_per_particle", static_cast<double>(f.peak_rss) / n, "B");
  if (f.marginal_rss) {
    r.add("baseline_rss_bytes", o.baseline_rss, "B");
    r.add("peak_rss_marginal_bytes_per_particle",
          static_cast<double>(f.peak_rss > o.baseline_rss ? f.peak_rss - o.baseline_rss : 0) / n, "B");
  }
  r.add("bytes", f.bytes, "B");
  r.add("bytes_per_particle", static_cast<double>(f.bytes) / n, "B");
  r.add("final_kinetic_energy_j", f.final_kinetic_energy, "J");
  return r;
}

/// The opening of a workload's config: its lattice and whether it is one of docs/peers.md's.
template <class Lattice>
Report lattice_config(const Lattice& lat) {
  Report cfg;
  cfg.add("lattice", std::to_string(lat.nx) + "x" + std::to_string(lat.ny) + "x" + std::to_string(lat.nz));
  cfg.add("lattice_from_peers", lat.peer);
  return cfg;
}

/// The engine's own time split (SimulationOptions::time_phases, observe/phase_times.hpp) of the
/// timed loop: seconds and share of the loop per phase, and the force kernel per law.
template <class Sim>
Report phase_report(const Sim& sim, double loop_s) {
  const sfrcdem::observe::PhaseTimes& t = sim.phase_times();
  Report r;
  r.add("source", "engine phase clock (SimulationOptions::time_phases)");
  r.add("steps", static_cast<std::size_t>(t.steps));
  for (std::size_t k = 0; k < t.seconds.size(); ++k) {
    Report phase;
    phase.add("s", t.seconds[k], "s");
    phase.add("share_of_loop", t.seconds[k] / loop_s);
    r.add(std::string(sfrcdem::observe::PhaseTimes::names[k]), phase);
  }
  Report laws;
  for (std::size_t l = 0; l < t.law_names.size(); ++l) laws.add(t.law_names[l], t.law_seconds[l], "s");
  r.add("forces_by_law", laws);
  r.add("sum_of_phases_s", t.total(), "s");
  r.add("loop_s", loop_s, "s");
  return r;
}

/// The timed stepping loop of W2 and W3 [s], with the engine's phase clock on unless --no-split.
template <class Sim>
double timed_steps(Sim& sim, const Options& o, std::size_t steps, double dt) {
  sim.options().time_phases = o.split;
  sim.reset_phase_times();
  const auto t0 = Clock::now();
  for (std::size_t s = 0; s < steps; ++s) sim.step(dt);
  return seconds_between(t0, Clock::now());
}

/// The z forces on the two platens (boundaries 0 and 1), the figure compared across codes.
template <class Sim>
void add_platen_forces(Report& r, const Sim& sim) {
  r.add("bottom_platen_force_n", sim.template boundary<0>().force().z(), "N");
  r.add("top_platen_force_n", sim.template boundary<1>().force().z(), "N");
}

// ---- deterministic random numbers -----------------------------------------------------------

/// u in [0, 1) from the top 53 bits of one mt19937_64 draw: u = (r >> 11)·2⁻⁵³. Written out
/// (not std::uniform_real_distribution) so the scene is the same with every standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double uniform(std::mt19937_64& rng, double a, double b) { return a + (b - a) * uniform01(rng); }

// ---- instrumentation for the time split -----------------------------------------------------
//
// Simulation::step() runs, in order: integrator.pre_force → neighbour check (+ rebuild) →
// clear forces → detect new contacts → law force loops → boundaries in declaration order →
// integrator.post_force. Wrapping the integrator and inserting probe boundaries (which do
// nothing but read the clock) between the real boundaries timestamps each stage of every step
// without touching the engine.

struct Timeline {
  enum Mark { pre_begin, pre_end, walls_begin, walls_end, gravity_end, post_begin, post_end, mark_count };
  std::array<Clock::time_point, mark_count> t{};
  void stamp(Mark m) { t[m] = Clock::now(); }
};

template <class Inner>
class TimedIntegrator {
 public:
  static constexpr bool synchronized_velocities = Inner::synchronized_velocities;
  static constexpr bool clears_forces = Inner::clears_forces;
  static constexpr const char* name = Inner::name;
  TimedIntegrator(Inner inner, Timeline* timeline) : inner_(std::move(inner)), timeline_(timeline) {}
  void set_threads(int n) { inner_.set_threads(n); }
  void pre_force(sfrcdem::core::ParticleStore& p, double dt) {
    timeline_->stamp(Timeline::pre_begin);
    inner_.pre_force(p, dt);
    timeline_->stamp(Timeline::pre_end);
  }
  void post_force(sfrcdem::core::ParticleStore& p, double dt) {
    timeline_->stamp(Timeline::post_begin);
    inner_.post_force(p, dt);
    timeline_->stamp(Timeline::post_end);
  }
  double dissipated_energy() const { return inner_.dissipated_energy(); }
  double constraint_work() const { return inner_.constraint_work(); }

  // The other hooks of sfrcdem::Integrator, forwarded so that the instrumented simulation
  // takes exactly the code paths of the plain one.
  double max_speed_squared() const { return inner_.max_speed_squared(); }
  void start(sfrcdem::core::ParticleStore& p, double dt) { inner_.start(p, dt); }
  template <class Writer>
  void save(Writer& w) const { inner_.save(w); }
  template <class Reader>
  void load(Reader& r) { inner_.load(r); }
  const Inner& inner() const { return inner_; }

 private:
  Inner inner_;
  Timeline* timeline_;
};

template <Timeline::Mark M>
class Probe {
 public:
  static constexpr bool is_body_force = false;
  static constexpr bool has_contacts = false;
  explicit Probe(Timeline* timeline) : timeline_(timeline) {}
  void apply(sfrcdem::core::ParticleStore&, double, double) { timeline_->stamp(M); }
  double work() const { return 0.0; }
  // A probe only stamps the clock: the other sfrcdem::Boundary hooks do nothing.
  void set_threads(int) {}
  void prime(sfrcdem::core::ParticleStore&, double) {}
  void on_neighbor_rebuild(const sfrcdem::core::ParticleStore&, double) {}
  void add_stiffness(const sfrcdem::core::ParticleStore&, std::vector<double>&, std::vector<double>&) const {}
  template <class Writer>
  void save(Writer&) const {}
  template <class Reader>
  void load(Reader&) {}
  std::size_t bytes() const { return 0; }

 private:
  Timeline* timeline_;
};

// ---- W1 granular settle ---------------------------------------------------------------------

namespace w1 {

using sfrcdem::contact::Linear;
using Wall = sfrcdem::boundary::PlaneWall<Linear>;
using sfrcdem::boundary::Gravity;
using Integ = sfrcdem::integrator::VelocityVerlet;
using Laws = sfrcdem::ContactLaws<Linear>;

constexpr double kRadius = 1e-3;          // R [m]
constexpr double kDensity = 2500.0;       // ρ [kg/m³]
constexpr double kSpacing = 2.05e-3;      // s [m]
constexpr double kJitter = 0.01e-3;       // ± [m], per component
constexpr double kSpeed = 0.2;            // ± [m/s], per component
constexpr double kKn = 1e5;               // [N/m]
constexpr double kKs = 2.0 / 7.0 * kKn;   // [N/m]
constexpr double kDashpot = 0.3118;       // c [N·s/m], restitution 0.5 at m_eff = m/2
constexpr double kFriction = 0.5;
constexpr double kDt = 1e-6;              // [s]
constexpr double kDefaultSkin = 0.3e-3;   // [m] (0.3·R); fastest in the sweep of bench/RESULTS.md

using Plain = sfrcdem::Simulation<Laws, Integ, Wall, Wall, Wall, Wall, Wall, Wall, Gravity>;
using Instrumented =
    sfrcdem::Simulation<Laws, TimedIntegrator<Integ>, Probe<Timeline::walls_begin>, Wall, Wall, Wall, Wall, Wall,
                        Wall, Probe<Timeline::walls_end>, Gravity, Probe<Timeline::gravity_end>>;

struct Lattice {
  std::size_t nx, ny, nz;
  bool peer;  ///< one of docs/peers.md's lattices
};

/// docs/peers.md's lattices for N = 20,000 and 100,000; otherwise nx = ny = round(∛(N/1.28)) (the
/// aspect of the 20,000 lattice), nz = ⌈N/(nx·ny)⌉, filled in x-fastest order to exactly N
/// (the top layer may be partly filled).
Lattice lattice_for(std::size_t n) {
  if (n == 20000) return {25, 25, 32, true};
  if (n == 100000) return {50, 50, 40, true};
  const std::size_t nx = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(std::cbrt(n / 1.28))));
  const std::size_t nz = (n + nx * nx - 1) / (nx * nx);
  return {nx, nx, nz, false};
}

std::size_t default_steps(std::size_t n) { return n == 100000 ? 1000 : 2000; }

double ball_mass() { return kDensity * 4.0 / 3.0 * std::numbers::pi * kRadius * kRadius * kRadius; }

/// β = c/(2√(m_c·k)) with m_c = m/2 (two equal balls): the peers' c on ball–ball contacts.
sfrcdem::contact::LinearParams contact_params() {
  const double m_eff = 0.5 * ball_mass();
  sfrcdem::contact::LinearParams p;
  p.normal_stiffness = kKn;
  p.shear_stiffness = kKs;
  p.friction = kFriction;
  p.normal_damping_ratio = kDashpot / (2.0 * std::sqrt(m_eff * kKn));
  p.shear_damping_ratio = kDashpot / (2.0 * std::sqrt(m_eff * kKs));
  return p;
}

sfrcdem::core::ParticleStore make_particles(std::size_t n, const Lattice& lat, std::uint64_t seed) {
  sfrcdem::core::ParticleStore store;
  store.reserve(n);
  std::mt19937_64 rng(seed);
  sfrcdem::core::BallSpec b;
  b.radius = kRadius;
  b.density = kDensity;
  for (std::size_t k = 0; k < lat.nz; ++k)
    for (std::size_t j = 0; j < lat.ny; ++j)
      for (std::size_t i = 0; i < lat.nx; ++i) {
        if (store.size() == n) return store;
        // Per ball: jitter x, y, z, then velocity x, y, z.
        Vec3 jitter, v;
        for (int c = 0; c < 3; ++c) jitter[c] = uniform(rng, -kJitter, kJitter);
        for (int c = 0; c < 3; ++c) v[c] = uniform(rng, -kSpeed, kSpeed);
        b.position = Vec3((i + 0.5) * kSpacing, (j + 0.5) * kSpacing, (k + 0.5) * kSpacing) + jitter;
        b.velocity = v;
        store.add_ball(b);
      }
  return store;
}

std::array<Wall, 6> make_walls(const Lattice& lat, const sfrcdem::contact::LinearParams& p) {
  const double lx = lat.nx * kSpacing, ly = lat.ny * kSpacing, lz = lat.nz * kSpacing;
  using sfrcdem::boundary::Plane;
  return {Wall(Plane{Vec3(0, 0, 0), Vec3(1, 0, 0)}, p, "x_min"), Wall(Plane{Vec3(lx, 0, 0), Vec3(-1, 0, 0)}, p, "x_max"),
          Wall(Plane{Vec3(0, 0, 0), Vec3(0, 1, 0)}, p, "y_min"), Wall(Plane{Vec3(0, ly, 0), Vec3(0, -1, 0)}, p, "y_max"),
          Wall(Plane{Vec3(0, 0, 0), Vec3(0, 0, 1)}, p, "z_min"), Wall(Plane{Vec3(0, 0, lz), Vec3(0, 0, -1)}, p, "z_max")};
}

sfrcdem::core::GroupTable<Linear> make_groups(const sfrcdem::contact::LinearParams& p) {
  sfrcdem::core::GroupTable<Linear> table({"ball"});
  table.set_unbonded<Linear>(0, 0, p);
  return table;
}

/// The time split from one instrumented pass over the same scene and step count.
Report time_split(const Options& o, const Lattice& lat, std::size_t steps, double skin, double plain_loop_s) {
  const auto params = contact_params();
  Timeline tl;
  auto walls = make_walls(lat, params);
  Instrumented sim(make_particles(o.n, lat, o.seed), make_groups(params), TimedIntegrator<Integ>(Integ{}, &tl),
                   Probe<Timeline::walls_begin>(&tl), walls[0], walls[1], walls[2], walls[3], walls[4], walls[5],
                   Probe<Timeline::walls_end>(&tl), Gravity(Vec3(0, 0, -9.81)), Probe<Timeline::gravity_end>(&tl));
  sim.options().skin = skin;
  sim.options().threads = static_cast<int>(o.threads);
  double drift_bound = 0;  // mirror of the engine's bound on the drift since the last build
  for (std::size_t s = 0; s < o.warmup; ++s) {
    const std::size_t builds = sim.neighbors().builds();
    sim.step(kDt);
    drift_bound = sim.neighbors().builds() != builds ? 0.0
                                                    : drift_bound + std::sqrt(sim.integrator().max_speed_squared()) * kDt;
  }

  // Stage sums over the window. The middle stage (list staleness check, rebuild, force clear
  // if the integrator does not fuse it, new-contact detection, law force loops) is split
  // afterwards: the staleness check is re-timed on its own on the steps where the engine ran
  // it (its rule, simulation.hpp list_is_stale: an exact check only once the accumulated
  // max|v|·dt since the last build exceeds skin/2, or every step without that bound); steps
  // with a rebuild are charged their excess over the mean of the steps without; a force
  // clear of the same size is timed on its own when the engine does it as a separate pass.
  constexpr bool has_speed_bound = true;  // every sfrcdem::Integrator reports max_speed_squared
  constexpr bool separate_clear = !TimedIntegrator<Integ>::clears_forces;
  double integration = 0, middle = 0, walls_s = 0, gravity = 0, rest = 0, check = 0, clear = 0;
  double quiet_net = 0, rebuild_net = 0, bookkeeping = 0;
  std::size_t quiet_steps = 0, rebuild_steps = 0, check_steps = 0;
  double ball_contact_sum = 0, wall_contact_sum = 0;
  // Six separate columns, allocated like the store's (so placed like them, see main()).
  std::array<sfrcdem::core::Column, 6> scratch;
  if (separate_clear)
    for (auto& c : scratch) c.assign(sim.particles().padded_size(), 1.0);
  const auto start = Clock::now();
  for (std::size_t s = 0; s < steps; ++s) {
    const std::size_t builds = sim.neighbors().builds();
    const auto t0 = Clock::now();
    sim.step(kDt);
    const auto t1 = Clock::now();
    const auto& t = tl.t;
    integration += seconds_between(t[Timeline::pre_begin], t[Timeline::pre_end]) +
                   seconds_between(t[Timeline::post_begin], t[Timeline::post_end]);
    const double mid = seconds_between(t[Timeline::pre_end], t[Timeline::walls_begin]);
    walls_s += seconds_between(t[Timeline::walls_begin], t[Timeline::walls_end]);
    gravity += seconds_between(t[Timeline::walls_end], t[Timeline::gravity_end]);
    rest += seconds_between(t0, t[Timeline::pre_begin]) + seconds_between(t[Timeline::gravity_end], t[Timeline::post_begin]) +
            seconds_between(t[Timeline::post_end], t1);
    const bool rebuilt = sim.neighbors().builds() != builds;
    bool checked = true;
    if constexpr (has_speed_bound) {
      drift_bound += std::sqrt(sim.integrator().max_speed_squared()) * kDt;
      checked = drift_bound > 0.5 * sim.neighbors().skin();
      if (rebuilt) drift_bound = 0.0;
    }
    const auto c0 = Clock::now();
    if (checked) {
      volatile bool stale = sim.neighbors().needs_rebuild(sim.particles(), static_cast<int>(o.threads));
      (void)stale;
    }
    const auto c1 = Clock::now();
    if (separate_clear)
      for (auto& c : scratch) std::fill(c.begin(), c.end(), 0.0);
    const auto c2 = Clock::now();
    // Contacts alive after the step (bookkeeping for the report, not part of any stage).
    ball_contact_sum += static_cast<double>(sim.contact_count());
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((wall_contact_sum += static_cast<double>(sim.template boundary<I + 1>().contact_count())), ...);
    }(std::make_index_sequence<6>{});
    const auto c3 = Clock::now();
    const double check_s = checked ? seconds_between(c0, c1) : 0.0;
    const double clear_s = seconds_between(c1, c2);
    check += check_s, clear += clear_s, bookkeeping += seconds_between(c0, c3);
    check_steps += checked ? 1 : 0;
    middle += mid;
    if (rebuilt) rebuild_net += mid - check_s - clear_s, ++rebuild_steps;
    else quiet_net += mid - check_s - clear_s, ++quiet_steps;
  }
  const double total = seconds_between(start, Clock::now()) - bookkeeping;
  const double mean_quiet = quiet_steps ? quiet_net / static_cast<double>(quiet_steps) : 0.0;
  const double rebuild = std::max(0.0, rebuild_net - mean_quiet * static_cast<double>(rebuild_steps));
  const double contacts = std::max(0.0, middle - rebuild - check - clear);
  const double neighbor = rebuild + check;

  Report r;
  r.add("method",
        "instrumented pass: same scene and steps, integrator wrapped and clock probes inserted between the "
        "boundaries; neighbour rebuild = excess of rebuild steps over the mean step; the list staleness check "
        "re-timed on its own on the steps where the engine runs it, and a separate force clear likewise");
  r.add("instrumented_loop_s", total, "s");
  r.add("plain_loop_s", plain_loop_s, "s");
  r.add("rebuild_steps", rebuild_steps);
  r.add("staleness_check_steps", check_steps);
  r.add("forces_cleared_in_integrator", !separate_clear);
  r.add("mean_ball_contacts_per_particle", ball_contact_sum / static_cast<double>(steps * o.n));
  r.add("mean_wall_contacts_per_particle", wall_contact_sum / static_cast<double>(steps * o.n));
  auto part = [&](const std::string& key, double v) {
    r.add(key + "_s", v, "s");
    r.add(key + "_fraction", total > 0 ? v / total : 0.0);
  };
  part("neighbor_search", neighbor);
  part("neighbor_rebuild", rebuild);
  part("neighbor_check", check);
  part("contacts", contacts);
  part("clear_forces", clear);
  part("integration", integration);
  part("walls", walls_s);
  part("gravity", gravity);
  part("other", rest);
  return r;
}

Report run(const Options& o) {
  const std::size_t steps = o.steps.value_or(default_steps(o.n));
  const double skin = o.skin.value_or(kDefaultSkin);
  const Lattice lat = lattice_for(o.n);
  const auto params = contact_params();
  const double m = ball_mass();

  const auto setup_start = Clock::now();
  auto walls = make_walls(lat, params);
  Plain sim(make_particles(o.n, lat, o.seed), make_groups(params), Integ{}, walls[0], walls[1], walls[2], walls[3],
            walls[4], walls[5], Gravity(Vec3(0, 0, -9.81)));
  sim.options().skin = skin;
  sim.options().threads = static_cast<int>(o.threads);
  sim.check_time_step(kDt);
  const double setup_s = seconds_between(setup_start, Clock::now());

  const auto warm_start = Clock::now();
  for (std::size_t s = 0; s < o.warmup; ++s) sim.step(kDt);
  const double warmup_s = seconds_between(warm_start, Clock::now());
  const std::size_t builds_before = sim.neighbors().builds();

  const auto t0 = Clock::now();
  for (std::size_t s = 0; s < steps; ++s) sim.step(kDt);
  const auto t1 = Clock::now();
  const double loop_s = seconds_between(t0, t1);

  // Memory now, before the instrumented pass allocates a second simulation.
  const std::size_t peak_rss = proc_status_bytes("VmHWM");
  const std::size_t bytes = sim.bytes();
  const std::size_t rebuilds = sim.neighbors().builds() - builds_before;
  const double kinetic = sim.energy().kinetic;
  const std::size_t ball_contacts = sim.contact_count();
  std::size_t wall_count = 0;
  [&]<std::size_t... I>(std::index_sequence<I...>) { ((wall_count += sim.template boundary<I>().contact_count()), ...); }(
      std::make_index_sequence<6>{});
  const sfrcdem::TimeStepEstimate dt_est = sim.critical_time_step();

  Report r = common_report(o, {.workload = "granular_settle", .steps = steps, .loop_s = loop_s, .setup_s = setup_s,
                                .warmup_s = warmup_s, .peak_rss = peak_rss, .marginal_rss = true, .bytes = bytes,
                                .final_kinetic_energy = kinetic});
  r.add("contacts_at_end", ball_contacts + wall_count);
  r.add("ball_contacts_at_end", ball_contacts);
  r.add("wall_contacts_at_end", wall_count);
  r.add("neighbor_rebuilds", rebuilds);
  r.add("neighbor_rebuilds_total", sim.neighbors().builds());
  r.add("contact_sorts", static_cast<std::size_t>(sim.contact_sorts()));
  r.add("neighbor_pairs_at_end", sim.neighbors().pair_count());
  r.add("critical_time_step_at_end_s", dt_est.critical, "s");

  Report cfg = lattice_config(lat);
  cfg.add("box_m", std::to_string(lat.nx * kSpacing) + " x " + std::to_string(lat.ny * kSpacing) + " x " +
                       std::to_string(lat.nz * kSpacing));
  cfg.add("seed", static_cast<std::size_t>(o.seed));
  cfg.add("radius_m", kRadius);
  cfg.add("density_kg_m3", kDensity);
  cfg.add("spacing_m", kSpacing);
  cfg.add("jitter_m", kJitter);
  cfg.add("speed_m_s", kSpeed);
  cfg.add("mass_kg", m);
  cfg.add("normal_stiffness_n_m", kKn);
  cfg.add("shear_stiffness_n_m", kKs);
  cfg.add("dashpot_n_s_m", kDashpot);
  cfg.add("normal_damping_ratio", params.normal_damping_ratio);
  cfg.add("shear_damping_ratio", params.shear_damping_ratio);
  cfg.add("friction", kFriction);
  cfg.add("time_step_s", kDt);
  cfg.add("skin_m", skin);
  r.add("config", cfg);
  Report b = build_info();
  b.add("malloc_mmap_threshold_bytes", std::size_t(o.heap_columns ? 32 * 1024 * 1024 : 128 * 1024));
  b.add("heap_columns", o.heap_columns);
  r.add("build", b);
  if (o.split) r.add("time_split", time_split(o, lat, steps, skin, loop_s));
  return r;
}

}  // namespace w1

// ---- W2: bonded compression --------------------------------------------------------------------
namespace w2 {

using sfrcdem::contact::Linear;
using sfrcdem::contact::LinearParallelBond;
using Platen = sfrcdem::boundary::PlaneWall<Linear>;
using Integ = sfrcdem::integrator::VelocityVerlet;
using Laws = sfrcdem::ContactLaws<Linear, LinearParallelBond>;
using Sim = sfrcdem::Simulation<Laws, Integ, Platen, Platen>;

constexpr double kRadius = 0.5e-3;        // R [m]
constexpr double kDensity = 2500.0;       // ρ [kg/m³]
constexpr double kSpacing = 1.0e-3;       // s = 2R [m], touching
constexpr double kKn = 5e5;               // bond (and contact) normal stiffness [N/m]
constexpr double kKs = 1.5e5;             // bond (and contact) shear stiffness [N/m]
constexpr double kBondForce = 0.25;       // normal and shear bond strength [N]
constexpr double kFriction = 0.5;
constexpr double kPlatenSpeed = 0.05;     // each platen, towards the other [m/s]
constexpr double kDt = 1e-7;              // [s]
constexpr double kDefaultSkin = 0.05e-3;  // [m]

struct Lattice {
  std::size_t nx, ny, nz;
  bool peer;
};
Lattice lattice_for(std::size_t n) {
  if (n == 20000) return {20, 20, 50, true};
  if (n == 100000) return {40, 50, 50, true};
  const std::size_t nx = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(std::cbrt(n / 2.5))));
  return {nx, nx, (n + nx * nx - 1) / (nx * nx), false};
}
std::size_t default_steps(std::size_t n) { return n == 100000 ? 1000 : 2000; }

/// The first n balls (x fastest) of the simple-cubic lattice `lat` of spacing 1 mm, ball
/// (i, j, k) at ((i+½)s, (j+½)s, (k+½)s): W2's and W3's scene.
sfrcdem::core::ParticleStore lattice_store(const Lattice& lat, std::size_t n, double radius, double density) {
  sfrcdem::core::ParticleStore store;
  store.reserve(n);
  sfrcdem::core::BallSpec b;
  b.radius = radius;
  b.density = density;
  for (std::size_t k = 0; k < lat.nz && store.size() < n; ++k)
    for (std::size_t j = 0; j < lat.ny && store.size() < n; ++j)
      for (std::size_t i = 0; i < lat.nx && store.size() < n; ++i) {
        b.position = Vec3((i + 0.5) * kSpacing, (j + 0.5) * kSpacing, (k + 0.5) * kSpacing);
        store.add_ball(b);
      }
  return store;
}

constexpr double kMomentStiffness = 0.075;  // peers' bending and twisting stiffness [N·m/rad]
constexpr double kBondMoment = 1.25e-4;      // peers' moment strength [N·m]

/// The peers' bond in sfrcdem terms: a linear parallel bond that carries the pair alone while
/// intact (linear_part_while_bonded 0: "unbonded contacts linear"), k̄n·A = kn, k̄s·A = ks.
/// The section ties the moment stiffnesses to the forces' (k̄n·I = kn·R̄²/4, k̄s·J = ks·R̄²/2):
/// R̄ = √(4·0.075/kn) = 0.775 mm (λ = 1.549) makes the bending stiffness the peers' 0.075 N·m/rad,
/// and the twisting one is then 0.045 (60 % of theirs). Strengths: σc = c = 0.25 N / A, φ = 0,
/// and β = F·R̄/(4·M) = 0.387 puts pure bending's break at the peers' 1.25e-4 N·m (pure
/// twisting then breaks at 2.5e-4). The gaps are listed in bench/RESULTS.md; with no break in the
/// window they do not change the work per step. Linear part after a break and unbonded
/// contacts: kn, ks, friction 0.5, no damping.
sfrcdem::contact::LinearParallelBondParams bond_params() {
  const double bond_radius = std::sqrt(4.0 * kMomentStiffness / kKn);
  const double area = std::numbers::pi * bond_radius * bond_radius;
  sfrcdem::contact::LinearParallelBondParams p;
  p.normal_stiffness = kKn;
  p.shear_stiffness = kKs;
  p.friction = kFriction;
  p.linear_part_while_bonded = 0;
  p.bond_radius_multiplier = bond_radius / kRadius;
  p.bond_normal_stiffness = kKn / area;
  p.bond_shear_stiffness = kKs / area;
  p.bond_tensile_strength = kBondForce / area;
  p.bond_cohesion = kBondForce / area;
  p.moment_contribution_factor = kBondForce * bond_radius / (4.0 * kBondMoment);
  return p;
}
sfrcdem::contact::LinearParams contact_params() {
  sfrcdem::contact::LinearParams p;
  p.normal_stiffness = kKn;
  p.shear_stiffness = kKs;
  p.friction = kFriction;
  return p;
}

Report run(const Options& o) {
  const std::size_t steps = o.steps.value_or(default_steps(o.n));
  const double skin = o.skin.value_or(kDefaultSkin);
  const Lattice lat = lattice_for(o.n);
  const double lz = lat.nz * kSpacing;

  const auto setup_start = Clock::now();
  sfrcdem::core::ParticleStore store = lattice_store(lat, o.n, kRadius, kDensity);
  sfrcdem::core::GroupTable<Linear, LinearParallelBond> groups({"ball"});
  groups.set_unbonded<Linear>(0, 0, contact_params());
  groups.set_bonded<LinearParallelBond>(0, 0, bond_params());
  using sfrcdem::boundary::Plane;
  Sim sim(std::move(store), std::move(groups), Integ{}, Platen(Plane{Vec3::Zero(), Vec3::UnitZ()}, contact_params(), "bottom"),
          Platen(Plane{Vec3(0, 0, lz), -Vec3::UnitZ()}, contact_params(), "top"));
  sim.options().skin = skin;
  sim.options().threads = static_cast<int>(o.threads);
  const std::size_t bonds = sim.install_bonds(1e-9 * kSpacing);  // every lattice neighbour pair
  const auto bp = bond_params();
  sim.template boundary<0>().set_velocity(Vec3(0, 0, kPlatenSpeed));
  sim.template boundary<1>().set_velocity(Vec3(0, 0, -kPlatenSpeed));
  sim.check_time_step(kDt);
  const double setup_s = seconds_between(setup_start, Clock::now());

  for (std::size_t s = 0; s < o.warmup; ++s) sim.step(kDt);
  const double loop_s = timed_steps(sim, o, steps, kDt);

  const std::size_t peak_rss = proc_status_bytes("VmHWM");
  Report r = common_report(o, {.workload = "bonded_compression", .steps = steps, .loop_s = loop_s, .setup_s = setup_s,
                                .warmup_s = std::nullopt, .peak_rss = peak_rss, .marginal_rss = false,
                                .bytes = sim.bytes(), .final_kinetic_energy = sim.energy().kinetic});
  r.add("bonds_installed", bonds);
  r.add("intact_bonds", sim.bond_count());
  r.add("cracks", sim.cracks().size());
  r.add("contacts_at_end", sim.contact_count());
  add_platen_forces(r, sim);
  r.add("neighbor_rebuilds_total", sim.neighbors().builds());
  r.add("contact_sorts", static_cast<std::size_t>(sim.contact_sorts()));
  Report cfg = lattice_config(lat);
  cfg.add("radius_m", kRadius);
  cfg.add("spacing_m", kSpacing);
  cfg.add("bond_normal_stiffness_n_m", kKn);
  cfg.add("bond_shear_stiffness_n_m", kKs);
  cfg.add("bond_strength_n", kBondForce);
  cfg.add("linear_part_while_bonded", static_cast<std::size_t>(bp.linear_part_while_bonded));
  cfg.add("bond_radius_m", bp.bond_radius_multiplier * kRadius);
  const double bond_radius = bp.bond_radius_multiplier * kRadius;
  const double area = std::numbers::pi * bond_radius * bond_radius;
  cfg.add("bending_stiffness_n_m_rad", bp.bond_normal_stiffness * 0.25 * area * bond_radius * bond_radius);
  cfg.add("twisting_stiffness_n_m_rad", bp.bond_shear_stiffness * 0.5 * area * bond_radius * bond_radius);
  cfg.add("peers_moment_stiffness_n_m_rad", kMomentStiffness);
  cfg.add("moment_contribution_factor", bp.moment_contribution_factor);
  cfg.add("platen_speed_m_s", kPlatenSpeed);
  cfg.add("time_step_s", kDt);
  cfg.add("skin_m", skin);
  r.add("config", cfg);
  r.add("build", build_info());
  if (o.split) r.add("time_split", phase_report(sim, loop_s));
  return r;
}

}  // namespace w2

// ---- W3: dense frictional ----------------------------------------------------------------------
namespace w3 {

using sfrcdem::contact::Linear;
using Platen = sfrcdem::boundary::PlaneWall<Linear>;
using Integ = sfrcdem::integrator::VelocityVerlet;
using Laws = sfrcdem::ContactLaws<Linear>;
using Sim = sfrcdem::Simulation<Laws, Integ, Platen, Platen>;

constexpr double kRadius = 0.5000000005e-3;  // R [m]: 1 pm overlap with each lattice neighbour
constexpr double kDensity = 2500.0;          // ρ [kg/m³]
constexpr double kSpacing = 1.0e-3;          // lattice spacing [m]
constexpr double kKn = 5e5;                  // [N/m]
constexpr double kKt = 1.5e5;                // [N/m]
constexpr double kFriction = 0.5;
constexpr double kRestitution = 0.5;         // normal, for m_eff = m/2: c = 0.2465 N·s/m
constexpr double kPlatenSpeed = 0.05;        // each platen, towards the other [m/s]
constexpr double kDt = 1e-7;                 // [s]
constexpr double kDefaultSkin = 0.05e-3;     // [m]

std::size_t default_steps(std::size_t) { return 2000; }

/// docs/peers.md W3: linear springs, Coulomb friction with tangential history, a normal dashpot
/// of restitution 0.5 (β = −ln e/√(π² + ln² e) = 0.2155 of critical), none tangential. The
/// platens use the same set (their dashpot then sees a ball's whole mass).
sfrcdem::contact::LinearParams contact_params() {
  sfrcdem::contact::LinearParams p;
  p.normal_stiffness = kKn;
  p.shear_stiffness = kKt;
  p.friction = kFriction;
  const double ln_e = std::log(kRestitution);
  p.normal_damping_ratio = -ln_e / std::sqrt(std::numbers::pi * std::numbers::pi + ln_e * ln_e);
  return p;
}

Report run(const Options& o) {
  const std::size_t steps = o.steps.value_or(default_steps(o.n));
  const double skin = o.skin.value_or(kDefaultSkin);
  const w2::Lattice lat = w2::lattice_for(o.n);
  const double lz = lat.nz * kSpacing;

  const auto setup_start = Clock::now();
  sfrcdem::core::ParticleStore store = w2::lattice_store(lat, o.n, kRadius, kDensity);
  const double mass = store.mass[0];
  sfrcdem::core::GroupTable<Linear> groups({"ball"});
  groups.set_unbonded<Linear>(0, 0, contact_params());
  using sfrcdem::boundary::Plane;
  // Platens at z = 0 and Lz, as in W2 (so they too start 0.5 pm into the end layers).
  Sim sim(std::move(store), std::move(groups), Integ{}, Platen(Plane{Vec3::Zero(), Vec3::UnitZ()}, contact_params(), "bottom"),
          Platen(Plane{Vec3(0, 0, lz), -Vec3::UnitZ()}, contact_params(), "top"));
  sim.options().skin = skin;
  sim.options().threads = static_cast<int>(o.threads);
  sim.template boundary<0>().set_velocity(Vec3(0, 0, kPlatenSpeed));
  sim.template boundary<1>().set_velocity(Vec3(0, 0, -kPlatenSpeed));
  sim.check_time_step(kDt);
  const double setup_s = seconds_between(setup_start, Clock::now());

  std::size_t contacts_at_start = 0;  // after the first step, which registers the lattice contacts
  for (std::size_t s = 0; s < o.warmup; ++s) {
    sim.step(kDt);
    if (s == 0) contacts_at_start = sim.contact_count();
  }
  const double loop_s = timed_steps(sim, o, steps, kDt);

  const std::size_t peak_rss = proc_status_bytes("VmHWM");
  Report r = common_report(o, {.workload = "dense_frictional", .steps = steps, .loop_s = loop_s, .setup_s = setup_s,
                                .warmup_s = std::nullopt, .peak_rss = peak_rss, .marginal_rss = false,
                                .bytes = sim.bytes(), .final_kinetic_energy = sim.energy().kinetic});
  r.add("contacts_at_start", contacts_at_start);
  r.add("contacts_at_end", sim.contact_count());
  add_platen_forces(r, sim);
  r.add("neighbor_rebuilds_total", sim.neighbors().builds());
  r.add("contact_sorts", static_cast<std::size_t>(sim.contact_sorts()));
  Report cfg = lattice_config(lat);
  cfg.add("radius_m", kRadius);
  cfg.add("spacing_m", kSpacing);
  cfg.add("mass_kg", mass);
  cfg.add("normal_stiffness_n_m", kKn);
  cfg.add("shear_stiffness_n_m", kKt);
  cfg.add("friction", kFriction);
  cfg.add("normal_damping_ratio", contact_params().normal_damping_ratio);
  cfg.add("normal_dashpot_n_s_m", 2.0 * contact_params().normal_damping_ratio * std::sqrt(0.5 * mass * kKn));
  cfg.add("platen_speed_m_s", kPlatenSpeed);
  cfg.add("time_step_s", kDt);
  cfg.add("skin_m", skin);
  r.add("config", cfg);
  r.add("build", build_info());
  if (o.split) r.add("time_split", phase_report(sim, loop_s));
  return r;
}

}  // namespace w3

// ---- W4: the study-size SHPB of an SFRC specimen ---------------------------------------------
namespace w4 {

using Shpb = sfrcdem::shpb::SpecimenTest;

std::size_t default_steps(std::size_t) { return 0; }  // the 30 µs window decides

/// The study-size SHPB of examples/configs/shpb_study_37x75.json (or --config), read as the shpb
/// program reads it (io/shpb_config_json.hpp): steel bars Ø75 mm of 4.0 m and 2.5 m, gauges at
/// mid-bar, quiet far end; a trapezoid incident strain of 8e-4 (20 µs rise, 180 µs plateau,
/// 20 µs fall, the campaign's ×0.8 run); platens E* 10 GPa, κ 1.5, μ 0.1; Δt = 0.5 × the
/// specimen's critical step; the calibrated groups. The DEM window is fixed at 30 µs from the
/// wave's arrival, and no DIF is computed (the bench times steps). The specimen is a saved one
/// (--specimen), so building is not timed; the timed part is the coupled phase alone (bars +
/// DEM), from the first coupled step to the last.
Report run(const Options& o) {
  if (o.specimen.empty()) throw std::runtime_error("sfrc_shpb needs --specimen FILE (a saved specimen.json)");
  const auto setup_start = Clock::now();
  const sfrcdem::specimen::Specimen s = sfrcdem::specimen::load_specimen(o.specimen);
  const sfrcdem::io::Json config = sfrcdem::io::read_shpb_config(o.config);
  sfrcdem::io::ShpbSetup setup = sfrcdem::io::shpb_setup_from_json(config);
  sfrcdem::shpb::SplitHopkinsonBarParams sp = setup.sp;
  sp.specimen_duration = 30e-6;
  sp.specimen_area = s.spec.domain.section_area();
  sp.static_strength = 0.0;
  sp.validate("sfrc_shpb.");
  sfrcdem::shpb::SpecimenTestSimulation sim =
      sfrcdem::shpb::make_specimen_test_simulation(s, std::move(setup.groups), setup.platen_law);
  sim.options().threads = static_cast<int>(o.threads);
  sim.options().time_phases = o.split;
  const std::size_t bonds = sim.bond_count();
  Shpb test(sp, std::move(sim));
  const double setup_s = seconds_between(setup_start, Clock::now());

  std::optional<Clock::time_point> first;
  Clock::time_point last{};
  std::uint64_t first_step = 0;
  const auto bars_start = Clock::now();
  sfrcdem::shpb::ShpbRunOptions ro;
  ro.progress = !o.quiet;
  const sfrcdem::shpb::SplitHopkinsonResult result = test.run(
      [&](const Shpb& t) {
        last = Clock::now();
        if (!first) first = last, first_step = t.dem_steps();
      },
      ro);
  const double bar_only_s = first ? seconds_between(bars_start, *first) : 0.0;
  const std::size_t coupled = static_cast<std::size_t>(test.dem_steps() - first_step);
  const double loop_s = first ? seconds_between(*first, last) : 0.0;
  if (coupled == 0 || !(loop_s > 0)) throw std::runtime_error("sfrc_shpb: no coupled steps were timed");

  Options on = o;
  on.n = s.particles.size();
  const std::size_t peak_rss = proc_status_bytes("VmHWM");
  Report r = common_report(on, {.workload = "sfrc_shpb", .steps = coupled, .loop_s = loop_s, .setup_s = setup_s,
                                 .warmup_s = std::nullopt, .peak_rss = peak_rss, .marginal_rss = false,
                                 .bytes = test.specimen().bytes(), .final_kinetic_energy = test.specimen().energy().kinetic});
  r.add("ms_per_coupled_step", 1e3 * loop_s / static_cast<double>(coupled), "ms");
  r.add("bar_only_phase_s", bar_only_s, "s");
  r.add("bar_steps", static_cast<std::size_t>(test.bar_steps()));
  r.add("dem_steps", static_cast<std::size_t>(test.dem_steps()));
  r.add("time_step_s", test.time_step(), "s");
  r.add("bonds_installed", bonds);
  r.add("cracks", test.specimen().cracks().size());
  r.add("peak_stress_pa", result.waves.three_wave.peak_stress, "Pa");
  r.add("strain_rate_per_s", result.strain_rate, "1/s");
  Report cfg;
  cfg.add("specimen_file", o.specimen);
  cfg.add("particles", s.particles.size());
  cfg.add("config_file", o.config);
  cfg.add("bars_m", "incident " + std::to_string(sp.incident_bar.length) + ", transmitted " +
                        std::to_string(sp.transmitted_bar.length) + ", diameter " + std::to_string(sp.incident_bar.diameter));
  cfg.add("platen_effective_modulus_pa", setup.platen_law.effective_modulus, "Pa");
  cfg.add("specimen_window_s", sp.specimen_duration);
  r.add("config", cfg);
  r.add("build", build_info());
  if (o.split) r.add("time_split", phase_report(test.specimen(), loop_s));
  return r;
}

}  // namespace w4

namespace rebuild {

std::size_t default_steps(std::size_t) { return 20; }

/// The neighbour list of a saved specimen built --steps times, as the engine builds it (the
/// clumps' own pebble pairs excluded, skin --skin or the engine's default 0.1 mean radius):
/// the cost of one rebuild, the pairs and the cell edge the list chose (docs/performance.md §7).
/// A "step" here is one rebuild.
Report run(const Options& o) {
  if (o.specimen.empty()) throw std::runtime_error("neighbor_rebuild needs --specimen FILE (a saved specimen.json)");
  const auto setup_start = Clock::now();
  const sfrcdem::specimen::Specimen s = sfrcdem::specimen::load_specimen(o.specimen);
  const sfrcdem::core::ParticleStore& p = s.particles;
  if (p.size() == 0) throw std::runtime_error("neighbor_rebuild: the specimen has no particles");
  double r_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) r_max = std::max(r_max, p.radius[i]);
  const double skin = o.skin.value_or(sfrcdem::neighbor::default_skin(p));
  sfrcdem::neighbor::VerletList list(skin);
  const auto same_body = sfrcdem::neighbor::same_clump(p);
  const int threads = static_cast<int>(o.threads);
  list.build(p, same_body, threads);  // untimed: the first build also sizes the scratch
  const double setup_s = seconds_between(setup_start, Clock::now());
  const std::size_t steps = o.steps.value_or(default_steps(p.size()));
  const auto start = Clock::now();
  for (std::size_t k = 0; k < steps; ++k) list.build(p, same_body, threads);
  const double loop_s = seconds_between(start, Clock::now());
  Options on = o;
  on.n = p.size();
  Report r = common_report(on, {.workload = "neighbor_rebuild", .steps = steps, .loop_s = loop_s, .setup_s = setup_s,
                                 .warmup_s = std::nullopt, .peak_rss = proc_status_bytes("VmHWM"), .marginal_rss = false,
                                 .bytes = list.bytes(), .final_kinetic_energy = 0.0});
  r.add("ms_per_rebuild", 1e3 * loop_s / static_cast<double>(steps), "ms");
  r.add("pairs", list.pair_count());
  r.add("skin_m", skin, "m");
  r.add("cell_edge_m", list.cell_edge(), "m");
  r.add("plain_cell_edge_m", 2.0 * r_max + skin, "m");
  Report cfg;
  cfg.add("specimen_file", o.specimen);
  r.add("config", cfg);
  r.add("build", build_info());
  return r;
}

}  // namespace rebuild

// ---- workload table -------------------------------------------------------------------------

struct Workload {
  const char* peers_id;                        ///< docs/peers.md name (W1, W2, ...)
  std::size_t (*default_steps)(std::size_t n);  ///< docs/peers.md step count for N
  Report (*run)(const Options&);
};

const std::map<std::string, Workload>& workloads() {
  static const std::map<std::string, Workload> table = {
      {"granular_settle", {"W1", &w1::default_steps, &w1::run}},
      {"bonded_compression", {"W2", &w2::default_steps, &w2::run}},
      {"dense_frictional", {"W3", &w3::default_steps, &w3::run}},
      {"sfrc_shpb", {"W4", &w4::default_steps, &w4::run}},
      {"neighbor_rebuild", {"—", &rebuild::default_steps, &rebuild::run}},
  };
  return table;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t baseline_rss = proc_status_bytes("VmRSS");
  Options o;
  try {
    o = parse_options(argc, argv);
    o.baseline_rss = baseline_rss;
    // glibc serves blocks ≥ 128 KiB (each particle column from N ≈ 16,000) with mmap, page
    // aligned, until the first such block is freed, after which it raises that threshold and
    // later columns come from the heap. Fixing the threshold makes every pass of this program
    // allocate as a fresh process does (the default, mmap, what a user gets), whatever ran
    // before; --heap-columns puts the columns on the heap instead (a diagnostic: RESULTS.md).
    mallopt(M_MMAP_THRESHOLD, o.heap_columns ? 32 * 1024 * 1024 : 128 * 1024);
  } catch (const UsageError& e) {
    std::cerr << "sfrcdem_bench: " << e.what() << '\n';
    return 2;
  }
  const auto it = workloads().find(o.workload);
  if (it == workloads().end()) {
    std::string known;
    for (const auto& [name, w] : workloads()) known += (known.empty() ? "" : ", ") + name;
    std::cerr << "sfrcdem_bench: unknown workload '" << o.workload << "' (known: " << known << ")\n";
    return 2;
  }
  if (o.threads > 1 && !sfrcdem::core::threads_available() && !o.quiet)
    std::cout << "note: built without OpenMP; --threads " << o.threads << " recorded, 1 thread used\n";
  try {
    const Report r = it->second.run(o);
    write_atomically(o.json, r.json());
    if (!o.quiet) {
      r.print(std::cout);
      std::cout << "written: " << o.json << '\n';
    }
  } catch (const std::exception& e) {
    std::cerr << "sfrcdem_bench: " << e.what() << '\n';
    return 1;
  }
  return 0;
}

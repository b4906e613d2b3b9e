#pragma once
// Linear-elastic 1-D finite-difference bar: the incident, transmitted and striker bars of the
// split Hopkinson pressure bar (docs/targets.md §3.1, §3.5; docs/shpb.md).
//
// Equation: ρ A(x) ∂²u/∂t² = ∂/∂x (E A(x) ∂u/∂x), no damping; u is the axial displacement
// along +x, c0 = √(E/ρ) the bar (rod) wave speed (not the P-wave speed), Z = ρ c0 A.
//
// Scheme: node-based lumped-mass finite differences (a mass–spring chain), N equal cells of
// size Δx, nodes i = 0..N at x_i = i Δx. Cell j (between nodes j and j+1) has area
// A_j = A(x_j + Δx/2) and stiffness k_j = E A_j/Δx; node i carries the mass of half of each
// adjacent cell, m_i = ρ Δx (A_{i−1} + A_i)/2 (half a cell at an end). Explicit central
// difference (leapfrog) with velocities at half steps:
//   f_i^n        = k_i (u_{i+1}^n − u_i^n) − k_{i−1} (u_i^n − u_{i−1}^n) + F_ext,i^n
//   v_i^{n+1/2}  = v_i^{n−1/2} + Δt f_i^n / m_i
//   u_i^{n+1}    = u_i^n + Δt v_i^{n+1/2}.
// Why this scheme: for a uniform bar at Courant number C = c0 Δt/Δx = 1 it reduces to
// u_i^{n+1} = u_{i+1}^n + u_{i−1}^n − u_i^{n−1}, which is exact for the 1-D wave equation
// (the "magic time step": no numerical dispersion). The half-mass free end is the mirror
// (ghost-node) condition and reflects exactly, and an area step placed at a node reflects and
// transmits with the exact continuum coefficients (docs/shpb.md §2). Gershgorin's bound on
// M⁻¹K gives the stable step Δt ≤ min_i √(2 m_i/(k_{i−1} + k_i)) = Δx/c0 for ANY area profile,
// so the default time step is Courant 1 exactly.
//
// End conditions (each end independently; forces and velocities along +x):
//   free      F = 0 (exact reflection, σ = 0)
//   force     F(t) prescribed on the end node — how a DEM platen loads the bar; the value is
//             held over sub-steps (zero-order hold)
//   velocity  v^{n+1/2} = v(t^n + Δt/2) (ideal source v = ±c0 ε_target); becomes free after
//             an optional release time
//   dashpot   F = −Z_d v̄ with v̄ = (v^{n−1/2} + v^{n+1/2})/2, solved implicitly (unconditionally
//             stable, dissipation Z_d v̄² Δt ≥ 0). Z_d = ρ c0 A_end is the quiet
//             (non-reflecting, Lysmer–Kuhlemeyer) end; at C = 1 this centred dashpot on the
//             half-mass end node reduces identically to the exact discrete one-way condition
//             u_N^{n+1} = u_{N−1}^n (docs/targets.md §3.5), so it absorbs at every frequency.
//   coupled   driven by shpb::BarSystem (striker contact, bar-to-bar interfaces).
//
// Energy: leapfrog exactly conserves (round-off) the time-staggered energy
//   E^{n+1/2} = ½ Σ m_i (v_i^{n+1/2})² + ½ Σ k_j Δu_j^n Δu_j^{n+1},   Δu_j = u_{j+1} − u_j,
// and with end forces E^{n+1/2} − E^{n−1/2} = ½ Δt Σ_ends F^n (v^{n−1/2} + v^{n+1/2}). The
// accessors report exactly these, so energy() − energy(0) = external_work() to round-off.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "sfrcdem/core/error.hpp"
#include "sfrcdem/detail/fields.hpp"
#include "sfrcdem/shpb/gauge.hpp"

namespace sfrcdem::shpb {

enum class End { left = 0, right = 1 };
enum class EndKind { free, force, velocity, dashpot, coupled };
/// How a force given by set_force(End, double) is read (docs/shpb.md §2.3).
///   held     piecewise constant until the next call (a DEM force held over n sub-steps); on
///            the first step after a change the node gets ½(F_old + F_new), so the bar
///            integrates the staircase exactly and no odd–even mode is excited.
///   sampled  the value at the current step, like an internal force (a DEM force set every bar
///            step, n = 1): second order, no lag, but a jump excites the odd–even mode.
enum class ForceMode { held, sampled };

inline std::string_view end_name(End e) { return e == End::left ? "left" : "right"; }

/// Material and geometry of one bar. The bar uses N = ⌈L/cell_size⌉ equal cells, so the length
/// is kept exactly and the cell is never larger than asked for (Courant ≤ 1 at a planned Δt).
struct BarParams {
  double youngs_modulus = 0.0;  ///< E [Pa]
  double density = 0.0;         ///< ρ [kg/m³]
  double diameter = 0.0;        ///< d [m] of a uniform circular section (unused with an area profile)
  double length = 0.0;          ///< L [m]
  double cell_size = 0.0;       ///< Δx_max [m], upper bound on the cell size

  static constexpr auto fields() {
    using detail::Bound;
    using detail::field;
    using P = BarParams;
    return std::tuple{field("youngs_modulus", &P::youngs_modulus, Bound::positive, "Pa"),
                      field("density", &P::density, Bound::positive, "kg/m3"),
                      field("diameter", &P::diameter, Bound::non_negative, "m"),
                      field("length", &P::length, Bound::positive, "m"),
                      field("cell_size", &P::cell_size, Bound::positive, "m")};
  }

  void validate(std::string_view context = "") const {
    detail::check_fields(*this, context);
    const std::string c(context);
    require(cell_size <= length * (1.0 + 1e-12), c + "cell_size",
            "<= length (" + sfrcdem::detail::format_value(length) + " m)", cell_size);
  }

  double wave_speed() const { return std::sqrt(youngs_modulus / density); }  ///< c0 [m/s]
  double area() const { return std::numbers::pi * diameter * diameter / 4.0; }  ///< A [m²]
  double impedance() const { return density * wave_speed() * area(); }         ///< Z [N·s/m]
};

/// The same bar with the cell size c0·Δt and the length rounded to a whole number of such
/// cells, so that stepping it at Δt is Courant 1 (dispersion-free). Use it to match a bar to a
/// DEM time step: with_courant_one(p, dt_dem / n) for n bar sub-steps per DEM step.
inline BarParams with_courant_one(BarParams p, double time_step) {
  require_positive("time_step", time_step);
  p.validate();
  p.cell_size = p.wave_speed() * time_step;
  const double n = std::max(1.0, std::round(p.length / p.cell_size));
  p.length = n * p.cell_size;
  return p;
}

class BarSystem;

class Bar {
 public:
  /// A(x) [m²] at distance x [m] from the left end, sampled at cell centres.
  using AreaProfile = std::function<double(double)>;
  using TimeFunction = std::function<double(double)>;

  explicit Bar(const BarParams& params, std::string name = "bar", AreaProfile area = {})
      : params_(params), name_(std::move(name)) {
    const std::string c = name_ + ".";
    params_.validate(c);
    if (!area) require_positive(c + "diameter", params_.diameter);
    cells_ = static_cast<int>(std::ceil(params_.length / params_.cell_size * (1.0 - 1e-12)));
    if (cells_ < 1) cells_ = 1;
    dx_ = params_.length / cells_;
    c0_ = params_.wave_speed();
    area_.resize(cells_);
    stiffness_.resize(cells_);
    for (int j = 0; j < cells_; ++j) {
      const double xc = (j + 0.5) * dx_;
      const double a = area ? area(xc) : params_.area();
      require(std::isfinite(a) && a > 0, c + "area(x = " + sfrcdem::detail::format_value(xc) + " m)", "> 0", a);
      area_[j] = a;
      stiffness_[j] = params_.youngs_modulus * a / dx_;
    }
    const int nodes = cells_ + 1;
    mass_.assign(nodes, 0.0);
    for (int j = 0; j < cells_; ++j) {
      const double half = 0.5 * params_.density * area_[j] * dx_;
      mass_[j] += half;
      mass_[j + 1] += half;
    }
    inv_mass_.resize(nodes);
    for (int i = 0; i < nodes; ++i) inv_mass_[i] = 1.0 / mass_[i];
    u_.assign(nodes, 0.0);
    v_.assign(nodes, 0.0);
    f_.assign(nodes, 0.0);
    // Courant 1 when the bound is the uniform one (it is, for any A(x)); computed from the
    // cell size so that c0·Δt/Δx is 1 to round-off rather than to the last digit of a sqrt.
    stable_dt_ = dx_ / c0_;
    for (int i = 0; i < nodes; ++i) {
      const double k = (i > 0 ? stiffness_[i - 1] : 0.0) + (i < cells_ ? stiffness_[i] : 0.0);
      stable_dt_ = std::min(stable_dt_, std::sqrt(2.0 * mass_[i] / k));
    }
    if (std::abs(stable_dt_ - dx_ / c0_) <= 1e-12 * stable_dt_) stable_dt_ = dx_ / c0_;
    dt_ = stable_dt_;
  }

  // ---- geometry and material ----------------------------------------------------------
  const BarParams& params() const { return params_; }
  const std::string& name() const { return name_; }
  int cell_count() const { return cells_; }
  int node_count() const { return cells_ + 1; }
  double cell_size() const { return dx_; }               ///< Δx [m]
  double length() const { return params_.length; }       ///< L [m]
  double wave_speed() const { return c0_; }              ///< c0 [m/s]
  double youngs_modulus() const { return params_.youngs_modulus; }
  double density() const { return params_.density; }
  double cell_area(int j) const { return area_.at(j); }  ///< A_j [m²]
  double cell_stiffness(int j) const { return stiffness_.at(j); }  ///< k_j = E A_j/Δx [N/m]
  double node_mass(int i) const { return mass_.at(i); }  ///< m_i [kg]
  double end_area(End e) const { return e == End::left ? area_.front() : area_.back(); }
  /// Z = ρ c0 A of the end cell [N·s/m].
  double impedance(End e) const { return params_.density * c0_ * end_area(e); }
  double mass() const {
    double m = 0.0;
    for (double mi : mass_) m += mi;
    return m;
  }
  /// Reference (undeformed) position of the left end on the bar line [m]; BarSystem sets it.
  double origin() const { return origin_; }
  void set_origin(double x) {
    require_finite(name_ + ".origin", x);
    origin_ = x;
  }
  double node_position(int i) const { return origin_ + i * dx_; }  ///< reference x_i [m]

  // ---- time stepping -------------------------------------------------------------------
  /// Largest stable step [s] (Δx/c0; see the header comment).
  double stable_time_step() const { return stable_dt_; }
  /// Stable step [s] when a spring of stiffness k [N/m] (e.g. the DEM contacts on a platen
  /// that moves with this end) also acts on the end node: Gershgorin gives
  /// min(Δx/c0, √(2 m_end/(k_end-cell + k))). Stiff platen contacts lower the bar's step.
  double stable_time_step_with_end_stiffness(End e, double k) const {
    require_non_negative(name_ + "." + std::string(end_name(e)) + "_end.stiffness", k);
    const int j = e == End::left ? 0 : cells_ - 1;
    return std::min(stable_dt_, std::sqrt(2.0 * mass_[node_(e)] / (stiffness_[j] + k)));
  }
  double time_step() const { return dt_; }  ///< Δt [s], default the stable step (Courant 1)
  void set_time_step(double dt) {
    require_positive(name_ + ".time_step", dt);
    require(dt <= stable_dt_ * (1.0 + 1e-9), name_ + ".time_step",
            "<= the stable step Δx/c0 = " + sfrcdem::detail::format_value(stable_dt_) + " s (Courant <= 1)", dt);
    dt_ = dt;
  }
  double courant_number() const { return c0_ * dt_ / dx_; }
  double time() const { return t_; }  ///< t [s]
  std::int64_t step_count() const { return steps_; }

  // ---- checkpoint ----------------------------------------------------------------------
  /// The state that changes while the bar runs (time, u, v, forces, end states, gauge
  /// histories). The geometry, material, gauges' positions and the ends' time functions are the
  /// set-up's: a bar built the same way reads this back and continues bit for bit.
  template <class Writer>
  void save_state(Writer& w) const {
    w.string("bar:" + name_);
    w.value(cells_), w.value(t_), w.value(steps_), w.value(dt_), w.value(last_dt_), w.value(origin_);
    w.vector(u_), w.vector(v_), w.vector(f_);
    for (const EndState& e : ends_) {
      w.value(e.kind), w.value(e.force), w.value(e.previous_force), w.value(e.blend_pending);
      w.value(e.release_time), w.value(e.impedance), w.value(e.last_force), w.value(e.work), w.value(e.dissipated);
    }
    w.value(static_cast<std::uint64_t>(gauges_.size()));
    for (const Gauge& g : gauges_) w.vector(g.history().time), w.vector(g.history().strain);
  }
  template <class Reader>
  void load_state(Reader& r) {
    r.expect("bar:" + name_);
    int cells = 0;
    r.value(cells);
    if (cells != cells_) r.fail("bar " + name_ + " has " + std::to_string(cells_) + " cells, the checkpoint " + std::to_string(cells));
    r.value(t_), r.value(steps_), r.value(dt_), r.value(last_dt_), r.value(origin_);
    r.vector(u_), r.vector(v_), r.vector(f_);
    if (u_.size() != static_cast<std::size_t>(cells_ + 1) || v_.size() != u_.size() || f_.size() != u_.size())
      r.fail("bar " + name_ + ": node arrays do not match the cell count");
    for (EndState& e : ends_) {
      r.value(e.kind), r.value(e.force), r.value(e.previous_force), r.value(e.blend_pending);
      r.value(e.release_time), r.value(e.impedance), r.value(e.last_force), r.value(e.work), r.value(e.dissipated);
    }
    std::uint64_t gauges = 0;
    r.value(gauges);
    if (gauges != gauges_.size()) r.fail("bar " + name_ + ": the checkpoint has another number of gauges");
    for (Gauge& g : gauges_) {
      r.vector(g.history().time), r.vector(g.history().strain);
      if (g.history().time.size() != g.history().strain.size())
        r.fail("bar " + name_ + ": a gauge history has " + std::to_string(g.history().time.size()) + " times and " +
               std::to_string(g.history().strain.size()) + " strains");
    }
  }

  /// One step of time_step().
  void step() { step(dt_); }
  /// One step of dt [s] ≤ the stable step.
  void step(double dt) {
    check_standalone_();
    check_step_(dt);
    begin_step_();
    kick_end_(End::left, dt);
    kick_end_(End::right, dt);
    finish_step_(dt);
  }
  /// Advances by dt_macro [s] in `substeps` equal steps (sub-cycling under a DEM step). End
  /// forces set with set_force(End, double) are held over the sub-steps.
  void advance(double dt_macro, int substeps) {
    require_positive(name_ + ".macro_time_step", dt_macro);
    require(substeps >= 1, name_ + ".substeps", ">= 1", substeps);
    const double dt = dt_macro / substeps;
    check_step_(dt);
    for (int k = 0; k < substeps; ++k) step(dt);
  }
  /// Smallest number of sub-steps that keeps dt_macro/n within the stable step.
  int substeps_for(double dt_macro) const {
    require_positive(name_ + ".macro_time_step", dt_macro);
    return std::max(1, static_cast<int>(std::ceil(dt_macro / stable_dt_ * (1.0 - 1e-12))));
  }

  // ---- end conditions ------------------------------------------------------------------
  /// Free end (F = 0). Leaving a force end this way blends like a change of the held force.
  void set_free(End e) {
    EndState s;
    s.previous_force = held_force_(e);
    s.blend_pending = s.previous_force != 0.0;
    replace_end_(e, std::move(s));
  }
  /// Force F [N] along +x on the end node (e.g. −F_wall on the incident bar's right end),
  /// kept until changed. ForceMode::held (default): the history is piecewise constant and on
  /// the step where the value changes the node gets the mean of the old and new values, which
  /// makes the two-step recurrence of the half-mass end node integrate the staircase exactly
  /// (at Courant 1 the end displacement is exactly ∫F dt/Z until a reflection returns) instead
  /// of exciting the odd–even (Nyquist) mode a raw jump excites. ForceMode::sampled: the value
  /// is a sample at the current step (set it every bar step; docs/shpb.md §2.3).
  void set_force(End e, double force, ForceMode mode = ForceMode::held) {
    require_finite(name_ + "." + std::string(end_name(e)) + "_end.force", force);
    EndState s;
    s.kind = EndKind::force;
    s.force = force;
    s.previous_force = held_force_(e);
    s.blend_pending = mode == ForceMode::held;
    replace_end_(e, std::move(s));
  }
  /// Force F(t) [N] along +x, sampled at the start of each step (for a smooth F(t); a jump in
  /// F excites the odd–even mode, see set_force(End, double)).
  void set_force(End e, TimeFunction force) {
    EndState s;
    s.kind = EndKind::force;
    require(static_cast<bool>(force), name_ + "." + std::string(end_name(e)) + "_end.force", "a function", 0.0);
    s.function = std::move(force);
    replace_end_(e, std::move(s));
  }
  /// Prescribed end velocity v(t) [m/s] along +x, evaluated at mid-step; the end becomes free
  /// on the first step after a velocity sample at or beyond release_time [s] — the release
  /// is clean (no odd–even ringing of the half-mass end node) when v has returned to 0 by then,
  /// as it has at the end of a pulse. A compressive pulse ε(t) enters from the left with v = +c0 ε and
  /// from the right with v = −c0 ε.
  void set_velocity(End e, TimeFunction velocity,
                    double release_time = std::numeric_limits<double>::infinity()) {
    require(!std::isnan(release_time), name_ + "." + std::string(end_name(e)) + "_end.release_time", "a number",
            release_time);
    EndState s;
    s.kind = EndKind::velocity;
    require(static_cast<bool>(velocity), name_ + "." + std::string(end_name(e)) + "_end.velocity", "a function",
            0.0);
    s.function = std::move(velocity);
    s.release_time = release_time;
    replace_end_(e, std::move(s));
  }
  /// Dashpot F = −Z_d v̄ with impedance Z_d [N·s/m] (≥ 0).
  void set_dashpot(End e, double impedance) {
    require_non_negative(name_ + "." + std::string(end_name(e)) + "_end.impedance", impedance);
    EndState s;
    s.kind = EndKind::dashpot;
    s.impedance = impedance;
    replace_end_(e, std::move(s));
  }
  /// Quiet (non-reflecting) end: dashpot with Z_d = ρ c0 A_end.
  void set_quiet(End e) { set_dashpot(e, impedance(e)); }
  EndKind end_kind(End e) const { return end_(e).kind; }
  /// Dashpot impedance of an end [N·s/m] (0 unless it is a dashpot).
  double end_impedance(End e) const { return end_(e).impedance; }

  // ---- state a DEM platen reads ----------------------------------------------------------
  /// v^{n+1/2} of the end node [m/s] along +x: the velocity that moved it over the last step.
  double end_velocity(End e) const { return v_[node_(e)]; }
  /// u^{n+1} of the end node [m] along +x.
  double end_displacement(End e) const { return u_[node_(e)]; }
  /// Current position of the end face on the bar line [m].
  double end_position(End e) const { return node_position(node_(e)) + u_[node_(e)]; }
  /// Force [N] along +x that the end condition (or coupling) put on the end node in the last
  /// step: the prescribed force, the dashpot force, or the reaction of a velocity source.
  double end_force(End e) const { return end_(e).last_force; }
  /// Stress in the end cell [Pa], compression positive.
  double end_stress(End e) const {
    const int j = e == End::left ? 0 : cells_ - 1;
    return params_.youngs_modulus * cell_strain(j);
  }

  // ---- fields ----------------------------------------------------------------------------
  const std::vector<double>& displacement() const { return u_; }  ///< u_i^{n} [m]
  const std::vector<double>& velocity() const { return v_; }      ///< v_i^{n−1/2} [m/s]
  /// ε_j, compression positive.
  double cell_strain(int j) const { return -(u_.at(j + 1) - u_.at(j)) / dx_; }
  /// σ_j = E ε_j [Pa], compression positive.
  double cell_stress(int j) const { return params_.youngs_modulus * cell_strain(j); }
  /// Strain at x [m] from the left end, interpolated as a gauge would read it.
  double strain_at(double x) const { return Gauge("probe", x, dx_, cells_).read(u_); }
  /// Sets every node velocity to v [m/s] (a striker before impact).
  void set_uniform_velocity(double v) {
    require_finite(name_ + ".velocity", v);
    std::fill(v_.begin(), v_.end(), v);
  }
  /// Replaces the state: u at t^n [m] and v at t^{n−1/2} [m/s], one value per node.
  void set_state(std::vector<double> u, std::vector<double> v) {
    require(static_cast<int>(u.size()) == node_count(), name_ + ".displacement", "one value per node",
            static_cast<double>(u.size()));
    require(static_cast<int>(v.size()) == node_count(), name_ + ".velocity", "one value per node",
            static_cast<double>(v.size()));
    u_ = std::move(u);
    v_ = std::move(v);
    last_dt_ = 0.0;
  }
  double momentum() const {  ///< Σ m v [kg·m/s]
    double p = 0.0;
    for (int i = 0; i < node_count(); ++i) p += mass_[i] * v_[i];
    return p;
  }

  // ---- energy ----------------------------------------------------------------------------
  /// ½ Σ m_i (v_i^{n+1/2})² [J].
  double kinetic_energy() const {
    double e = 0.0;
    for (int i = 0; i < node_count(); ++i) e += mass_[i] * v_[i] * v_[i];
    return 0.5 * e;
  }
  /// ½ Σ k_j Δu_j^n Δu_j^{n+1} [J], the strain energy leapfrog conserves (header comment);
  /// before the first step ½ Σ k_j (Δu_j)².
  double strain_energy() const {
    double e = 0.0;
    for (int j = 0; j < cells_; ++j) {
      const double d1 = u_[j + 1] - u_[j];
      const double d0 = d1 - last_dt_ * (v_[j + 1] - v_[j]);
      e += stiffness_[j] * d0 * d1;
    }
    return 0.5 * e;
  }
  double energy() const { return kinetic_energy() + strain_energy(); }  ///< [J]
  /// Work done on the bar by its end conditions and couplings so far [J] (dashpots count
  /// negative): energy() − energy at t = 0 equals this to round-off.
  double external_work() const { return ends_[0].work + ends_[1].work; }
  /// Work done on the bar through one end so far [J].
  double end_work(End e) const { return end_(e).work; }
  /// Energy a dashpot end has absorbed so far [J] (≥ 0; part of −external_work()).
  double dashpot_dissipation(End e) const { return end_(e).dissipated; }

  // ---- gauges ----------------------------------------------------------------------------
  /// Adds a gauge at x [m] from the left end; it records now and after every stride-th step.
  int add_gauge(double x, std::string name = {}, int stride = 1) {
    if (name.empty()) name = name_ + ".gauge" + std::to_string(gauges_.size());
    gauges_.emplace_back(std::move(name), x, dx_, cells_, stride);
    gauges_.back().history().append(t_, gauges_.back().read(u_));
    return static_cast<int>(gauges_.size()) - 1;
  }
  /// A gauge at mid-bar (the study's position).
  int add_mid_gauge(std::string name = {}) { return add_gauge(0.5 * params_.length, std::move(name)); }
  int gauge_count() const { return static_cast<int>(gauges_.size()); }
  const Gauge& gauge(int k) const { return gauges_.at(k); }
  Gauge& gauge(int k) { return gauges_.at(k); }

 private:
  friend class BarSystem;

  struct EndState {
    EndKind kind = EndKind::free;
    double force = 0.0;          // held prescribed force [N]
    double previous_force = 0.0; // the force held before the last change [N]
    bool blend_pending = false;  // apply ½(previous + new) on the next step
    TimeFunction function;       // F(t) or v(t)
    double release_time = std::numeric_limits<double>::infinity();
    double impedance = 0.0;      // Z_d [N·s/m]
    double last_force = 0.0;     // F^n applied in the last step [N]
    double work = 0.0;           // Σ ½Δt F^n (v^- + v^+) [J]
    double dissipated = 0.0;     // dashpot only [J]
  };

  EndState& end_(End e) { return ends_[static_cast<int>(e)]; }
  // The force the end has been applying (the held value, or the last one applied).
  double held_force_(End e) const {
    const EndState& old = end_(e);
    if (old.kind == EndKind::force && !old.function) return old.blend_pending ? old.previous_force : old.force;
    if (old.kind == EndKind::free) return old.blend_pending ? old.previous_force : 0.0;
    return old.last_force;
  }
  // A new condition keeps the work already booked on that end; a coupled end belongs to the
  // BarSystem that coupled it.
  void replace_end_(End e, EndState s, bool by_system = false) {
    EndState& old = end_(e);
    if (old.kind == EndKind::coupled && !by_system)
      throw InputError(name_ + "." + std::string(end_name(e)) +
                       "_end is coupled in a BarSystem and cannot take another end condition");
    s.work = old.work;
    s.dissipated = old.dissipated;
    s.last_force = old.last_force;
    old = std::move(s);
  }
  const EndState& end_(End e) const { return ends_[static_cast<int>(e)]; }
  int node_(End e) const { return e == End::left ? 0 : cells_; }

  void check_standalone_() const {
    if (ends_[0].kind == EndKind::coupled || ends_[1].kind == EndKind::coupled)
      throw SimulationError(name_ + " is coupled in a BarSystem: step the system, not the bar");
  }
  void check_step_(double dt) const {
    require_positive(name_ + ".time_step", dt);
    require(dt <= stable_dt_ * (1.0 + 1e-9), name_ + ".time_step",
            "<= the stable step Δx/c0 = " + sfrcdem::detail::format_value(stable_dt_) + " s (Courant <= 1)", dt);
  }

  // Internal forces f_i^n = −(K u^n)_i = T_i − T_{i−1}, T_j the tension of cell j; one pass,
  // with the arithmetic of adding each cell's ±T to zeroed nodes (so the same bits).
  void begin_step_() {
    double left = 0.0;  // T_{i−1}
    for (int i = 0; i < cells_; ++i) {
      const double tension = stiffness_[i] * (u_[i + 1] - u_[i]);
      f_[i] = i == 0 ? 0.0 + tension : (0.0 - left) + tension;
      left = tension;
    }
    f_[cells_] = 0.0 - left;
  }

  double internal_force_(End e) const { return f_[node_(e)]; }
  double end_mass_(End e) const { return mass_[node_(e)]; }

  // Sets v^{n+1/2} of an end node that felt the external force f_ext^n, and books the work.
  void set_end_update_(End e, double v_new, double f_ext, double dt) {
    EndState& s = end_(e);
    double& v = v_[node_(e)];
    s.work += 0.5 * dt * f_ext * (v + v_new);
    s.last_force = f_ext;
    v = v_new;
  }

  void kick_end_(End e, double dt) {
    EndState& s = end_(e);
    const int i = node_(e);
    const double m = mass_[i], f = f_[i], v = v_[i];
    switch (s.kind) {
      case EndKind::coupled: return;  // BarSystem does it
      case EndKind::free:
      case EndKind::force: {
        double fe = s.kind == EndKind::free ? 0.0 : s.function ? s.function(t_) : s.force;
        if (s.blend_pending) {
          fe = 0.5 * (s.previous_force + fe);
          s.blend_pending = false;
        }
        set_end_update_(e, v + dt * (f + fe) / m, fe, dt);
        return;
      }
      case EndKind::velocity: {
        // Release once the last sample (taken at t − Δt/2) was at or past the release time.
        if (t_ - 0.5 * last_dt_ >= s.release_time) {
          // No blend: the source force is a reaction, not a held load; with v back to 0 for
          // a full step the end cell is unstrained and the free end starts consistently.
          replace_end_(e, EndState{});
          kick_end_(e, dt);
          return;
        }
        const double v_new = s.function(t_ + 0.5 * dt);
        set_end_update_(e, v_new, m * (v_new - v) / dt - f, dt);
        return;
      }
      case EndKind::dashpot: {
        // m (v⁺ − v⁻)/Δt = f − Z (v⁻ + v⁺)/2, solved for v⁺.
        const double z = s.impedance;
        const double v_new = (v * (m / dt - 0.5 * z) + f) / (m / dt + 0.5 * z);
        const double v_bar = 0.5 * (v + v_new);
        s.dissipated += z * v_bar * v_bar * dt;
        set_end_update_(e, v_new, -z * v_bar, dt);
        return;
      }
    }
  }

  // Interior kick, drift, clock, gauges.
  void finish_step_(double dt) {
    u_[0] += dt * v_[0];
    for (int i = 1; i < cells_; ++i) {
      v_[i] += dt * f_[i] * inv_mass_[i];
      u_[i] += dt * v_[i];
    }
    u_[cells_] += dt * v_[cells_];
    last_dt_ = dt;
    t_ += dt;
    ++steps_;
    for (auto& g : gauges_) g.record(steps_, t_, u_);
  }

  BarParams params_;
  std::string name_;
  int cells_ = 1;
  double dx_ = 0.0, c0_ = 0.0;
  double origin_ = 0.0;
  double stable_dt_ = 0.0, dt_ = 0.0, last_dt_ = 0.0;
  double t_ = 0.0;
  std::int64_t steps_ = 0;
  std::vector<double> area_, stiffness_, mass_, inv_mass_;
  std::vector<double> u_, v_, f_;
  EndState ends_[2];
  std::vector<Gauge> gauges_;
};

}  // namespace sfrcdem::shpb

#pragma once
// The one place where policies meet (docs/architecture.md §1):
//   Simulation<ContactLaws<L...>, Integrator, Boundaries...>
// One step:
//   integrator.pre_force → neighbour list rebuilt if some particle moved > skin/2 → forces
//   cleared → new contacts detected on the listed pairs → for each law, its force loop over
//   its own contacts (contacts whose law lets go are removed) → boundaries.apply →
//   integrator.post_force.
// Piece 1 of a ball–ball contact is the lower index, so results do not depend on the order
// in which pairs are found; forces are added in contact order, which is deterministic.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "sfrcdem/bond_installer.hpp"
#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/contact_geometry.hpp"
#include "sfrcdem/contact_set.hpp"
#include "sfrcdem/core/contact_list.hpp"
#include "sfrcdem/core/error.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/law_set.hpp"
#include "sfrcdem/core/parallel.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/neighbor/verlet_list.hpp"
#include "sfrcdem/observe/crack_log.hpp"
#include "sfrcdem/observe/energy_ledger.hpp"
#include "sfrcdem/observe/phase_times.hpp"
#include "sfrcdem/observe/progress.hpp"
#include "sfrcdem/observe/stability_guard.hpp"
#include "sfrcdem/energy_report.hpp"
#include "sfrcdem/simulation_checkpoint.hpp"
#include "sfrcdem/simulation_options.hpp"
#include "sfrcdem/time_step.hpp"

namespace sfrcdem {


template <class LawSet, class Integrator, class... Boundaries>
class Simulation;

template <ContactLaw... Laws, class Integ, class... Boundaries>
class Simulation<ContactLaws<Laws...>, Integ, Boundaries...> {
 public:
  using Store = core::ParticleStore;
  using Groups = core::GroupTable<Laws...>;
  static constexpr std::size_t law_count = sizeof...(Laws);
  static_assert(Integrator<Integ, Store>, "the integrator does not satisfy sfrcdem::Integrator");
  static_assert((Boundary<Boundaries, Store> && ...), "a boundary does not satisfy sfrcdem::Boundary");
  static_assert(((!Laws::bonded || BondedContactLaw<Laws>) && ...),
                "a law with bonded = true must satisfy sfrcdem::BondedContactLaw");

  Simulation(Store particles, Groups groups, Integ integrator, Boundaries... boundaries)
      : particles_(std::move(particles)),
        groups_(std::move(groups)),
        integrator_(std::move(integrator)),
        boundaries_(std::move(boundaries)...) {
    tallies_.resize(groups_.groups().size());
    max_reference_gap_ = 0.0;
    for_each_law([&]<std::size_t I>() {
      using L = std::tuple_element_t<I, std::tuple<Laws...>>;
      for (const auto& p : groups_.template params<I>()) max_reference_gap_ = std::max(max_reference_gap_, L::reference_gap(p));
    });
    for (std::size_t i = 0; i < particles_.size(); ++i) (void)groups_.group(particles_.phase[i], particles_.phase[i]);
    std::vector<std::string> names;
    for (const core::GroupEntry& g : groups_.groups()) names.push_back(g.name);
    cracks_.set_groups(std::move(names));
    reset_phase_times();
  }

  // ---- access ---------------------------------------------------------------------------
  Store& particles() { return particles_; }
  const Store& particles() const { return particles_; }
  const Groups& groups() const { return groups_; }
  Integ& integrator() { return integrator_; }
  const Integ& integrator() const { return integrator_; }
  SimulationOptions& options() { return options_; }
  template <std::size_t I>
  auto& boundary() { return std::get<I>(boundaries_); }
  template <std::size_t I>
  const auto& boundary() const { return std::get<I>(boundaries_); }
  template <class B>
  B& boundary() { return std::get<B>(boundaries_); }
  template <class B>
  const B& boundary() const { return std::get<B>(boundaries_); }
  template <class L>
  const core::ContactList<L>& contacts() const { return contacts_.template list<core::law_index<L, Laws...>()>(); }
  template <class L>
  core::ContactList<L>& contacts() { return contacts_.template list<core::law_index<L, Laws...>()>(); }
  template <class L>
  const typename L::Params& params_of(std::size_t c) const {
    constexpr std::size_t I = core::law_index<L, Laws...>();
    return groups_.template params<I>()[contacts_.template list<I>().params[c]];
  }
  /// Calls f.template operator()<L>(contact list, parameter sets) for every law L, in law order
  /// (observers that read every contact: stress, force field).
  template <class F>
  void visit_contact_lists(F&& f) const {
    for_each_law([&]<std::size_t I>() {
      using L = std::tuple_element_t<I, std::tuple<Laws...>>;
      f.template operator()<L>(contacts_.template list<I>(), groups_.template params<I>());
    });
  }
  /// Calls f(boundary) for every boundary, in declaration order.
  template <class F>
  void visit_boundaries(F&& f) const {
    std::apply([&](const auto&... b) { (f(b), ...); }, boundaries_);
  }
  const neighbor::VerletList& neighbors() const { return neighbors_; }
  /// Wall time per phase of step() since the last reset, while options().time_phases is on.
  const observe::PhaseTimes& phase_times() const { return phase_times_; }
  void reset_phase_times() {
    phase_times_ = {};
    for_each_law([&]<std::size_t I>() {
      phase_times_.law_names.emplace_back(std::tuple_element_t<I, std::tuple<Laws...>>::name);
    });
    phase_times_.law_seconds.assign(law_count, 0.0);
  }
  const observe::CrackLog& cracks() const { return cracks_; }
  /// Times a contact list was put back in particle order in this process (informational).
  std::uint64_t contact_sorts() const { return contact_sorts_; }

  /// Intact bonds per contact group (indexed like groups().groups()).
  std::vector<std::size_t> bond_count_by_group() const { return contacts_.bond_count_by_group(groups_.groups().size()); }
  /// Contacts per contact group, bonded or not (the residual-contact ratio compares these).
  std::vector<std::size_t> contact_count_by_group() const {
    return contacts_.contact_count_by_group(groups_.groups().size());
  }
  /// Number of intact bonds (all bonded laws).
  std::size_t bond_count() const { return contacts_.bond_count(); }

  // ---- bonds ----------------------------------------------------------------------------
  /// Installs a bond between particles a and b with the bonded law of their group (PFC `bond`):
  /// stress free at the current configuration, whatever the gap. An unbonded contact of the
  /// pair is replaced. Throws if the group has no bonded law.
  void install_bond(std::uint32_t a, std::uint32_t b) {
    if (neighbors_.needs_rebuild(particles_)) rebuild(0.0);
    install_bond_on_current_list(a, b);
  }

  /// Installs a bond on each listed pair, as install_bond does, with one neighbour-list check for
  /// all of them (the check is O(N), and a specimen installs O(N) bonds).
  void install_bonds(std::span<const std::pair<std::uint32_t, std::uint32_t>> pairs) {
    if (neighbors_.needs_rebuild(particles_)) rebuild(0.0);
    for (const auto& [a, b] : pairs) install_bond_on_current_list(a, b);
  }

  /// Installs bonds on every pair whose gap is ≤ `gap_tolerance` [m] and whose group has a
  /// bonded law and passes `select(group_index)`. Returns the number installed.
  template <class Select>
  std::size_t install_bonds(double gap_tolerance, Select&& select) {
    return BondInstaller<Simulation>::install_within(*this, gap_tolerance, std::forward<Select>(select));
  }
  std::size_t install_bonds(double gap_tolerance) {
    return install_bonds(gap_tolerance, [](std::uint32_t) { return true; });
  }

  // ---- clumps ---------------------------------------------------------------------------
  /// Turns clump b into free balls in place (positions, velocities and spins kept; each ball
  /// gets the mass of its own sphere at `density`), e.g. a rigid fibre before it is bonded
  /// into a flexible cluster. Returns the particle range [first, first + count).
  std::pair<std::size_t, std::size_t> dissolve_clump(std::size_t b, double density) {
    const auto range = particles_.dissolve_clump(b, density);
    neighbors_.invalidate();
    return range;
  }
  double time() const { return time_; }
  std::uint64_t step_count() const { return steps_; }
  std::size_t contact_count() const { return contacts_.size(); }

  // ---- stepping -------------------------------------------------------------------------
  void step(double dt) {
    if (!(dt > 0) || !std::isfinite(dt)) throw InputError("time step must be > 0 and finite, got " + detail::format_value(dt));
    if (!ledger_started_) start(dt);
    integrator_.set_threads(core::threads_used(options_.threads));
    std::apply([&](auto&... b) { (b.set_threads(core::threads_used(options_.threads)), ...); }, boundaries_);
    using Phase = observe::PhaseTimes::Phase;
    clock_.begin(options_.time_phases);
    integrator_.pre_force(particles_, dt);
    time_ += dt;
    ++steps_;
    clock_.lap(phase_times_, Phase::integrate);
    if (list_is_stale(dt)) rebuild(dt);
    clock_.lap(phase_times_, Phase::neighbors);
    if constexpr (Integ::clears_forces) particles_.clumps.clear_direct();
    else particles_.clear_forces();
    clock_.lap(phase_times_, Phase::integrate);
    detect_new_contacts(dt);
    clock_.lap(phase_times_, Phase::detect);
    for_each_law([&]<std::size_t I>() { law_forces<I>(dt); });
    std::apply([&](auto&... b) { (b.apply(particles_, time_, dt), ...); }, boundaries_);
    clock_.lap(phase_times_, Phase::boundaries);
    integrator_.post_force(particles_, dt);
    clock_.lap(phase_times_, Phase::integrate);
    if (clock_.running()) ++phase_times_.steps;
    clock_.stop();
  }

  /// Runs `steps` steps of `dt` after checking dt against the stable time step.
  template <class Observer>
  void run(std::size_t steps, double dt, Observer&& observer) {
    check_time_step(dt);
    observe::Progress progress(options_.progress);
    progress.start(steps);
    for (std::size_t s = 0; s < steps; ++s) {
      step(dt);
      clock_.begin(options_.time_phases);
      observer(*this);
      clock_.lap(phase_times_, observe::PhaseTimes::observers);
      clock_.stop();
      progress.update(s + 1, time_);
    }
  }
  void run(std::size_t steps, double dt) {
    run(steps, dt, [](const Simulation&) {});
  }

  // ---- time step ------------------------------------------------------------------------
  /// dt_crit from the current contacts, walls included (time_step.hpp).
  TimeStepEstimate critical_time_step() const { return estimate_critical_time_step(*this); }

  /// Throws SimulationError naming the limiting particle if dt > safety·dt_crit.
  void check_time_step(double dt) const {
    const TimeStepEstimate e = critical_time_step();
    const double limit = options_.time_step_safety * e.critical;
    if (dt > limit) {
      throw SimulationError(observe::describe_particle(*this, e.particle) + ": time step " + detail::format_value(dt) +
                            " s is above the stable limit " + detail::format_value(limit) + " s (" +
                            detail::format_value(options_.time_step_safety) + " x critical " +
                            detail::format_value(e.critical) + " s, " +
                            (e.rotational ? "rotational" : "translational") +
                            " degree of freedom): reduce the time step or use density scaling");
    }
  }

  /// Throws SimulationError, naming the particle or contact, if a stability guard fails
  /// (observe/stability_guard.hpp); the drivers call it before writing a checkpoint, so a
  /// checkpoint always holds a state that passed them. dt: the step in use [s].
  void check_stability(double dt) const { observe::check_stability(*this, options_.guards, dt); }

  // ---- energy ---------------------------------------------------------------------------
  /// The energy ledger now (energy_report.hpp).
  observe::EnergyReport energy() const { return assemble_energy_report(*this); }
  /// What the ledger reads besides the state: the energy at its start, whether it has started,
  /// and each contact group's dissipation tally so far.
  double initial_energy() const { return initial_energy_; }
  bool ledger_started() const { return ledger_started_; }
  const std::vector<contact::EnergyTally>& dissipated_by_group() const { return tallies_; }

  // ---- checkpoint -----------------------------------------------------------------------
  /// Writes the whole state needed to resume bit for bit (io/checkpoint.hpp writes it to a file
  /// atomically). The reader must be a Simulation of the same type, group table and boundaries.
  template <class Writer>
  void save(Writer& w) const {
    SimulationCheckpoint<Simulation>::save(*this, w);
  }
  template <class Reader>
  void load(Reader& r) {
    SimulationCheckpoint<Simulation>::load(*this, r);
  }

  // ---- memory ---------------------------------------------------------------------------
  std::size_t bytes() const {
    std::size_t b = particles_.bytes() + neighbors_.bytes() + contacts_.bytes();
    std::apply([&](const auto&... w) { ((b += w.bytes()), ...); }, boundaries_);
    b += chunk_tallies_.capacity() * sizeof(contact::EnergyTally);
    for (const auto& s : seams_) b += s.mark.capacity() * sizeof(std::uint32_t);
    for (const auto& f : found_) b += f.capacity() * sizeof(f[0]);
    for (const auto& w : task_work_)
      b += sizeof(w) + w.kept.capacity() * sizeof(KeptLoad) + w.removed.capacity() * sizeof(std::size_t) +
           w.cracked.capacity() * sizeof(w.cracked[0]);
    return b;
  }

 private:
  template <class>
  friend struct SimulationCheckpoint;
  template <class>
  friend struct BondInstaller;
  using Contacts = ContactSet<Laws...>;

  void install_bond_on_current_list(std::uint32_t a, std::uint32_t b) { BondInstaller<Simulation>::install(*this, a, b); }

  template <class F>
  static void for_each_law(F&& f) {
    Contacts::for_each_law(std::forward<F>(f));
  }
  template <class F>
  static void dispatch_law(std::size_t law, F&& f) {
    Contacts::dispatch_law(law, std::forward<F>(f));
  }

  /// Names the law set and the sizes of their states, so a checkpoint from another build or
  /// another simulation type is refused with a clear message.
  static std::string checkpoint_signature() {
    std::string s = "sfrcdem-checkpoint-1";
    ((s += ":" + std::string(Laws::name) + "/" + std::to_string(sizeof(typename Laws::State))), ...);
    return s + ":" + Integ::name;
  }

  /// Before the first step: forces of the initial configuration (contacts found and loaded
  /// with zero increments: nothing has moved yet), so that the first half-kick of velocity
  /// Verlet uses F⁰ and the centred-difference scheme can take v^{½} = v⁰ + ½dt·F⁰/m
  /// (without these the schemes drop to first order). The ledger starts after this, from the
  /// kinetic and strain energy of the initial state.
  void start(double dt) {
    ledger_started_ = true;
    if (neighbors_.needs_rebuild(particles_)) rebuild(dt);
    particles_.clear_forces();
    const std::vector<contact::EnergyTally> kept = tallies_;
    kinematic_scale_ = 0.0;
    // Stress-free bonding takes the configuration as built for the zero-force reference of every
    // contact: the unbonded ones found now (aggregate–fibre, fibre–fibre, ...) start at rest too.
    start_at_rest_ = options_.bond_install == contact::BondInstall::stress_free;
    detect_new_contacts(dt);
    start_at_rest_ = false;
    for_each_law([&]<std::size_t I>() { law_forces<I>(dt); });
    std::apply([&](auto&... b) {
      (b.prime(particles_, dt), ...);
    }, boundaries_);
    kinematic_scale_ = 1.0;
    tallies_ = kept;  // onset bookings of the priming pass are not energy flows
    integrator_.start(particles_, dt);
    const observe::EnergyReport r = energy();
    initial_energy_ = r.kinetic + r.strain;
  }

  contact::ContactGeometry geometry(std::uint32_t a, std::uint32_t b, double dt) const {
    contact::ContactGeometry g;
    fill_geometry(a, b, dt, g);
    return g;
  }
  /// The same written in place (every field), so a block of contacts needs no copy.
  void fill_geometry(std::uint32_t a, std::uint32_t b, double dt, contact::ContactGeometry& g) const {
    const Store& p = particles_;
    const Vec3 xa = p.position(a), xb = p.position(b);
    const Vec3 d = xb - xa;
    const double dist = d.norm();
    g.normal = dist > 0 ? (d * (1.0 / dist)).eval() : Vec3::UnitZ().eval();
    g.radius1 = p.radius[a];
    g.radius2 = p.radius[b];
    g.gap = dist - g.radius1 - g.radius2;
    g.point = xa + (g.radius1 + 0.5 * g.gap) * g.normal;
    const Vec3 wa = p.angular_velocity(a), wb = p.angular_velocity(b);
    const Vec3 v_rel = (p.velocity(b) + wb.cross(g.point - xb)) - (p.velocity(a) + wa.cross(g.point - xa));
    const double h = kinematic_scale_ * dt;
    g.displacement_increment = v_rel * h;
    g.rotation_increment = (wb - wa) * h;
    g.twist_angle = 0.5 * h * (wa + wb).dot(g.normal);
    const double inv = p.inv_mass[a] + p.inv_mass[b];
    g.effective_mass = inv > 0 ? 1.0 / inv : 0.5 * (p.inertial_mass(a) + p.inertial_mass(b));
  }

  /// No particle can have moved more than the accumulated max|v|·dt since the last build; while
  /// that bound stays under skin/2 the list is valid without looking at positions. Clumps place
  /// their pebbles directly, so with clumps the exact displacement check is used.
  bool list_is_stale(double dt) {
    if (particles_.clumps.size() == 0 && neighbors_.particle_count() == particles_.size() &&
        neighbors_.builds() > 0) {
      drift_bound_ += std::sqrt(integrator_.max_speed_squared()) * dt;
      if (drift_bound_ <= 0.5 * neighbors_.skin()) return false;
      // The bound is loose: confirm with positions.
      return neighbors_.needs_rebuild(particles_, core::threads_used(options_.threads));
    }
    return neighbors_.needs_rebuild(particles_, core::threads_used(options_.threads));
  }

  void rebuild(double dt) {
    drift_bound_ = 0.0;
    if (steps_ > 1 && dt > 0) check_stability(dt);
    else particles_.check_finite();
    if (options_.skin <= 0) options_.skin = neighbor::default_skin(particles_);
    neighbors_.set_skin(options_.skin);
    neighbors_.build(particles_, neighbor::same_clump(particles_), core::threads_used(options_.threads));
    contacts_.reset_slots(neighbors_.pair_count());
    for_each_law([&]<std::size_t I>() {  // every contact has its own pair, so its own slot
      const auto& cl = contacts_.template list<I>();
      core::for_each_chunk(core::chunk_count(cl.size()), options_.threads, [&](std::size_t k) {
        for (std::size_t c = k * core::kChunkSize; c < std::min(cl.size(), (k + 1) * core::kChunkSize); ++c)
          contacts_.template attach<I>(c, neighbors_.find(cl.i[c], cl.j[c]));
      });
    });
    std::apply([&](auto&... b) {
      (b.on_neighbor_rebuild(particles_, options_.skin), ...);
    }, boundaries_);
    if (options_.check_time_step && steps_ > 1) check_time_step(dt);
  }

  void detect_new_contacts(double dt) {
    const std::size_t n = neighbors_.particle_count();
    if (core::threads_used(options_.threads) == 1) {
      find_new_pairs(0, n, [&](std::uint32_t a, std::uint32_t b, std::uint32_t k) { create_contact(a, b, k, dt); });
      return;
    }
    // Found by particle chunk in parallel, created in the serial order (creation appends).
    const std::size_t chunks = core::chunk_count(n);
    if (found_.size() < chunks) found_.resize(chunks);
    core::for_each_chunk(chunks, options_.threads, [&](std::size_t k) {
      found_[k].clear();
      find_new_pairs(k * core::kChunkSize, std::min(n, (k + 1) * core::kChunkSize),
                     [&](std::uint32_t a, std::uint32_t b, std::uint32_t slot) { found_[k].push_back({a, b, slot}); });
    });
    for (std::size_t k = 0; k < chunks; ++k)
      for (const auto& f : found_[k]) create_contact(f[0], f[1], f[2], dt);
  }
  /// Listed pairs of particles [first, last) without a contact whose spheres (widened by the
  /// largest reference gap) touch.
  template <class Found>
  void find_new_pairs(std::size_t first, std::size_t last, Found&& found) const {
    const Store& p = particles_;
    const auto& offsets = neighbors_.offsets();
    const auto& nbr = neighbors_.neighbors();
    const double reach_extra = max_reference_gap_;
    for (std::size_t a = first; a < last; ++a) {
      const double xa = p.x[a], ya = p.y[a], za = p.z[a], ra = p.radius[a] + reach_extra;
      for (std::uint32_t k = offsets[a]; k < offsets[a + 1]; ++k) {
        if (!contacts_.slot_free(k)) continue;
        const std::uint32_t b = nbr[k];
        const double dx = p.x[b] - xa, dy = p.y[b] - ya, dz = p.z[b] - za;
        const double reach = ra + p.radius[b];
        if (dx * dx + dy * dy + dz * dz > reach * reach) continue;
        found(static_cast<std::uint32_t>(a), b, k);
      }
    }
  }

  void create_contact(std::uint32_t a, std::uint32_t b, std::uint32_t slot, double dt) {
    const std::uint16_t pa = particles_.phase[a], pb = particles_.phase[b];
    const core::LawChoice choice = groups_.unbonded(pa, pb);
    const std::uint32_t group = groups_.group(pa, pb);
    const contact::ContactGeometry g = geometry(a, b, dt);
    dispatch_law(choice.law, [&]<std::size_t I>() {
      using L = std::tuple_element_t<I, std::tuple<Laws...>>;
      const auto& params = groups_.template params<I>()[choice.params];
      typename L::State s;
      // A bonded law's contact made by touching is unbonded (PFC pb_state 0).
      if constexpr (L::bonded) L::initialize_unbonded(params, g, s);
      else L::initialize(params, g, s);
      if (start_at_rest_) L::start_at_rest(params, g, s);
      if (!L::keeps_contact(params, g, s)) return;
      contacts_.template add<I>(a, b, group, choice.params, slot, s);
      changed_[I] = true;
    });
  }

  /// What one contact's force evaluation left for the scatter.
  enum class ContactOutcome : std::uint8_t { acting, released, cracked };
  struct ContactLoad {
    Vec3 force, torque_a, torque_b;
  };

  /// Each law's force loop. Contacts run in chunks (core/parallel.hpp) with a partial energy
  /// tally per chunk added in chunk order, so the ledger's sums do not depend on the thread
  /// count; forces and torques are added to the particles in contact order on every path.
  template <std::size_t I>
  void law_forces(double dt) {
    using L = std::tuple_element_t<I, std::tuple<Laws...>>;
    auto& cl = contacts_.template list<I>();
    const auto& params = groups_.template params<I>();
    Store& p = particles_;
    const std::size_t m = cl.size(), n_groups = tallies_.size(), chunks = core::chunk_count(m);
    const bool parallel = core::threads_used(options_.threads) > 1 && chunks > 1;
    // A bonded law fills `broken` on the step a bond breaks (one record per caller, reset after use).
    auto evaluate = [&](std::size_t c, const contact::ContactGeometry& g, contact::EnergyTally* tally,
                        ContactLoad& load, [[maybe_unused]] contact::BondBreak& broken) {
      const std::uint32_t a = cl.i[c], b = cl.j[c];
      const auto& prm = params[cl.params[c]];
      if (!L::keeps_contact(prm, g, cl.state[c])) {
        L::release(prm, g, cl.state[c], tally[cl.group[c]]);
        return ContactOutcome::released;
      }
      contact::ContactForce f;
      if constexpr (L::bonded) f = L::force(prm, g, cl.state[c], dt, tally[cl.group[c]], broken);
      else f = L::force(prm, g, cl.state[c], dt, tally[cl.group[c]]);
      // f acts on piece 2 (b); piece 1 (a) gets the opposite force and moment.
      load.force = f.force;
      load.torque_a = -f.moment - (g.point - p.position(a)).cross(f.force);
      load.torque_b = f.moment + (g.point - p.position(b)).cross(f.force);
      if constexpr (L::bonded)
        if (broken.pending) return ContactOutcome::cracked;
      return ContactOutcome::acting;
    };
    auto add_to_first = [&](std::uint32_t a, const ContactLoad& load) {
      p.fx[a] -= load.force.x(), p.fy[a] -= load.force.y(), p.fz[a] -= load.force.z();
      p.add_torque(a, load.torque_a);
    };
    auto add_to_second = [&](std::uint32_t b, const ContactLoad& load) {
      p.fx[b] += load.force.x(), p.fy[b] += load.force.y(), p.fz[b] += load.force.z();
      p.add_torque(b, load.torque_b);
    };
    // One thread's path: adds contact c's load to its particles at once, queues its removal or
    // logs its crack from `broken`, all in contact order.
    auto apply = [&](std::size_t c, ContactOutcome outcome, const ContactLoad& load,
                     [[maybe_unused]] const contact::BondBreak& broken) {
      if (outcome == ContactOutcome::released) {
        removals_.push_back(c);
        return;
      }
      const std::uint32_t a = cl.i[c], b = cl.j[c];
      if constexpr (L::bonded)
        if (outcome == ContactOutcome::cracked) log_crack<L>(broken, cl.state[c], geometry(a, b, dt), a, b, cl.group[c]);
      add_to_first(a, load);
      add_to_second(b, load);
    };
    auto add_chunk_tally = [&](const contact::EnergyTally* tally) {
      for (std::size_t g = 0; g < n_groups; ++g) tallies_[g] += tally[g];
    };
    removals_.clear();
    // Chunk blocks two tallies apart, so two threads never write one cache line.
    const std::size_t stride = n_groups + 2;
    chunk_tallies_.assign((parallel ? chunks : 1) * stride, contact::EnergyTally{});
    // The geometry of a block of contacts first, written in place, then their forces: the
    // geometry's square root and division of one contact overlap another's instead of heading
    // its force's dependency chain (W2 +9 %, W3 level). The geometry reads positions and
    // velocities only, so the same bits.
    constexpr std::size_t block = 8;
    auto for_each_block = [&](std::size_t first, std::size_t last, auto&& per_contact) {
      std::array<contact::ContactGeometry, block> g;
      for (std::size_t b0 = first; b0 < last; b0 += block) {
        const std::size_t b1 = std::min(last, b0 + block);
        for (std::size_t c = b0; c < b1; ++c) fill_geometry(cl.i[c], cl.j[c], dt, g[c - b0]);
        for (std::size_t c = b0; c < b1; ++c) per_contact(c, g[c - b0]);
      }
    };
    if (!parallel) {
      contact::BondBreak broken;
      for (std::size_t k = 0; k < chunks; ++k) {
        std::fill(chunk_tallies_.begin(), chunk_tallies_.end(), contact::EnergyTally{});
        for_each_block(k * core::kChunkSize, std::min(m, (k + 1) * core::kChunkSize),
                       [&](std::size_t c, const contact::ContactGeometry& g) {
                         ContactLoad load;
                         apply(c, evaluate(c, g, chunk_tallies_.data(), load, broken), load, broken);
                         broken.pending = false;
                       });
        add_chunk_tally(chunk_tallies_.data());
      }
      clock_.lap(phase_times_, observe::PhaseTimes::forces, I);
    } else {
      // Each thread takes an even share of the contact chunks, owns the particles its contacts
      // start from (mark_seams), and adds a contact's load to a particle at once when every
      // contact of that particle is its own: those adds come in contact order, as on one thread.
      // The particles that also have contacts on another thread (near the ranges' seams; many in
      // an unsorted list) are marked whenever the list changes; the loads of their contacts are
      // kept and added after the force pass by each particle's owner, again in contact order. So
      // every particle's sums are the serial bits, and only the seams' loads go through memory.
      const std::size_t tasks = static_cast<std::size_t>(core::threads_used(options_.threads));
      const std::size_t n = p.size();
      Seams& seams = seams_[I];
      // The split and the marks depend on the pairs alone: kept while the list is unchanged
      // (a bonded specimen's list changes only when a bond breaks).
      if (seams.revision != cl.revision() || seams.particles != n || seams.tasks != tasks) {
        seams.revision = cl.revision(), seams.particles = n, seams.tasks = tasks;
        mark_seams(cl, seams);
      }
      task_work_.resize(tasks);
      core::for_each_chunk(tasks, options_.threads, [&](std::size_t t) {
        TaskWork& work = task_work_[t];
        work.kept.clear(), work.removed.clear(), work.cracked.clear();
        contact::BondBreak broken;
        for (std::size_t k = seams.chunk[t]; k < seams.chunk[t + 1]; ++k) {
          contact::EnergyTally* tally = chunk_tallies_.data() + k * stride;
          for_each_block(k * core::kChunkSize, std::min(m, (k + 1) * core::kChunkSize),
                         [&](std::size_t c, const contact::ContactGeometry& g) {
                           ContactLoad load;
                           if (evaluate(c, g, tally, load, broken) == ContactOutcome::released) {
                             work.removed.push_back(c);
                             return;
                           }
                           if (broken.pending) work.cracked.push_back({c, broken}), broken.pending = false;
                           const std::uint32_t a = cl.i[c], b = cl.j[c];
                           const bool seam_a = seams.on_seam(a), seam_b = seams.on_seam(b);
                           // Off the seams a particle is this thread's, with all its contacts here.
                           if (!seam_a) add_to_first(a, load);
                           if (!seam_b) add_to_second(b, load);
                           if (seam_a || seam_b) work.kept.push_back({a, b, load});
                         });
        }
      });
      for (std::size_t k = 0; k < chunks; ++k) add_chunk_tally(chunk_tallies_.data() + k * stride);
      clock_.lap(phase_times_, observe::PhaseTimes::forces, I);
      core::for_each_chunk(tasks, options_.threads, [&](std::size_t t) {
        for (std::size_t u = 0; u < tasks; ++u)
          for (const KeptLoad& kept : task_work_[u].kept) {
            if (seams.owns(t, kept.a) && seams.on_seam(kept.a)) add_to_first(kept.a, kept.load);
            if (seams.owns(t, kept.b) && seams.on_seam(kept.b)) add_to_second(kept.b, kept.load);
          }
      });
      // Removals and cracks in contact order (the tasks' contact ranges follow one another).
      for (std::size_t t = 0; t < tasks; ++t) {
        removals_.insert(removals_.end(), task_work_[t].removed.begin(), task_work_[t].removed.end());
        if constexpr (L::bonded)
          for (const auto& [c, record] : task_work_[t].cracked)
            log_crack<L>(record, cl.state[c], geometry(cl.i[c], cl.j[c], dt), cl.i[c], cl.j[c], cl.group[c]);
      }
    }
    // Back to front, so indices still to be removed are not moved by an earlier swap.
    for (auto it = removals_.rbegin(); it != removals_.rend(); ++it) contacts_.template remove<I>(*it);
    // Swap-removals and appended contacts scramble the list; once an eighth of it is out of
    // particle order it is sorted back, so a contact chunk keeps touching one range of particles
    // (cache lines stay on one core; two threads gain). Not in a loose packing (fewer contacts
    // than a quarter of the particles: few, short-lived contacts, where sorting costs more than
    // it saves). The test reads the list alone, so a resumed run sorts when the uninterrupted
    // one does.
    if ((!removals_.empty() || changed_[I]) && 4 * cl.size() >= p.size() && 8 * cl.out_of_order() > cl.size()) {
      contacts_.template sort_by_pair<I>();
      ++contact_sorts_;
    }
    changed_[I] = false;
    clock_.lap(phase_times_, observe::PhaseTimes::scatter);
  }

  /// Which contact chunks each thread of the force pass takes, and which particles lie on a
  /// seam: touched by a contact of another thread's chunks (law_forces, several threads).
  struct Seams {
    std::vector<std::size_t> range;  ///< particles of thread t: [range[t], range[t + 1])
    std::vector<std::size_t> chunk;  ///< contact chunks of thread t: [chunk[t], chunk[t + 1])
    std::vector<std::uint32_t> mark;  ///< == stamp: the particle is on a seam (no clearing needed)
    std::uint32_t stamp = 0;
    std::uint64_t revision = 0;  ///< of the contact list the marks were made for
    std::size_t particles = 0, tasks = 0;

    bool owns(std::size_t t, std::uint32_t q) const { return q >= range[t] && q < range[t + 1]; }
    bool on_seam(std::uint32_t q) const { return mark[q] == stamp; }
  };
  template <class List>
  void mark_seams(const List& cl, Seams& seams) {
    const std::size_t tasks = seams.tasks, n = seams.particles, m = cl.size();
    const std::size_t chunks = core::chunk_count(m);
    seams.range.resize(tasks + 1);
    seams.chunk.resize(tasks + 1);
    // An even split of the contact chunks keeps the work balanced however unevenly the contacts
    // spread over the particles (a split at the integrator's particle bounds left one thread more
    // work in W4). Each thread owns the particles from the first piece of its first contact on:
    // in a sorted list, the particles its contacts start from, so the seams stay thin.
    seams.range[0] = 0, seams.range[tasks] = n;
    seams.chunk[0] = 0, seams.chunk[tasks] = chunks;
    for (std::size_t t = 1; t < tasks; ++t) {
      seams.chunk[t] = chunks * t / tasks;
      const std::size_t first = seams.chunk[t] * core::kChunkSize;
      seams.range[t] = std::max(seams.range[t - 1], first < m ? std::min<std::size_t>(n, cl.i[first]) : n);
    }
    if (++seams.stamp == 0) std::fill(seams.mark.begin(), seams.mark.end(), 0u), seams.stamp = 1;
    seams.mark.resize(n, 0u);
    core::for_each_chunk(tasks, options_.threads, [&](std::size_t t) {
      for (std::size_t c = seams.chunk[t] * core::kChunkSize; c < std::min(m, seams.chunk[t + 1] * core::kChunkSize); ++c)
        for (const std::uint32_t q : {cl.i[c], cl.j[c]})
          if (!seams.owns(t, q)) std::atomic_ref<std::uint32_t>(seams.mark[q]).store(seams.stamp, std::memory_order_relaxed);
    });
  }

  template <BondedContactLaw L>
  void log_crack(const contact::BondBreak& record, const typename L::State& s, const contact::ContactGeometry& g,
                 std::uint32_t a, std::uint32_t b, std::uint32_t group) {
    observe::CrackEvent e;
    e.step = steps_;
    e.time = time_;
    e.mode = record.mode;
    e.position = g.point;
    e.normal = g.normal;
    e.radius = L::bond_radius(s);
    e.particle1 = a, e.particle2 = b;
    e.body1 = particles_.body[a], e.body2 = particles_.body[b];
    e.phase1 = particles_.phase[a], e.phase2 = particles_.phase[b];
    e.group = group;
    e.sigma = record.sigma, e.tau = record.tau;
    e.strength = record.strength;
    e.energy = record.energy;
    cracks_.record(e);
  }

  Store particles_;
  Groups groups_;
  Integ integrator_;
  std::tuple<Boundaries...> boundaries_;
  Contacts contacts_;
  neighbor::VerletList neighbors_;
  std::vector<contact::EnergyTally> tallies_;  ///< per contact group
  std::vector<std::size_t> removals_;
  // Scratch of the parallel loops (not state: never saved, any content on entry).
  std::vector<contact::EnergyTally> chunk_tallies_;
  /// A contact's load kept for the particles on a seam (added after the force pass).
  struct KeptLoad {
    std::uint32_t a, b;
    ContactLoad load;
  };
  /// What one thread's contacts left for after the force pass, each list in contact order.
  struct TaskWork {
    std::vector<KeptLoad> kept;
    std::vector<std::size_t> removed;
    std::vector<std::pair<std::size_t, contact::BondBreak>> cracked;
  };
  std::vector<TaskWork> task_work_;
  std::array<Seams, law_count> seams_;  ///< per law
  std::vector<std::vector<std::array<std::uint32_t, 3>>> found_;
  SimulationOptions options_;
  observe::CrackLog cracks_;
  std::array<bool, law_count> changed_{};  ///< contacts created in this step's detection, per law
  std::uint64_t contact_sorts_ = 0;       ///< times a contact list was put back in particle order
  observe::PhaseTimes phase_times_;
  observe::PhaseClock clock_;
  double max_reference_gap_ = 0.0;
  bool start_at_rest_ = false;  ///< true while start() detects the first contacts of a stress-free run
  double kinematic_scale_ = 1.0;  ///< 0 while priming the initial forces
  double drift_bound_ = 0.0;      ///< Σ max|v|·dt since the last neighbour build [m]
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  bool ledger_started_ = false;
  double initial_energy_ = 0.0;
};

}  // namespace sfrcdem

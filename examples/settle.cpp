// settle — pour balls into a cylinder under gravity and let them come to rest.
// The smallest complete use of the engine: particle store, linear law through the group table,
// centred-difference integrator with local damping, a floor, the cylinder's inner wall, gravity,
// the energy ledger and the critical time step.
//
//   settle [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
// Writes DIR/results.json, DIR/energy.csv (ledger history) and DIR/particles.csv (final state).
// Default: data/settle_default_config.json (1,500 balls of 0.45–0.72 mm in a Ø37 mm cylinder).
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>

#include <sfrcdem/data/settle_default_config.hpp>
#include <sfrcdem/io/atomic_file.hpp>
#include <sfrcdem/io/energy_report_json.hpp>
#include <sfrcdem/io/json_params.hpp>
#include <sfrcdem/sfrcdem.hpp>

#include "example_cli.hpp"

using namespace sfrcdem;
using io::Json;

namespace {

int run(const examples::Options& opt) {
  const Json config = io::read_config(data::settle_default_config_json, opt.config_path);
  io::require_keys(config, "config", {"seed", "ball_count", "radius_min_m", "radius_max_m", "density_kg_m3",
                                      "cylinder_radius_m", "local_damping", "time_step_safety", "duration_s",
                                      "history_interval_steps", "contact"});
  const auto seed = io::read_integer<std::uint64_t>(io::required_member(config, "config", "seed"), "config.seed");
  const double n_balls = io::number(config, "config", "ball_count");
  const double r_min = io::number(config, "config", "radius_min_m");
  const double r_max = io::number(config, "config", "radius_max_m");
  const double density = io::number(config, "config", "density_kg_m3");
  const double cyl_r = io::number(config, "config", "cylinder_radius_m");
  const double alpha = io::number(config, "config", "local_damping");
  const double safety = io::number(config, "config", "time_step_safety");
  const double duration = io::number(config, "config", "duration_s");
  const double interval = io::number(config, "config", "history_interval_steps");
  require(n_balls >= 1 && n_balls == std::floor(n_balls), "config.ball_count", "a whole number >= 1", n_balls);
  require_positive("config.radius_min_m", r_min);
  require(r_max >= r_min, "config.radius_max_m", ">= radius_min_m", r_max);
  require_positive("config.density_kg_m3", density);
  require(cyl_r > 2 * r_max, "config.cylinder_radius_m", "> 2 radius_max_m", cyl_r);
  require(safety > 0 && safety <= 1, "config.time_step_safety", "in (0, 1]", safety);
  require_positive("config.duration_s", duration);
  require(interval >= 1, "config.history_interval_steps", ">= 1", interval);
  const contact::LinearParams lp = io::params_from_json<contact::LinearParams>(config.at("contact"), "config.contact");

  // Loose lattice of spacing 2·r_max inside the cylinder, radii uniform in [r_min, r_max].
  std::mt19937_64 rng(seed);
  auto uniform = [&] { return std::ldexp(static_cast<double>(rng() >> 11), -53); };
  core::ParticleStore store;
  const double s = 2.05 * r_max;
  const int per_side = static_cast<int>(std::floor(2 * (cyl_r - r_max) / s));
  for (int k = 0; store.size() < static_cast<std::size_t>(n_balls); ++k)
    for (int i = 0; i < per_side && store.size() < static_cast<std::size_t>(n_balls); ++i)
      for (int j = 0; j < per_side && store.size() < static_cast<std::size_t>(n_balls); ++j) {
        const Vec3 x(-cyl_r + r_max + (i + 0.5) * s, -cyl_r + r_max + (j + 0.5) * s, r_max + (k + 0.5) * s);
        if (std::hypot(x.x(), x.y()) > cyl_r - 1.01 * r_max) continue;
        core::BallSpec b;
        b.position = x;
        b.radius = r_min + (r_max - r_min) * uniform();
        b.density = density;
        b.velocity = Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5) * 0.02;
        store.add_ball(b);
      }
  core::GroupTable<contact::Linear> groups({"ball"});
  groups.set_unbonded<contact::Linear>(0, 0, lp);
  using Floor = boundary::PlaneWall<contact::Linear>;
  using Side = boundary::CylinderWall<contact::Linear>;
  Simulation<ContactLaws<contact::Linear>, integrator::CentralDifference, boundary::Gravity, Floor, Side> sim(
      std::move(store), std::move(groups), integrator::CentralDifference{alpha}, boundary::Gravity{},
      Floor(boundary::Plane{Vec3::Zero(), Vec3::UnitZ()}, lp, "floor"),
      Side(boundary::CylinderInside{Vec3::Zero(), Vec3::UnitZ(), cyl_r}, lp, "cylinder"));
  sim.options().progress = !opt.quiet;
  sim.options().time_step_safety = 1.0;

  // Stiffest possible contact sets dt: a smallest ball on a wall, k = π r_min² E*/r_min.
  const double m_min = density * 4.0 / 3.0 * std::numbers::pi * std::pow(r_min, 3);
  const double k_max = lp.effective_modulus > 0 ? std::numbers::pi * r_min * lp.effective_modulus
                                                : std::max(lp.normal_stiffness, lp.shear_stiffness);
  const double dt = safety * std::sqrt(0.4 * m_min / (k_max / lp.stiffness_ratio)) *
                    (std::sqrt(1 + lp.normal_damping_ratio * lp.normal_damping_ratio) - lp.normal_damping_ratio);
  const auto steps = static_cast<std::size_t>(std::ceil(duration / dt)), every = static_cast<std::size_t>(interval);

  std::ostringstream history;
  history << "step,time_s,kinetic_j,strain_j,slip_j,dashpot_j,local_damping_j,body_work_j,boundary_work_j,"
             "residual_j,contacts\n";
  sim.run(steps, dt, [&](const auto& s_) {
    if (s_.step_count() % every != 0 && s_.step_count() != steps) return;
    const auto e = s_.energy();
    history << s_.step_count() << ',' << s_.time() << ',' << e.kinetic << ',' << e.strain << ',' << e.slip << ','
            << e.dashpot << ',' << e.local_damping << ',' << e.body_work << ',' << e.boundary_work << ','
            << e.residual() << ',' << s_.contact_count() << '\n';
  });

  const auto& p = sim.particles();
  auto ball_volume = [&](std::size_t i) { return 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3); };
  double top = 0.0, volume = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.z[i] + p.radius[i]), volume += ball_volume(i);
  // Packing fraction of the lower 80 % of the bed (the free surface is ragged).
  const double z_cut = 0.8 * top;
  double inner = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) inner += p.z[i] < z_cut ? ball_volume(i) : 0.0;
  const auto e = sim.energy();
  const TimeStepEstimate dt_est = sim.critical_time_step();
  const double weight = volume * density * 9.81;

  Json results = {
      {"sfrcdem_version", version_string},
      {"config", config},
      {"ball_count", p.size()},
      {"threads_used", core::threads_used(opt.threads)},
      {"time_step_s", dt},
      {"critical_time_step_s", dt_est.critical},
      {"steps", sim.step_count()},
      {"simulated_time_s", sim.time()},
      {"bed_height_m", top},
      {"packing_fraction_lower_80_percent", inner / (std::numbers::pi * cyl_r * cyl_r * z_cut)},
      {"floor_force_n", -sim.template boundary<Floor>().force().z()},
      {"weight_n", weight},
      {"coordination_number", 2.0 * static_cast<double>(sim.contact_count()) / static_cast<double>(p.size())},
      {"energy_j", io::energy_report_json(e)},
  };
  std::ostringstream particles;
  particles << "x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    particles << p.x[i] << ',' << p.y[i] << ',' << p.z[i] << ',' << p.radius[i] << ',' << p.vx[i] << ','
              << p.vy[i] << ',' << p.vz[i] << '\n';
  const std::filesystem::path out(opt.out_dir);
  io::write_file_atomically(out / "energy.csv", history.str());
  io::write_file_atomically(out / "particles.csv", particles.str());
  io::write_file_atomically(out / "results.json", results.dump(2) + "\n");
  if (!opt.quiet) {
    std::printf("settled %zu balls: bed height %.4g m, floor force %.4g N vs weight %.4g N, ledger residual %.3g J\n",
                p.size(), top, results["floor_force_n"].get<double>(), weight, e.residual());
    std::printf("wrote %s/results.json, energy.csv, particles.csv\n", opt.out_dir.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::run_example("settle", data::settle_default_config_json, "out/settle", argc, argv, run);
}

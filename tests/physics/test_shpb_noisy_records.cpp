// Lab-like records made with sfrcdem's own bars (shpb/synthetic_record.hpp) through the record
// pipeline (shpb/records_pipeline.hpp; docs/shpb_records.md): the robust front, the three-wave
// result under noise, an offset, a spike and clipping, the old picker's failure on the same
// record, a simulation's own gauges through the same pipeline, and the dispersion correction.
#include <doctest/doctest.h>

#include "support/approx.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sfrcdem/shpb/dispersion.hpp"
#include "sfrcdem/shpb/records_pipeline.hpp"
#include "sfrcdem/shpb/synthetic_record.hpp"
#include "sfrcdem/shpb/wave_analysis.hpp"

using namespace sfrcdem::shpb;
using sfrcdem::testing::approx;

namespace {

// The record of examples/records: uniform noise in ±3 % of each channel's peak (RMS 1.7 %),
// ±2 % bending on the two gauges of a bar, offsets of 5–8 % of the incident channels' peak
// (12 and −8 mV against 0.16 V), and a 2 V spike on every channel 130 µs before the incident
// front, clipped at the recorder's ±0.5 V.
SyntheticShpbParams noisy(std::uint64_t seed) {
  SyntheticShpbParams p;
  p.noise_fraction = 0.03;
  p.bending_fraction = 0.02;
  p.offsets_v = {0.012, -0.008, 0.006, -0.010};
  p.spike_time = 120e-6;
  p.seed = seed;
  return p;
}

// The pipeline's setup for the synthetic channels (quarter bridges, compression negative).
RecordsSetup setup(const SyntheticShpbParams& p, double lowpass_hz) {
  RecordsSetup s;
  s.incident_bar = {p.bar_modulus, p.bar_density, p.bar_diameter, p.incident_length, p.incident_gauge, p.bar_poisson_ratio};
  s.transmitted_bar = {p.bar_modulus, p.bar_density, p.bar_diameter, p.transmitted_length, p.transmitted_gauge,
                       p.bar_poisson_ratio};
  GaugeChannel g;
  g.unit = ChannelUnit::volt;
  g.sign = -1.0;
  g.bridge = {BridgeKind::quarter, p.excitation_v, p.gain, p.gauge_factor, p.bar_poisson_ratio};
  const auto names = synthetic_channel_names();
  for (int i = 0; i < 4; ++i) {
    g.column = names[i];
    (i < 2 ? s.incident_channels : s.transmitted_channels).push_back(g);
    (i < 2 ? s.incident_contexts : s.transmitted_contexts)
        .push_back(std::string(i < 2 ? "incident_bar" : "transmitted_bar") + ".gauges[" + std::to_string(i % 2) + "]");
  }
  s.specimen = {p.specimen_diameter, p.specimen_length};
  s.conditioning.lowpass_cutoff = lowpass_hz;
  return s;
}

WaveAnalysisSetup wave_setup(const SyntheticShpbParams& p) {
  WaveAnalysisSetup w;
  w.incident_bar = {p.bar_modulus, p.bar_density, p.area_bar()};
  w.transmitted_bar = w.incident_bar;
  w.incident_gauge_to_specimen = p.incident_length - p.incident_gauge;
  w.incident_gauge_to_impact_end = p.incident_gauge;
  w.transmitted_gauge_to_specimen = p.transmitted_gauge;
  w.transmitted_gauge_to_far_end = p.transmitted_length - p.transmitted_gauge;
  w.specimen_area = p.area_specimen();
  w.specimen_length = p.specimen_length;
  return w;
}

using sfrcdem::testing::relative_error;

// Strain histories of a table's channels as a user would feed analyze_waves() directly:
// bridge-converted, signed and averaged, without conditioning.
StrainHistory naive_bar(const RecordTable& t, const std::vector<GaugeChannel>& chans) {
  StrainHistory h;
  h.time = t.columns[0];
  h.strain.assign(t.rows(), 0.0);
  for (const auto& c : chans) {
    const std::vector<double>& v = t.column(c.column, "test");
    for (std::size_t k = 0; k < t.rows(); ++k) h.strain[k] += c.strain(v[k]) / chans.size();
  }
  return h;
}

}  // namespace

TEST_CASE("noisy record: robust front within 2 samples, peak stress and strain rate as on the clean record") {
  const SyntheticShpbParams clean_params;
  const SyntheticShpbRun run = run_synthetic_shpb(clean_params);
  const double h = clean_params.stride * clean_params.time_step;
  // The clean gauges the old way (the trigger_fraction picker is exact there), and the
  // generator against its own specimen: f = 50 MPa reached at the designed 50 1/s.
  const WaveAnalysis old_clean = analyze_waves(run.incident_gauge, run.transmitted_gauge, wave_setup(clean_params));
  MESSAGE("clean record, analyze_waves: front ", old_clean.incident_arrival_time * 1e6, " us (x/c0 = ",
          run.incident_arrival * 1e6, " us), peak ", old_clean.three_wave.peak_stress / 1e6, " MPa, plateau rate ",
          old_clean.three_wave.plateau_strain_rate, " 1/s, max R ", old_clean.three_wave.max_equilibrium_factor);
  CHECK(old_clean.incident_arrival_time <= run.incident_arrival);
  CHECK(old_clean.incident_arrival_time > run.incident_arrival - h);
  CHECK(old_clean.three_wave.peak_stress == approx(clean_params.strength).epsilon(1e-3));
  CHECK(old_clean.three_wave.plateau_strain_rate == approx(clean_params.strain_rate).epsilon(5e-3));

  // The same clean record in volts through the pipeline, with the low-pass the noisy one needs
  // (20 kHz): the like-for-like reference for the noisy record.
  const RecordsSetup s = setup(clean_params, 20e3);
  const RecordsAnalysis clean = analyze_records(synthetic_record(clean_params, run), s);
  CHECK(clean.warnings.empty());
  CHECK(std::abs(clean.arrival_time - old_clean.incident_arrival_time) <= 1e-9);

  // The noisy record.
  const SyntheticShpbParams np = noisy(14);
  const RecordTable record = synthetic_record(np, run);
  const RecordsAnalysis a = analyze_records(record, s);
  const double front = (a.arrival_time - old_clean.incident_arrival_time) / h;
  const double peak = a.waves.three_wave.peak_stress, rate = a.strain_rate;
  MESSAGE("noisy record (seed 14): front ", front, " samples from the clean one; peak ", peak / 1e6, " MPa (",
          100 * (peak / clean.waves.three_wave.peak_stress - 1), " % from the clean record filtered alike, ",
          100 * (peak / old_clean.three_wave.peak_stress - 1), " % from its unfiltered analysis); plateau rate ", rate,
          " 1/s (", 100 * (rate / clean.strain_rate - 1), " %, ",
          100 * (rate / old_clean.three_wave.plateau_strain_rate - 1), " %)");
  CHECK(std::abs(front) <= 2.0 + 1e-9);
  CHECK(relative_error(peak, clean.waves.three_wave.peak_stress) <= 5e-3);
  CHECK(relative_error(rate, clean.strain_rate) <= 1e-2);
  // What the 20 kHz low-pass itself costs on this record (the clean record, filtered or not).
  MESSAGE("20 kHz low-pass on the clean record: peak ", 100 * (clean.waves.three_wave.peak_stress / old_clean.three_wave.peak_stress - 1),
          " %, plateau rate ", 100 * (clean.strain_rate / old_clean.three_wave.plateau_strain_rate - 1), " %");
  CHECK(relative_error(peak, old_clean.three_wave.peak_stress) <= 1e-2);
  CHECK(relative_error(rate, old_clean.three_wave.plateau_strain_rate) <= 3e-2);
  // Nothing silent: the clipped spike is reported on every channel with its time, and the
  // trigger_fraction pick that the noise would have given.
  int clipped = 0;
  bool trigger_warning = false;
  for (const auto& w : a.warnings) {
    if (w.find("is clipped at 0.5") != std::string::npos && w.find("from t = 0.00012 s") != std::string::npos &&
        w.find("before the incident front, outside the analysis windows") != std::string::npos)
      ++clipped;
    trigger_warning = trigger_warning || w.find("the trigger_fraction picker") == 0;
  }
  CHECK(clipped == 4);
  CHECK(trigger_warning);
  // Offsets and noise are measured: the baselines are the offsets, the noise ~ ±3 % of the peak.
  CHECK(a.channels[0].baseline == approx(0.012).epsilon(0.02));
  CHECK(a.channels[1].baseline == approx(-0.008).epsilon(0.03));

  // The old picker on the same record: fooled, and so is the result.
  const StrainHistory ni = naive_bar(record, s.incident_channels), nt = naive_bar(record, s.transmitted_channels);
  const WaveAnalysis fooled = analyze_waves(ni, nt, wave_setup(np));
  MESSAGE("the trigger_fraction picker on the noisy record: front ",
          (fooled.incident_arrival_time - old_clean.incident_arrival_time) / h, " samples from the clean one; peak ",
          fooled.three_wave.peak_stress / 1e6, " MPa (", 100 * (fooled.three_wave.peak_stress / old_clean.three_wave.peak_stress - 1),
          " %); on the conditioned record it picks ", (a.trigger_fraction_arrival - old_clean.incident_arrival_time) / h,
          " samples from it");
  // (It takes the spike for the front. With this layout the 401 µs window still holds the
  // loading, so the result survives; with a shorter window or an earlier spike it would not.)
  CHECK(std::abs(fooled.incident_arrival_time - old_clean.incident_arrival_time) > 50 * h);
  CHECK(std::abs(a.trigger_fraction_arrival - old_clean.incident_arrival_time) > 50 * h);

  // Not one lucky seed: 40 noise realisations.
  std::vector<double> fronts, peaks, rates;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const RecordsAnalysis r = analyze_records(synthetic_record(noisy(seed), run), s);
    fronts.push_back(std::abs(r.arrival_time - old_clean.incident_arrival_time) / h);
    peaks.push_back(relative_error(r.waves.three_wave.peak_stress, clean.waves.three_wave.peak_stress));
    rates.push_back(relative_error(r.strain_rate, clean.strain_rate));
  }
  auto quantile = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * (v.size() - 1))];
  };
  MESSAGE("40 seeds: front error max ", quantile(fronts, 1.0), " samples; peak error median ", 100 * quantile(peaks, 0.5),
          " %, 90th percentile ", 100 * quantile(peaks, 0.9), " %, max ", 100 * quantile(peaks, 1.0),
          " %; rate error median ", 100 * quantile(rates, 0.5), " %, 90th percentile ", 100 * quantile(rates, 0.9),
          " %, max ", 100 * quantile(rates, 1.0), " %");
  CHECK(quantile(fronts, 1.0) <= 2.0 + 1e-9);
  CHECK(quantile(peaks, 0.9) <= 5e-3);
  CHECK(quantile(rates, 0.9) <= 1e-2);
}

TEST_CASE("a simulation's own gauges go through the same pipeline, and a clipped pulse is flagged") {
  const SyntheticShpbParams p;
  const SyntheticShpbRun run = run_synthetic_shpb(p);
  // gauges.csv as the shpb example writes it: strains, compression positive.
  RecordTable sim;
  sim.source = "gauges.csv";
  sim.names = {"time_s", "incident_gauge_strain", "transmitted_gauge_strain"};
  sim.columns = {run.incident_gauge.time, run.incident_gauge.strain, run.transmitted_gauge.strain};
  for (std::size_t k = 0; k < run.incident_gauge.size(); ++k) sim.lines.push_back(static_cast<int>(k) + 2);
  RecordsSetup s = setup(p, 0.0);
  GaugeChannel g;
  g.column = "incident_gauge_strain";
  s.incident_channels = {g};
  g.column = "transmitted_gauge_strain";
  s.transmitted_channels = {g};
  s.incident_contexts = {"incident_bar.gauges[0]"};
  s.transmitted_contexts = {"transmitted_bar.gauges[0]"};
  const RecordsAnalysis a = analyze_records(sim, s);
  const WaveAnalysis direct = analyze_waves(run.incident_gauge, run.transmitted_gauge, wave_setup(p));
  MESSAGE("simulated gauges: pipeline peak ", a.waves.three_wave.peak_stress / 1e6, " MPa, rate ", a.strain_rate,
          " 1/s; analyze_waves ", direct.three_wave.peak_stress / 1e6, " MPa, ", direct.three_wave.plateau_strain_rate, " 1/s");
  CHECK(a.warnings.empty());
  CHECK(a.arrival_time == approx(direct.incident_arrival_time).epsilon(1e-12));
  CHECK(a.waves.three_wave.peak_stress == approx(direct.three_wave.peak_stress).epsilon(1e-9));
  CHECK(a.strain_rate == approx(direct.three_wave.plateau_strain_rate).epsilon(1e-9));
  CHECK(a.waves.three_wave.time_at_peak == approx(direct.three_wave.time_at_peak).epsilon(1e-9));
  CHECK(a.waves.two_wave.peak_stress == approx(direct.two_wave.peak_stress).epsilon(1e-9));

  // A recorder range that clips the incident pulse's top on one channel: named, with the time,
  // and said to affect the result.
  SyntheticShpbParams q = noisy(3);
  RecordTable t = synthetic_record(q, run);
  std::vector<double>& ch = t.columns[2];  // incident_b_v; compression is negative volts
  const double level = 0.8 * *std::min_element(ch.begin(), ch.end());
  for (double& v : ch) v = std::max(v, level);
  const RecordsAnalysis c = analyze_records(t, setup(q, 20e3));
  bool named = false;
  for (const auto& w : c.warnings) {
    if (w.find("incident_b_v") != std::string::npos) MESSAGE(w);
    named = named || (w.find("incident_bar.gauges[1]: channel \"incident_b_v\" is clipped") == 0 &&
                      w.find("(its smallest value") != std::string::npos &&
                      w.find("inside the incident wave's window: the result is affected") != std::string::npos);
  }
  CHECK(named);
}

TEST_CASE("dispersion correction restores the face waves of a record dispersed by the bars' Pochhammer-Chree relation") {
  // The clean run, recorded from 500 µs before the impact (the bars at rest) to 1.5 ms. Made
  // dispersive as the Ø20 mm titanium bars (ν = 0.34) would make it: the reflected and
  // transmitted waves propagated forward from the faces to the gauges (x_I, x_T); the incident
  // wave at the gauge is the face wave propagated back over x_I (the wave that arrives at the
  // face with the 1-D shape). The pipeline with the correction must return the clean waves.
  const SyntheticShpbParams p;
  SyntheticShpbRun run = run_synthetic_shpb(p);
  const double h = run.incident_gauge.mean_interval();
  for (StrainHistory* g : {&run.incident_gauge, &run.transmitted_gauge}) {
    StrainHistory e;
    const int m = static_cast<int>(std::lround(500e-6 / h));
    for (int k = m; k > 0; --k) e.append(g->time.front() - k * h, 0.0);
    for (std::size_t k = 0; k < g->size(); ++k) e.append(g->time[k], g->strain[k]);
    *g = e;
  }
  const double xi = p.incident_length - p.incident_gauge, xt = p.transmitted_gauge;
  const DispersiveBar bar{p.wave_speed(), p.bar_diameter, p.bar_poisson_ratio};
  const PochhammerChree relation(p.bar_poisson_ratio, 20.0);
  const double split = run.incident_arrival + 2 * xi / p.wave_speed() - 3 * h;
  std::vector<double> inc(run.incident_gauge.size(), 0.0), ref(inc.size(), 0.0);
  for (std::size_t k = 0; k < inc.size(); ++k) (run.incident_gauge.time[k] < split ? inc[k] : ref[k]) = run.incident_gauge.strain[k];
  inc = propagate_dispersive(inc, h, -xi, bar, relation);
  ref = propagate_dispersive(ref, h, xi, bar, relation);
  const std::vector<double> tra = propagate_dispersive(run.transmitted_gauge.strain, h, xt, bar, relation);
  RecordTable clean, dispersed;
  clean.names = dispersed.names = {"time_s", "incident", "transmitted"};
  clean.source = "clean";
  dispersed.source = "dispersed";
  clean.columns = {run.incident_gauge.time, run.incident_gauge.strain, run.transmitted_gauge.strain};
  dispersed.columns = {run.incident_gauge.time, inc, tra};
  for (std::size_t k = 0; k < inc.size(); ++k) dispersed.columns[1][k] += ref[k];
  for (std::size_t k = 0; k < inc.size(); ++k) clean.lines.push_back(int(k) + 2), dispersed.lines.push_back(int(k) + 2);
  RecordsSetup s = setup(p, 0.0);
  GaugeChannel g;
  g.column = "incident";
  s.incident_channels = {g};
  g.column = "transmitted";
  s.transmitted_channels = {g};
  s.incident_contexts = {"incident_bar.gauges[0]"};
  s.transmitted_contexts = {"transmitted_bar.gauges[0]"};
  const RecordsAnalysis ref_a = analyze_records(clean, s);
  const RecordsAnalysis raw = analyze_records(dispersed, s);
  s.dispersion_correction = true;
  const RecordsAnalysis cor = analyze_records(dispersed, s);
  CHECK(cor.dispersion_corrected);
  // The three face waves against the clean ones over the loading (τ in [0, 300] µs), at the
  // same absolute face time (the two picks may differ by a sample; the waves do not).
  auto worst = [&](const RecordsAnalysis& r) {
    double e = 0.0;
    auto at = [&](const WaveAnalysis& w, const std::vector<double>& v, double tau) {
      StrainHistory hh;
      hh.time = w.time;
      hh.strain = v;
      return hh.value_at(tau + ref_a.waves.face_arrival_time - w.face_arrival_time);
    };
    for (std::size_t k = 0; k < ref_a.waves.time.size(); ++k) {
      const double tau = ref_a.waves.time[k];
      if (tau < 0 || tau > 300e-6) continue;
      e = std::max({e, std::abs(at(r.waves, r.waves.incident, tau) - ref_a.waves.incident[k]),
                    std::abs(at(r.waves, r.waves.reflected, tau) - ref_a.waves.reflected[k]),
                    std::abs(at(r.waves, r.waves.transmitted, tau) - ref_a.waves.transmitted[k])});
    }
    return e / ref_a.robust_pick.peak;
  };
  const double e_raw = worst(raw), e_cor = worst(cor);
  MESSAGE("face waves, largest error (of the incident peak): uncorrected ", e_raw, ", corrected ", e_cor,
          "; strain at peak uncorrected ", 100 * (raw.waves.three_wave.strain_at_peak / ref_a.waves.three_wave.strain_at_peak - 1),
          " %, corrected ", 100 * (cor.waves.three_wave.strain_at_peak / ref_a.waves.three_wave.strain_at_peak - 1),
          " %; plateau rate uncorrected ", 100 * (raw.strain_rate / ref_a.strain_rate - 1), " %, corrected ",
          100 * (cor.strain_rate / ref_a.strain_rate - 1), " %");
  CHECK(e_raw > 0.02);
  CHECK(e_cor < 1e-3);
  CHECK(cor.waves.three_wave.peak_stress == approx(ref_a.waves.three_wave.peak_stress).epsilon(1e-4));
  CHECK(cor.strain_rate == approx(ref_a.strain_rate).epsilon(1e-4));
  CHECK(cor.waves.three_wave.strain_at_peak == approx(ref_a.waves.three_wave.strain_at_peak).epsilon(1e-3));
  CHECK(relative_error(raw.waves.three_wave.strain_at_peak, ref_a.waves.three_wave.strain_at_peak) > 0.01);
}

#pragma once
// What an SHPB test (shpb/split_hopkinson_bar.hpp) records and reports: the specimen's samples,
// the energy of bars and specimen against the input, and the analysed result with its DIFs.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "sfrcdem/shpb/wave_analysis.hpp"

namespace sfrcdem::shpb {

/// One record of the specimen, per record_stride DEM steps.
struct SpecimenSample {
  double time = 0.0;                   ///< bar clock [s]
  double force_incident = 0.0;         ///< F1, incident platen on the specimen [N], compressive positive
  double force_transmitted = 0.0;      ///< F2 [N], compressive positive
  double velocity_incident = 0.0;      ///< incident platen along +x [m/s]
  double velocity_transmitted = 0.0;   ///< transmitted platen along +x [m/s]
  double displacement_incident = 0.0;  ///< [m] along +x
  double displacement_transmitted = 0.0;
  std::size_t cracks = 0;              ///< bonds broken so far
  std::size_t bonds = 0;               ///< intact bonds
  std::size_t contacts = 0;            ///< particle–particle contacts
};

/// Energy of bars + specimen against what the source put in [J] (header comment).
struct ShpbEnergy {
  double input = 0.0;             ///< bar-line energy at t = 0 (strikers) + work of a prescribed source
  double bars = 0.0;              ///< bars + striker (+ contact springs) now
  double quiet_end = 0.0;         ///< absorbed by the quiet far end
  double interface_loss = 0.0;    ///< striker–bar collision of the end nodes (BarSystem)
  double specimen = 0.0;          ///< DEM kinetic + strain + dissipated
  double specimen_initial = 0.0;  ///< DEM kinetic + strain at its start
  double specimen_residual = 0.0; ///< the DEM ledger's own residual
  double platen_work = 0.0;       ///< work of the platens on the specimen (DEM ledger)
  double bar_platen_work = 0.0;   ///< work done on the bars through the platen ends
  double pending = 0.0;           ///< ½FΔu the bars book on their next step (counted with the bars)
  /// input + specimen_initial − (bars + pending + quiet_end + interface_loss + specimen): by the
  /// platen identity (bar_interface.hpp) this is minus the DEM ledger's own residual.
  double residual() const {
    return input + specimen_initial - (bars + pending + quiet_end + interface_loss + specimen);
  }
};

struct SplitHopkinsonResult {
  WaveAnalysis waves;        ///< three-/two-wave analysis of the gauges (the lab's method)
  PlatenAnalysis platens;    ///< the same quantities from the platens directly
  double strain_rate = std::numeric_limits<double>::quiet_NaN();  ///< plateau rate, three-wave [s⁻¹]
  double static_strength = 0.0;                                   ///< f_cs [Pa]
  double dif = std::numeric_limits<double>::quiet_NaN();          ///< three-wave σ_peak/f_cs [-]
  double dif_ceb_fip_1990 = std::numeric_limits<double>::quiet_NaN();
  double dif_fib_mc2010 = std::numeric_limits<double>::quiet_NaN();
  double dif_tedesco_ross_1998 = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> warnings;
};

}  // namespace sfrcdem::shpb

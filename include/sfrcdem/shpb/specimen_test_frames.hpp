#pragma once
// VTK frames of an SHPB specimen test (docs/measurements.md §4): at the platen strains a frame
// schedule names and at its end, each frame with the two bar ends drawn as discs, resumable with
// the test (the frames written before a checkpoint are kept, the strains passed are used up).
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sfrcdem/core/vec.hpp"
#include "sfrcdem/io/vtk_series.hpp"
#include "sfrcdem/observe/specimen_axes.hpp"
#include "sfrcdem/specimen/specimen.hpp"

namespace sfrcdem::shpb {

class SpecimenTestFrames {
 public:
  /// Frames of specimen `s`, loaded along `axis`, into `folder` as <stem>_NNNN.vtu.
  SpecimenTestFrames(io::FrameSchedule schedule, const std::filesystem::path& folder, const specimen::Specimen& s,
                     const Vec3& axis, std::string stem = "shpb")
      : frames_(std::move(schedule), folder, std::move(stem)), axes_(observe::specimen_axes(s.particles, axis)),
        fiber_(s.fiber) {}

  /// The platens' axial strain of the specimen: their approach over its length.
  template <class Test>
  static double platen_strain(const Test& test) {
    return (test.incident_platen().axial_displacement() - test.transmitted_platen().axial_displacement()) /
           test.specimen_length();
  }
  /// After test.load_checkpoint: continue the series where the first run left it.
  template <class Test>
  void resume(const Test& test) {
    frames_.resume(test.specimen().time(), platen_strain(test));
  }
  /// Per DEM step (the run's observer): a frame when the next strain of the schedule is reached.
  template <class Test>
  void observe(const Test& test) {
    if (frames_.due(platen_strain(test))) write(test);
  }
  /// After the run: the end frame, when the schedule asks for one.
  template <class Test>
  void finish(const Test& test) {
    if (frames_.at_end()) write(test);
  }

 private:
  template <class Test>
  void write(const Test& test) {
    const io::VtkDisc bar_ends[] = {
        {axes_.centre + (test.incident_platen().axial_displacement() - axes_.half_length) * axes_.axis, axes_.axis,
         axes_.radius, "incident_bar_end"},
        {axes_.centre + (test.transmitted_platen().axial_displacement() + axes_.half_length) * axes_.axis, -axes_.axis,
         axes_.radius, "transmitted_bar_end"}};
    frames_.write(test.specimen(), fiber_, bar_ends);
  }

  io::ScheduledFrames frames_;
  observe::SpecimenAxes axes_;
  std::vector<std::int32_t> fiber_;  ///< fibre index per particle (a copy: the specimen may go first)
};

}  // namespace sfrcdem::shpb

#pragma once
// The split-Hopkinson-pressure-bar module: 1-D FD bars, strikers, gauges, bar lines, layout
// checks, wave analysis and DIF formulas (docs/shpb.md).
#include "sfrcdem/shpb/bar.hpp"
#include "sfrcdem/shpb/bar_system.hpp"
#include "sfrcdem/shpb/dif.hpp"
#include "sfrcdem/shpb/gauge.hpp"
#include "sfrcdem/shpb/layout.hpp"
#include "sfrcdem/shpb/pulse.hpp"
#include "sfrcdem/shpb/striker.hpp"
#include "sfrcdem/shpb/wave_analysis.hpp"

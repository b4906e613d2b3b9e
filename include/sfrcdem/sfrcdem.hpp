#pragma once
// Umbrella header: everything public in sfrcdem.
#include "sfrcdem/version.hpp"
#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/linear.hpp"
#include "sfrcdem/core/particle_store.hpp"
#include "sfrcdem/core/group_table.hpp"
#include "sfrcdem/neighbor/verlet_list.hpp"
#include "sfrcdem/integrator/velocity_verlet.hpp"
#include "sfrcdem/integrator/central_difference.hpp"
#include "sfrcdem/boundary/gravity.hpp"
#include "sfrcdem/boundary/wall.hpp"
#include "sfrcdem/observe/energy_ledger.hpp"
#include "sfrcdem/simulation.hpp"

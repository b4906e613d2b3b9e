#pragma once
// Umbrella header: everything public in sfrcdem.
#include "sfrcdem/version.hpp"
#include "sfrcdem/concepts.hpp"
#include "sfrcdem/contact/linear.hpp"

// libFuzzer program of the fuzz target 'shpb_config' (tests/fuzz/targets.hpp; docs/reliability.md, "Fuzzing").
#include "targets.hpp"

SFRCDEM_FUZZ_TARGET(shpb_config)

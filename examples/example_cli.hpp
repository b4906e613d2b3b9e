#pragma once
// What every example program shares (docs/architecture.md §7): the command line
//   <name> [config.json] [--out DIR] [--threads N] [--quiet] [--print-default-config]
// and, for the long runs that checkpoint, [--checkpoint-every SECONDS] [--resume]
// and the config: the embedded default with the user's JSON merged over it (RFC 7386), so a
// config need only name what it changes. Objects whose keys depend on a choice inside them
// (a mould's shape, a pulse's kind) are replaced whole instead of merged.
#include <cstdio>
#include <exception>
#include <initializer_list>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <sfrcdem/core/error.hpp>
#include <sfrcdem/core/parallel.hpp>
#include <sfrcdem/io/config_file.hpp>
#include <sfrcdem/io/json_params.hpp>
#include <sfrcdem/observe/phase_times.hpp>

namespace sfrcdem::examples {

struct Options {
  std::string config_path, out_dir;
  int threads = 1;  ///< threads of the engine's force loops (SimulationOptions::threads); any count, same bits
  bool quiet = false, print_default = false;
  double checkpoint_interval_s = 600.0;  ///< wall seconds between checkpoints (checkpointing examples)
  bool resume = false;                   ///< continue from DIR's checkpoint (checkpointing examples)
};

inline Options parse_arguments(int argc, char** argv, std::string default_out_dir, bool checkpointing = false) {
  Options o;
  o.out_dir = std::move(default_out_dir);
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) throw InputError(arg + " needs a value");
      return argv[++a];
    };
    if (arg == "--out") o.out_dir = value();
    else if (arg == "--threads") {
      const std::string v = value();
      try {
        std::size_t used = 0;
        o.threads = std::stoi(v, &used);
        if (used != v.size()) throw std::invalid_argument(v);
      } catch (const std::exception&) {
        throw InputError("--threads must be a whole number, got '" + v + "'");
      }
    } else if (checkpointing && arg == "--checkpoint-every") {
      const std::string v = value();
      try {
        std::size_t used = 0;
        o.checkpoint_interval_s = std::stod(v, &used);
        if (used != v.size() || !(o.checkpoint_interval_s > 0)) throw std::invalid_argument(v);
      } catch (const std::exception&) {
        throw InputError("--checkpoint-every must be a number of seconds > 0, got '" + v + "'");
      }
    } else if (checkpointing && arg == "--resume") o.resume = true;
    else if (arg == "--quiet") o.quiet = true;
    else if (arg == "--print-default-config") o.print_default = true;
    else if (!arg.empty() && arg[0] == '-') throw InputError("unknown option " + arg);
    else if (!o.config_path.empty()) throw InputError("more than one config file given (" + arg + ")");
    else o.config_path = arg;
  }
  if (o.threads < 1) throw InputError("--threads must be >= 1");
  core::set_default_threads(o.threads);  // every simulation of this program, lab tests included
  return o;
}

/// The default config with the user's file merged over it (io/config_file.hpp).
using io::read_config;

/// A simulation's wall time per phase of its steps (observe/phase_times.hpp) as results.json
/// writes it: seconds per phase, the force kernel per law, and the steps timed.
inline io::Json phase_times_json(const observe::PhaseTimes& t) {
  io::Json j = io::Json::object();
  for (std::size_t k = 0; k < t.seconds.size(); ++k) j[std::string(observe::PhaseTimes::names[k])] = t.seconds[k];
  io::Json laws = io::Json::object();
  for (std::size_t l = 0; l < t.law_names.size(); ++l) laws[t.law_names[l]] = t.law_seconds[l];
  j["forces_by_law"] = laws;
  j["steps"] = t.steps;
  return j;
}

/// main() of an example: parses the arguments, prints the default config when asked, runs
/// `run(options)`, and turns any exception into one line on stderr and exit code 1 (an
/// Interrupted run: 128 + the signal, as a shell reports a process ended by it).
template <class Run>
int run_example(const char* name, std::string_view default_config, const char* default_out_dir, int argc, char** argv,
                Run&& run, bool checkpointing = false) {
  try {
    const Options opt = parse_arguments(argc, argv, default_out_dir, checkpointing);
    if (opt.print_default) {
      std::cout << io::Json::parse(default_config).dump(2) << "\n";
      return 0;
    }
    return run(opt);
  } catch (const Interrupted& e) {
    // Stopped at a step boundary by SIGINT/SIGTERM (core/stop_request.hpp): the message says
    // where the checkpoint is; the exit code is the shell's 128 + signal.
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 128 + e.signal_number();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  }
}

}  // namespace sfrcdem::examples

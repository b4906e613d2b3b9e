#pragma once
// Checkpoint and resume: Simulation::save/load through a binary stream, sealed (format version
// and checksum, io/sealed_file.hpp) and written atomically, so a crash while writing never
// destroys the previous checkpoint and a corrupted one is refused before any state is touched.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/binary.hpp"
#include "sfrcdem/io/sealed_file.hpp"

namespace sfrcdem::io {

template <class Sim>
void save_checkpoint(const Sim& sim, const std::filesystem::path& path) {
  std::ostringstream buffer(std::ios::binary);
  BinaryWriter w(buffer);
  sim.save(w);
  if (!w.ok()) throw SimulationError("cannot serialise checkpoint " + path.string());
  write_file_atomically(path, seal(kSimulationCheckpoint, buffer.str()));
}

template <class Sim>
void load_checkpoint(Sim& sim, const std::filesystem::path& path) {
  std::istringstream in(read_sealed_file(kSimulationCheckpoint, path), std::ios::binary);
  BinaryReader r(in, path.string());
  sim.load(r);
}

}  // namespace sfrcdem::io

#pragma once
// Checkpoint and resume: Simulation::save/load through a binary stream, written atomically so
// a crash while writing never destroys the previous checkpoint.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sfrcdem/io/atomic_file.hpp"
#include "sfrcdem/io/binary.hpp"

namespace sfrcdem::io {

template <class Sim>
void save_checkpoint(const Sim& sim, const std::filesystem::path& path) {
  std::ostringstream buffer(std::ios::binary);
  BinaryWriter w(buffer);
  sim.save(w);
  if (!w.ok()) throw SimulationError("cannot serialise checkpoint " + path.string());
  write_file_atomically(path, buffer.str());
}

template <class Sim>
void load_checkpoint(Sim& sim, const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open checkpoint " + path.string());
  BinaryReader r(in, path.string());
  sim.load(r);
}

}  // namespace sfrcdem::io

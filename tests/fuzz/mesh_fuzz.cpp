// Terrain::from_mesh on arbitrary OBJ and PLY files (the first byte picks the format): a mesh or an
// Error, never a crash, a hang or an Embree abort; a mesh answers height queries.
#include <cstdint>

#include "fuzz_input.hpp"
#include "sightline/terrain.hpp"
#include "sightline/types.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const char* extension = data[0] % 2 ? ".obj" : ".ply";
  const std::string path = sightline::fuzz::scratch_file(extension, data + 1, size - 1);
  try {
    const sightline::Terrain terrain = sightline::Terrain::from_mesh(path);
    (void)terrain.height_at(0.5, 0.5);
    (void)terrain.lowest_ground({0, 0}, 3);
  } catch (const sightline::Error&) {
  }
  return 0;
}

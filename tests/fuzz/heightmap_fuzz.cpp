// Terrain::from_heightmap_file on arbitrary PNG and TIFF files and geometries: a terrain or an
// Error.
#include <cstdint>

#include "fuzz_input.hpp"
#include "sightline/terrain.hpp"
#include "sightline/types.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sightline::fuzz::Input in(data, size);
  sightline::HeightmapGeometry g;
  const char* extension = in.byte() % 2 ? ".png" : ".tiff";
  g.origin_north = in.number(-1e4, 1e4);
  g.origin_east = in.number(-1e4, 1e4);
  g.cell_size = in.number(0, 100);
  g.height_scale = in.number(-10, 10);
  g.height_offset = in.number(-1e3, 1e3);
  const std::string path = sightline::fuzz::scratch_file(extension, in.rest(), in.remaining());
  try {
    // A megapixel at most: a valid image that large builds a mesh slower than the fuzzer's unit
    // timeout under the sanitizers; the library's own bound is tested in hardening_test.cpp.
    const sightline::Terrain terrain = sightline::Terrain::from_heightmap_file(path, g, 1u << 20);
    (void)terrain.height_at(g.origin_north, g.origin_east);
  } catch (const sightline::Error&) {
  }
  return 0;
}

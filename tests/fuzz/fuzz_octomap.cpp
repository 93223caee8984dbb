// The OctoMap .bt reader: header, node stream check, OctoMap's reader and the voxel merge. The
// first byte picks the unknown policy; the grid is kept small so that every input runs fast.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "maps/input_error.hpp"
#include "maps/octomap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  ripsnav::OctoMapOptions o;
  o.unknown_is_free = data[0] & 1;
  o.max_voxels = std::int64_t{1} << 16;
  try {
    ripsnav::octomap_to_world(bytes, "fuzz.bt", o);
  } catch (const ripsnav::InputError&) {
  }
  return 0;
}

// The map_server YAML and the PGM decoder; the first byte picks which.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "maps/input_error.hpp"
#include "maps/ros_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] & 1)
      ripsnav::parse_pgm(text, "fuzz.pgm");
    else
      ripsnav::parse_ros_map_yaml(text, "fuzz.yaml", "/nonexistent", nullptr);
  } catch (const ripsnav::InputError&) {
  }
  return 0;
}

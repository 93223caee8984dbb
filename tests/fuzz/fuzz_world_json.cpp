#include <cstddef>
#include <cstdint>
#include <string_view>

#include "maps/input_error.hpp"
#include "maps/world_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    ripsnav::parse_world_json(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const ripsnav::InputError&) {
  }
  return 0;
}

// One target for the three mesh formats: the first byte picks OFF, OBJ or STL.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "maps/input_error.hpp"
#include "maps/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: ripsnav::parse_off(text, "fuzz.off"); break;
      case 1: ripsnav::parse_obj(text, "fuzz.obj"); break;
      default: ripsnav::parse_stl(text, "fuzz.stl"); break;
    }
  } catch (const ripsnav::InputError&) {
  }
  return 0;
}

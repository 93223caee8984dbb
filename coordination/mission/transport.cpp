#include "coordination/mission/transport.hpp"

#include <bit>

namespace ripsnav {
namespace {

// Explicit little-endian byte order, independent of the host.
template <class U>
void put(std::byte* p, U v) {
  for (std::size_t i = 0; i < sizeof(U); ++i) p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xff);
}

template <class U>
U get(const std::byte* p) {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i)
    v |= static_cast<U>(std::to_integer<U>(p[i])) << (8 * i);
  return v;
}

}  // namespace

WireBytes encode(const Message& m) {
  WireBytes out{};
  std::byte* p = out.data();
  put(p, static_cast<std::uint32_t>(m.sender));
  put(p + 4, static_cast<std::uint32_t>(m.receiver));
  put(p + 8, m.epoch);
  p[16] = static_cast<std::byte>(m.stage);
  p += 17;
  for (double v : m.values) {
    put(p, std::bit_cast<std::uint64_t>(v));
    p += 8;
  }
  for (std::int32_t id : m.ids) {
    put(p, static_cast<std::uint32_t>(id));
    p += 4;
  }
  return out;
}

Message decode(std::span<const std::byte, Message::kWireBytes> bytes) {
  Message m;
  const std::byte* p = bytes.data();
  m.sender = static_cast<std::int32_t>(get<std::uint32_t>(p));
  m.receiver = static_cast<std::int32_t>(get<std::uint32_t>(p + 4));
  m.epoch = get<std::uint64_t>(p + 8);
  m.stage = std::to_integer<std::uint8_t>(p[16]);
  p += 17;
  for (double& v : m.values) {
    v = std::bit_cast<double>(get<std::uint64_t>(p));
    p += 8;
  }
  for (std::int32_t& id : m.ids) {
    id = static_cast<std::int32_t>(get<std::uint32_t>(p));
    p += 4;
  }
  return m;
}

}  // namespace ripsnav

#include "psofnn/io/hardware_packet.hpp"

#include <zlib.h>

#include <cstring>

namespace psofnn::io {

// The wire is little-endian; so are the hosts this library builds for (x86-64, aarch64 Linux),
// which lets a field be copied as it lies in memory.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "hardware packets assume a little-endian host");

namespace {

// Byte offsets of the fields (docs/file-formats.md, "Hardware packets").
constexpr std::size_t kMagicAt = 0, kVersionAt = 4, kKindAt = 6, kSequenceAt = 8, kDofAt = 12, kStatusAt = 14,
                      kTimeAt = 16, kPeriodAt = 24, kRowsAt = 32, kLinkArrivedAt = kRowsAt + kPacketRows * kPacketJoints * 8,
                      kMotorArrivedAt = kLinkArrivedAt + 2, kBrakeAt = kLinkArrivedAt + 4, kChecksumAt = kLinkArrivedAt + 8;
static_assert(kChecksumAt + 8 == kPacketBytes);

template <typename T>
void put(unsigned char* bytes, std::size_t at, T value) {
  std::memcpy(bytes + at, &value, sizeof value);
}

template <typename T>
T get(const unsigned char* bytes, std::size_t at) {
  T value;
  std::memcpy(&value, bytes + at, sizeof value);
  return value;
}

std::uint32_t checksum(const unsigned char* bytes) {
  return static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), bytes, kChecksumAt));
}

bool known_kind(std::uint16_t kind) {
  return kind >= static_cast<std::uint16_t>(PacketKind::Reset) && kind <= static_cast<std::uint16_t>(PacketKind::WriteReply);
}

}  // namespace

void write_packet(const Packet& p, PacketBytes& bytes) noexcept {
  unsigned char* b = bytes.data();
  bytes.fill(0);
  put(b, kMagicAt, kPacketMagic);
  put(b, kVersionAt, kPacketVersion);
  put(b, kKindAt, static_cast<std::uint16_t>(p.kind));
  put(b, kSequenceAt, p.sequence);
  put(b, kDofAt, static_cast<std::uint16_t>(p.dof));
  put(b, kStatusAt, p.status);
  put(b, kTimeAt, p.t);
  put(b, kPeriodAt, p.period);
  for (int r = 0; r < kPacketRows; ++r) {
    for (int j = 0; j < p.dof && j < kPacketJoints; ++j) put(b, kRowsAt + 8 * (r * kPacketJoints + j), p.rows[r][j]);
  }
  put(b, kLinkArrivedAt, p.link_arrived);
  put(b, kMotorArrivedAt, p.motor_arrived);
  put(b, kBrakeAt, p.brake);
  put(b, kChecksumAt, checksum(b));
}

PacketError read_packet(const unsigned char* b, std::size_t size, Packet& p) noexcept {
  // The last word lies outside the checksum: it must be the zero padding it is.
  if (size != static_cast<std::size_t>(kPacketBytes) || get<std::uint32_t>(b, kMagicAt) != kPacketMagic ||
      get<std::uint32_t>(b, kChecksumAt + 4) != 0) {
    return PacketError::Magic;
  }
  if (get<std::uint16_t>(b, kVersionAt) != kPacketVersion) return PacketError::Version;
  if (get<std::uint32_t>(b, kChecksumAt) != checksum(b)) return PacketError::Checksum;
  const auto kind = get<std::uint16_t>(b, kKindAt);
  if (!known_kind(kind)) return PacketError::Kind;
  const auto dof = get<std::uint16_t>(b, kDofAt);
  if (dof < 1 || dof > kPacketJoints) return PacketError::Dof;
  p.kind = static_cast<PacketKind>(kind);
  p.sequence = get<std::uint32_t>(b, kSequenceAt);
  p.dof = dof;
  p.status = get<std::uint16_t>(b, kStatusAt);
  p.t = get<double>(b, kTimeAt);
  p.period = get<double>(b, kPeriodAt);
  for (int r = 0; r < kPacketRows; ++r) {
    for (int j = 0; j < kPacketJoints; ++j) p.rows[r][j] = get<double>(b, kRowsAt + 8 * (r * kPacketJoints + j));
  }
  p.link_arrived = get<std::uint16_t>(b, kLinkArrivedAt);
  p.motor_arrived = get<std::uint16_t>(b, kMotorArrivedAt);
  p.brake = get<std::uint16_t>(b, kBrakeAt);
  return PacketError::None;
}

const char* packet_error_name(PacketError error) noexcept {
  switch (error) {
    case PacketError::None: return "none";
    case PacketError::Magic: return "not a psofnn packet (size, magic or padding)";
    case PacketError::Version: return "another packet version";
    case PacketError::Kind: return "unknown kind";
    case PacketError::Dof: return "dof out of range";
    case PacketError::Checksum: return "checksum mismatch";
  }
  return "unknown";
}

}  // namespace psofnn::io

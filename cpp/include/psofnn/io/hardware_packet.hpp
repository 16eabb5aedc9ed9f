#pragma once
//! The wire format between a loop and a robot in another process (docs/file-formats.md, "Hardware
//! packets"): one fixed-size packet per message, versioned and checksummed, its reader and writer.
#include <array>
#include <cstdint>

#include "psofnn/common.hpp"

namespace psofnn::io {

inline constexpr std::uint32_t kPacketMagic = 0x4E465350;  // "PSFN" in little-endian bytes
inline constexpr std::uint16_t kPacketVersion = 1;
//! Joint slots of every packet (kMaxDof): the size does not depend on the robot.
inline constexpr int kPacketJoints = kMaxDof;
//! Per-joint value rows of every packet.
inline constexpr int kPacketRows = 5;
//! Bytes of every packet on the wire.
inline constexpr int kPacketBytes = 32 + kPacketRows * kPacketJoints * 8 + 8 + 8;

//! What a packet asks or answers. A loop sends the requests; the robot answers each with its reply.
enum class PacketKind : std::uint16_t {
  Reset = 1,       //!< start a run at rest at rows[0] (link angles) [rad]
  ResetReply = 2,  //!< the run starts at rows[0] (link) and rows[1] (motor angles) [rad]
  Read = 3,        //!< sample the encoders at t
  Sample = 4,      //!< encoders rows[0] (link), rows[1] (motor), link/motor_arrived; state rows[2..4]
  Write = 5,       //!< apply rows[0] (motor torques) [N m] and `brake` from t for `period`
  WriteReply = 6,  //!< status: the HardwareStatus of the write
};

//! One message, decoded. Rows hold dof values each; the rest of a row is zero on the wire.
struct Packet {
  PacketKind kind = PacketKind::Read;
  std::uint32_t sequence = 0;  //!< a request's number; its reply repeats it [-]
  int dof = 0;                 //!< joints the rows hold [-], 1..kPacketJoints
  std::uint16_t status = 0;    //!< a WriteReply's HardwareStatus [-]
  double t = 0.0;              //!< the cycle's time [s]
  double period = 0.0;         //!< a Write's period [s]
  //! Per-joint values, by kind (a Sample's state rows: link angle [rad], link speed [rad/s], motor
  //! angle [rad] as the robot knows them; a simulator's truth).
  std::array<std::array<double, kPacketJoints>, kPacketRows> rows{};
  std::uint16_t link_arrived = 0;   //!< a Sample's bit j: joint j's link encoder value arrived
  std::uint16_t motor_arrived = 0;  //!< ... its motor encoder value arrived
  std::uint16_t brake = 0;          //!< a Write's bit j: engage joint j's brake
};

using PacketBytes = std::array<unsigned char, kPacketBytes>;

//! Why a received packet was not taken.
enum class PacketError { None, Magic, Version, Kind, Dof, Checksum };

//! The packet's bytes on the wire (little-endian, CRC-32 over all bytes before it).
void write_packet(const Packet& packet, PacketBytes& bytes) noexcept;
//! Decodes `size` received bytes into packet; anything but None leaves packet unspecified.
PacketError read_packet(const unsigned char* bytes, std::size_t size, Packet& packet) noexcept;
const char* packet_error_name(PacketError error) noexcept;

}  // namespace psofnn::io

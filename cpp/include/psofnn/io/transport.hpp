#pragma once
//! How hardware packets travel between a loop and a robot in another process: UDP datagrams, or
//! POSIX shared memory with one lock-free mailbox (a seqlock) per direction.
#include <cstddef>
#include <memory>
#include <string>

#include "psofnn/io/hardware_packet.hpp"

namespace psofnn::io {

//! How long a shared-memory end polls before it sleeps, by default [s].
inline constexpr double kDefaultSpin = 20e-6;

//! Which end of the link a process is.
enum class TransportRole {
  Robot,  //!< answers: binds the UDP port, or creates the shared memory region
  Loop,   //!< asks: sends to the robot's port, or opens its region
};

//! One end of a packet link. send() and receive() are allocation-free and never throw.
class Transport {
 public:
  virtual ~Transport() = default;
  //! Sends one packet (to the robot; the robot answers whoever asked last); false if refused.
  virtual bool send(const PacketBytes& bytes) noexcept = 0;
  //! Waits up to `timeout` [s] for a packet; returns the size it had (kPacketBytes for one that
  //! fits the format; its first kPacketBytes bytes are in `bytes`), 0 when none came.
  virtual std::size_t receive(PacketBytes& bytes, double timeout) noexcept = 0;
  //! The endpoint as another process names it (a UDP robot bound to port 0: the port it got).
  virtual std::string endpoint() const = 0;
};

//! The transport of an endpoint: "udp:HOST:PORT" (an IPv4 address or a host name; port 0 for a
//! robot: any free port; a robot binds a loopback address only, since it obeys whoever writes to it) or "shm:NAME" (letters, digits, '_', '-', '.'; the region /dev/shm/psofnn-
//! NAME, which the robot creates and removes again, and refuses to take over while it exists).
//! Throws InvalidInputError naming `key` and the endpoint when it cannot be parsed, bound, created
//! or opened. `spin` [s], in [0, 1]: how long a shared-memory end polls before it sleeps in the kernel
//! until the other end posts; waking from that sleep costs an idle machine ~0.1 ms, so a robot paced
//! by a real-time loop spins longer than the loop's period (holding a core).
std::unique_ptr<Transport> open_transport(const std::string& endpoint, TransportRole role,
                                          const std::string& key = "hardware", double spin = kDefaultSpin);

}  // namespace psofnn::io

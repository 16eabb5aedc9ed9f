#include "psofnn/io/transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/futex.h>
#include <netdb.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>

namespace psofnn::io {

namespace {

std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t deadline_after(double timeout) {
  return now_ns() + static_cast<std::int64_t>(std::fmin(std::fmax(timeout, 0.0), 1e6) * 1e9);
}

[[noreturn]] void refuse(const std::string& key, const std::string& endpoint, const std::string& why) {
  throw InvalidInputError(key + ": " + why + ", got '" + endpoint + "'");
}

std::string system_error() { return std::strerror(errno); }

// ---- UDP ------------------------------------------------------------------------------------------

class UdpTransport final : public Transport {
 public:
  UdpTransport(const std::string& host, const std::string& port, TransportRole role, const std::string& key,
               const std::string& endpoint)
      : role_(role), host_(host) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (const int e = getaddrinfo(host.c_str(), port.c_str(), &hints, &found); e != 0) {
      refuse(key, endpoint, std::string("cannot resolve the host (") + gai_strerror(e) + ")");
    }
    std::memcpy(&address_, found->ai_addr, sizeof address_);
    freeaddrinfo(found);
    // A robot obeys whoever sends it a Write: it listens on this machine only.
    if (role == TransportRole::Robot && (ntohl(address_.sin_addr.s_addr) >> 24) != 127) {
      refuse(key, endpoint, "a robot listens on loopback only (127.0.0.0/8)");
    }
    socket_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (socket_ < 0) refuse(key, endpoint, "cannot open a UDP socket (" + system_error() + ")");
    const bool ok = role == TransportRole::Robot
                        ? ::bind(socket_, reinterpret_cast<const sockaddr*>(&address_), sizeof address_) == 0
                        : ::connect(socket_, reinterpret_cast<const sockaddr*>(&address_), sizeof address_) == 0;
    if (!ok) {
      const std::string why = system_error();
      ::close(socket_);
      refuse(key, endpoint, std::string(role == TransportRole::Robot ? "cannot bind" : "cannot connect") + " (" + why + ")");
    }
    socklen_t size = sizeof address_;
    if (role == TransportRole::Robot) getsockname(socket_, reinterpret_cast<sockaddr*>(&address_), &size);
  }
  ~UdpTransport() override { ::close(socket_); }

  bool send(const PacketBytes& bytes) noexcept override {
    if (role_ == TransportRole::Loop) return ::send(socket_, bytes.data(), bytes.size(), 0) == static_cast<ssize_t>(bytes.size());
    if (!have_peer_) return false;
    return ::sendto(socket_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_) ==
           static_cast<ssize_t>(bytes.size());
  }

  std::size_t receive(PacketBytes& bytes, double timeout) noexcept override {
    const std::int64_t deadline = deadline_after(timeout);
    for (;;) {
      const std::int64_t left = deadline - now_ns();
      if (left < 0) return 0;
      pollfd fd{socket_, POLLIN, 0};
      const timespec wait{static_cast<time_t>(left / 1'000'000'000), static_cast<long>(left % 1'000'000'000)};
      const int ready = ppoll(&fd, 1, &wait, nullptr);
      if (ready < 0 && errno != EINTR) return 0;
      if (ready <= 0) continue;
      sockaddr_in from{};
      socklen_t size = sizeof from;
      // MSG_TRUNC: the datagram's own length, so that a longer one is not taken for a packet.
      const ssize_t n = recvfrom(socket_, bytes.data(), bytes.size(), MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &size);
      if (n <= 0) continue;
      if (role_ == TransportRole::Robot) {
        peer_ = from;
        have_peer_ = true;
      }
      return static_cast<std::size_t>(n);
    }
  }

  std::string endpoint() const override { return "udp:" + host_ + ":" + std::to_string(ntohs(address_.sin_port)); }

 private:
  TransportRole role_;
  std::string host_;
  int socket_ = -1;
  sockaddr_in address_{};  // the robot's address
  sockaddr_in peer_{};     // a robot's: who asked last
  bool have_peer_ = false;
};

// ---- shared memory ----------------------------------------------------------------------------------

constexpr std::uint32_t kRegionMagic = 0x4D485350;  // "PSHM"
constexpr int kWords = (kPacketBytes + 7) / 8;

// One message slot: a seqlock over the packet's bytes, held as relaxed atomic words so that a reader
// racing the writer reads torn words, never undefined behaviour; the sequence tells it to retry.
struct Mailbox {
  std::atomic<std::uint32_t> sequence{0};  // odd while the writer is inside
  std::atomic<std::uint64_t> words[kWords];
};

struct Region {
  std::atomic<std::uint32_t> magic{0};
  std::uint32_t version = kPacketVersion;
  Mailbox to_robot, to_loop;
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free && std::atomic<std::uint32_t>::is_always_lock_free,
              "a shared memory mailbox needs lock-free atomics");

// The sequence word doubles as a futex (shared, not private: the two ends are two processes), so
// that a waiting end sleeps in the kernel until the other posts, instead of polling.
long futex(std::atomic<std::uint32_t>& word, int op, std::uint32_t value, const timespec* timeout) {
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), op, value, timeout, nullptr, 0);
}

void post(Mailbox& box, const PacketBytes& bytes) {
  const std::uint32_t s = box.sequence.load(std::memory_order_relaxed);
  box.sequence.store(s + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  std::uint64_t word[kWords] = {};
  std::memcpy(word, bytes.data(), bytes.size());
  for (int i = 0; i < kWords; ++i) box.words[i].store(word[i], std::memory_order_relaxed);
  box.sequence.store(s + 2, std::memory_order_release);
  futex(box.sequence, FUTEX_WAKE, 1, nullptr);
}

// A new, whole message (sequence changed from `seen`, even, the same before and after the copy).
bool take(Mailbox& box, std::uint32_t& seen, PacketBytes& bytes) {
  const std::uint32_t before = box.sequence.load(std::memory_order_acquire);
  if (before == seen || (before & 1u) != 0) return false;
  std::uint64_t word[kWords];
  for (int i = 0; i < kWords; ++i) word[i] = box.words[i].load(std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_acquire);
  if (box.sequence.load(std::memory_order_relaxed) != before) return false;
  std::memcpy(bytes.data(), word, bytes.size());
  seen = before;
  return true;
}

class ShmTransport final : public Transport {
 public:
  ShmTransport(const std::string& name, TransportRole role, double spin, const std::string& key,
               const std::string& endpoint)
      : role_(role), name_(name), path_("/psofnn-" + name), spin_ns_(static_cast<std::int64_t>(spin * 1e9)) {
    const int flags = role == TransportRole::Robot ? O_RDWR | O_CREAT | O_EXCL : O_RDWR;
    const int fd = shm_open(path_.c_str(), flags, 0600);
    if (fd < 0) {
      refuse(key, endpoint,
             role == TransportRole::Robot
                 ? (errno == EEXIST ? "the region /dev/shm" + path_ + " exists (another robot, or a stale one to remove)"
                                    : "cannot create /dev/shm" + path_ + " (" + system_error() + ")")
                 : "no robot serves /dev/shm" + path_ + " (" + system_error() + ")");
    }
    struct stat info {};
    const bool sized = role == TransportRole::Robot ? ftruncate(fd, sizeof(Region)) == 0
                                                    : fstat(fd, &info) == 0 && info.st_size == static_cast<off_t>(sizeof(Region));
    void* memory = sized ? mmap(nullptr, sizeof(Region), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0) : MAP_FAILED;
    ::close(fd);
    if (memory == MAP_FAILED) {
      if (role == TransportRole::Robot) shm_unlink(path_.c_str());
      refuse(key, endpoint, "/dev/shm" + path_ + " is not a psofnn region of this version");
    }
    if (role == TransportRole::Robot) {
      region_ = new (memory) Region();
      region_->magic.store(kRegionMagic, std::memory_order_release);
    } else {
      region_ = static_cast<Region*>(memory);
      if (region_->magic.load(std::memory_order_acquire) != kRegionMagic || region_->version != kPacketVersion) {
        munmap(memory, sizeof(Region));
        refuse(key, endpoint, "/dev/shm" + path_ + " is not a psofnn region of this version");
      }
    }
    // Only what is posted from now on is news to this end.
    seen_ = inbox().sequence.load(std::memory_order_acquire);
  }
  ~ShmTransport() override {
    munmap(region_, sizeof(Region));
    if (role_ == TransportRole::Robot) shm_unlink(path_.c_str());
  }

  bool send(const PacketBytes& bytes) noexcept override {
    post(role_ == TransportRole::Robot ? region_->to_loop : region_->to_robot, bytes);
    return true;
  }

  // Looks for the spin time (a lock-step partner answers within microseconds), then sleeps on the
  // sequence word's futex until the other end posts or the time is up.
  std::size_t receive(PacketBytes& bytes, double timeout) noexcept override {
    Mailbox& box = inbox();
    const std::int64_t start = now_ns(), deadline = deadline_after(timeout);
    for (;;) {
      if (take(box, seen_, bytes)) return bytes.size();
      const std::int64_t now = now_ns();
      if (now > deadline) return 0;
      if (now - start < spin_ns_) continue;
      const std::uint32_t current = box.sequence.load(std::memory_order_acquire);
      if (current != seen_ && (current & 1u) == 0) continue;  // posted meanwhile
      const std::int64_t left = deadline - now;
      const timespec wait{static_cast<time_t>(left / 1'000'000'000), static_cast<long>(left % 1'000'000'000)};
      futex(box.sequence, FUTEX_WAIT, current, &wait);
    }
  }

  std::string endpoint() const override { return "shm:" + name_; }

 private:
  Mailbox& inbox() { return role_ == TransportRole::Robot ? region_->to_robot : region_->to_loop; }

  TransportRole role_;
  std::string name_, path_;
  Region* region_ = nullptr;
  std::uint32_t seen_ = 0;
  std::int64_t spin_ns_;
};

bool valid_shm_name(const std::string& name) {
  if (name.empty() || name.size() > 200) return false;
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<Transport> open_transport(const std::string& endpoint, TransportRole role, const std::string& key,
                                          double spin) {
  require(spin >= 0.0 && spin <= 1.0, key + ".spin", "must be in [0, 1] s", spin);
  if (endpoint.rfind("shm:", 0) == 0) {
    const std::string name = endpoint.substr(4);
    if (!valid_shm_name(name)) refuse(key, endpoint, "shm:NAME needs a name of letters, digits, '_', '-', '.'");
    return std::make_unique<ShmTransport>(name, role, spin, key, endpoint);
  }
  if (endpoint.rfind("udp:", 0) == 0) {
    const std::string rest = endpoint.substr(4);
    const std::size_t colon = rest.rfind(':');
    const std::string host = colon == std::string::npos ? "" : rest.substr(0, colon);
    const std::string port = colon == std::string::npos ? "" : rest.substr(colon + 1);
    char* end = nullptr;
    const long number = port.empty() ? -1 : std::strtol(port.c_str(), &end, 10);
    if (host.empty() || port.empty() || *end != '\0' || number < 0 || number > 65535 ||
        (number == 0 && role == TransportRole::Loop)) {
      refuse(key, endpoint, "udp:HOST:PORT needs a host and a port in 1..65535 (a robot may bind port 0)");
    }
    return std::make_unique<UdpTransport>(host, port, role, key, endpoint);
  }
  refuse(key, endpoint, "must be udp:HOST:PORT or shm:NAME");
}

}  // namespace psofnn::io

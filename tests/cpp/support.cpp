#include "support.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <new>

#include <yaml-cpp/yaml.h>

namespace {
std::atomic<std::size_t> g_allocations{0};

void* counted_allocate(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (size == 0) size = 1;
  if (void* p = std::malloc(size)) return p;
  throw std::bad_alloc();
}

void* counted_allocate_aligned(std::size_t size, std::align_val_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(align);
  const std::size_t rounded = ((size == 0 ? 1 : size) + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, rounded)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return counted_allocate(size); }
void* operator new[](std::size_t size) { return counted_allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t align) { return counted_allocate_aligned(size, align); }
void* operator new[](std::size_t size, std::align_val_t align) { return counted_allocate_aligned(size, align); }
// Eigen (and C code) allocate with malloc directly: count those too. Under ASan the sanitizer owns
// malloc, so only operator new is counted there.
#if !defined(__SANITIZE_ADDRESS__) && defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t align, std::size_t size);

void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(align, size);
  return *out ? 0 : 12;  // ENOMEM
}
}
#endif

void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace psofnn::testing {

std::size_t allocation_count() { return g_allocations.load(std::memory_order_relaxed); }

std::string data_path(const std::string& name) { return std::string(PSOFNN_TEST_DATA) + "/" + name; }

std::string preset_dir() { return PSOFNN_PRESETS; }

std::string temp_path(const std::string& name) {
  struct Folder {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("psofnn_test_" + std::to_string(::getpid()));
    Folder() { std::filesystem::create_directories(path); }
    ~Folder() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Folder folder;
  return (folder.path / name).string();
}

std::string preset_path(const std::string& name) { return preset_dir() + "/" + name + ".yaml"; }

void expect_invalid(const std::function<void()>& call, const std::string& fragment) {
  try {
    call();
    ADD_FAILURE() << "expected InvalidInputError mentioning '" << fragment << "'";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message '" << e.what() << "' lacks '" << fragment << "'";
  }
}

bool same_log(const LoopLog& a, const LoopLog& b) {
  return a.size == b.size && a.t == b.t && a.q_ref == b.q_ref && a.qd_ref == b.qd_ref && a.q == b.q && a.qd == b.qd &&
         a.theta == b.theta && a.tau == b.tau && a.tool == b.tool && a.links == b.links && a.faults == b.faults;
}

std::string sensor_fault(const std::string& type, const std::string& encoder, int joint, double start, double stop) {
  return "faults: [{type: " + type + ", encoder: " + encoder + ", joint: " + std::to_string(joint) +
         ", start: " + format_number(start) + ", stop: " + format_number(stop) + "}]\n";
}

io::LoopConfig config(const std::string& name, const std::string& extra) {
  YAML::Node root = YAML::LoadFile(data_path("control/" + name));
  for (const auto& item : YAML::Load(extra.empty() ? "{}" : extra)) root[item.first.as<std::string>()] = item.second;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << root;
  return io::parse_loop_config(out.c_str(), data_path("control"), {preset_dir()});
}

double drift(const LoopLog& log, int joint, int from) {
  return (log.q.col(joint).segment(from, log.size - from).array() - log.q(from, joint)).abs().maxCoeff();
}

int undisturbed_from(const LoopOptions& options) {
  double until = 0.0;
  for (const TorqueDisturbance& d : options.disturbances.torques) until = std::max(until, d.stop);
  return static_cast<int>(std::min<double>(options.steps, std::ceil(until / options.period - 1e-9)));
}

}  // namespace psofnn::testing

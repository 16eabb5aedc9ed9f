#pragma once
// Test support: a heap-allocation counter (global operator new is replaced in support.cpp), access
// to tests/data and to the robot presets in data/, error and log comparisons shared by the tests.
#include <cmath>
#include <cstddef>
#include <functional>
#include <string>

#include "psofnn/control/log.hpp"
#include "psofnn/io/loop_config.hpp"

namespace psofnn::testing {

//! Number of operator new calls made by any thread since the program started.
std::size_t allocation_count();

//! Counts allocations made while it is alive.
class AllocationCounter {
 public:
  AllocationCounter() : start_(allocation_count()) {}
  std::size_t count() const { return allocation_count() - start_; }

 private:
  std::size_t start_;
};

//! Whether this is the sanitizer build (PSOFNN_SANITIZE), about ten times slower: the longest tests
//! run the same code paths on fewer cases or cycles there, since what the sanitizers look for is in
//! the paths, not in the repetitions.
#ifdef PSOFNN_SANITIZED
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

//! Absolute path of a file in tests/data.
std::string data_path(const std::string& name);
//! The folder of the robot presets (data/ at the top of the repository).
std::string preset_dir();
//! Absolute path of the robot file of preset `name` ("paper3", "arm7").
std::string preset_path(const std::string& name);

//! A path `name` in a folder of this test process under the system's temporary folder, removed when
//! the process exits.
std::string temp_path(const std::string& name);
//! Expects `call` to throw an InvalidInputError whose message contains `fragment`.
void expect_invalid(const std::function<void()>& call, const std::string& fragment);
//! Whether two logs hold the same rows, bit for bit.
bool same_log(const LoopLog& a, const LoopLog& b);
//! The `faults:` key of a loop config (YAML) injecting one sensor fault (`type` such as "sensor_nan",
//! `encoder` "link" or "motor") on `joint` from `start` to `stop` [s].
std::string sensor_fault(const std::string& type, const std::string& encoder, int joint, double start,
                         double stop = INFINITY);
//! The loop config tests/data/control/`name` with the top-level keys of `extra` (YAML) replaced or added.
io::LoopConfig config(const std::string& name, const std::string& extra = "");
//! Largest |q_j(k) - q_j(from)| of the true link angle over rows from..end of the log [rad].
double drift(const LoopLog& log, int joint, int from);
//! The cycle from which none of the loop's own torque disturbances acts any more (at most `steps`):
//! what no hold short of a brake can stop ends there.
int undisturbed_from(const LoopOptions& options);

//! The message of the InvalidInputError that f throws, or "no exception" (other exceptions propagate).
template <typename F>
std::string invalid_input(F&& f) {
  try {
    f();
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "no exception";
}

}  // namespace psofnn::testing

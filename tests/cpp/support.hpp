#pragma once
// Test support: a heap-allocation counter (global operator new is replaced in support.cpp)
// and access to tests/data.
#include <cstddef>
#include <string>

#include "psofnn/common.hpp"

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

//! Absolute path of a file in tests/data.
std::string data_path(const std::string& name);

//! The message of the InvalidInputError f throws (empty when it throws nothing, "<other exception>"
//! for anything else).
template <typename F>
std::string invalid_input(F&& f) {
  try {
    f();
  } catch (const InvalidInputError& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "";
}

}  // namespace psofnn::testing

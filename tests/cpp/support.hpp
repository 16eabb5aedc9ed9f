#pragma once
// Test support: a heap-allocation counter (global operator new is replaced in support.cpp)
// and access to tests/data.
#include <cstddef>
#include <string>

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

}  // namespace psofnn::testing

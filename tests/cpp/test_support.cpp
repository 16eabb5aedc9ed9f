// The allocation counter must see heap use, or every "allocates nothing" test would pass vacuously.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "support.hpp"

TEST(AllocationCounter, CountsHeapAllocations) {
  psofnn::testing::AllocationCounter counter;
  auto values = std::make_unique<std::vector<double>>(100, 1.0);
  EXPECT_GE(counter.count(), 2u);
  EXPECT_DOUBLE_EQ(values->at(99), 1.0);
}

#if !defined(__SANITIZE_ADDRESS__)
#include <Eigen/Core>

TEST(AllocationCounter, CountsEigenHeapStorage) {
  psofnn::testing::AllocationCounter counter;
  Eigen::VectorXd v = Eigen::VectorXd::Ones(100);  // Eigen allocates with malloc, not operator new
  EXPECT_GE(counter.count(), 1u);
  EXPECT_DOUBLE_EQ(v.sum(), 100.0);
}
#endif

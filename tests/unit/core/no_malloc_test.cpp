// Host proof that the cores run with Eigen's runtime malloc check on: allocation is switched
// off around the core operations, and a death test shows the check is live (a dynamic
// allocation under the same switch aborts).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "fw/core/butterworth.hpp"
#include "fw/core/eigen.hpp"
#include "fw/core/integrators.hpp"
#include "fw/core/quaternion.hpp"
#include "fw/core/smooth_norm.hpp"

TEST(NoMalloc, CoreOperationsDoNotAllocate) {
  Eigen::internal::set_is_malloc_allowed(false);
  fw::Mat<double, 16, 16> a = fw::Mat<double, 16, 16>::Identity() * 2.0;
  fw::Mat<double, 16, 16> b = a * a;  // would route through GEMM without the threshold
  fw::Vec<double, 16> v = b * fw::Vec<double, 16>::Ones();
  auto q = fw::Quat<double>::from(0.9, 0.1, 0.2, 0.3);
  q.normalize();
  fw::Vec3<double> w = fw::rotation(q) * v.head<3>();
  const double n = fw::norm_s(w, 1e-3);
  fw::SecondOrderLowPass<double> f(100.0, 0.9, 1e-3);
  const double y = f.step(n);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(y, 0.0);
  EXPECT_EQ(v(0), 4.0);
}

TEST(NoMallocDeathTest, CheckIsLive) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd m(50, 50);
        m.setZero();
      },
      "");
}

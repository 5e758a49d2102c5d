// Assertions the test programs share: vectors within a tolerance, the
// message of an expected exception, and a table of cases checked one by one.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "roundup/common/geometry.hpp"

namespace roundup::test {

/// Both coordinates of `got` within `tol` of (x, y).
inline void expect_vec(const Vec2& got, double x, double y, double tol = 1e-9) {
  EXPECT_NEAR(got.x(), x, tol) << "got (" << got.x() << ", " << got.y() << ")";
  EXPECT_NEAR(got.y(), y, tol) << "got (" << got.x() << ", " << got.y() << ")";
}

/// The message of the `E` that `f` throws ("" and a test failure if it throws none).
template <class E>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

/// `check(c)` for every case of `cases`, each under SCOPED_TRACE of its `name`.
template <class Cases, class Check>
void each_case(const Cases& cases, Check check) {
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    check(c);
  }
}

}  // namespace roundup::test

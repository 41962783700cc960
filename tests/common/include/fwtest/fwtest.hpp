// Dual test front end: on the host this is GoogleTest; on a Cortex-M target (FWTEST_TARGET)
// it is a heap-free mini framework with the same TEST/EXPECT_/ASSERT_ spelling, reporting
// through semihosting, so one test source runs in both places.
// Supported in dual tests: TEST, EXPECT/ASSERT_{TRUE,FALSE,EQ,NE,LT,LE,GT,GE,NEAR}, and
// streaming a message with << (ignored on target except string literals).
#pragma once

#ifndef FWTEST_TARGET
#include <gtest/gtest.h>
#else
#include "fwtest/mini.hpp"
#endif

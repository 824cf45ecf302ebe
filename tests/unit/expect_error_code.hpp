// EXPECT_ERROR_CODE(statement, code): the statement throws sc::Error with that code. Tests say
// what kind of failure they expect by its code (io/error.hpp), not by words of its message.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "io/error.hpp"

namespace sc::test {

template <class F>
::testing::AssertionResult throws_error_code(F &&f, sc::ErrorCode want) {
  try {
    f();
  } catch (const sc::Error &e) {
    if (e.code() == want) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "sc::Error of code " << static_cast<int>(e.code()) << " ("
           << sc::error_code_name(e.code()) << "), expected " << static_cast<int>(want) << " ("
           << sc::error_code_name(want) << "): " << e.what();
  }
  return ::testing::AssertionFailure() << "no sc::Error thrown";
}

}  // namespace sc::test

#define EXPECT_ERROR_CODE(statement, code) \
  EXPECT_TRUE(::sc::test::throws_error_code([&] { (void)(statement); }, (code)))

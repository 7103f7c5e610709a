// The message a call throws, for the bad-input tests of the segmentation module.
#pragma once

#include <exception>
#include <string>

namespace arbor::test {

/// The what() of the E that f() throws; "wrong exception type: …" or "no exception" otherwise.
template <class E, class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

}  // namespace arbor::test

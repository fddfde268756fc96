#pragma once
// The project's exception type and a check macro for invariants on user-visible input.
#include <sstream>
#include <stdexcept>
#include <string>

namespace trafficloc {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace trafficloc

// TL_CHECK(cond, "message " << value): throws trafficloc::Error when cond is false.
#define TL_CHECK(cond, msg)                                  \
  do {                                                       \
    if (!(cond)) {                                           \
      std::ostringstream tl_check_os_;                       \
      tl_check_os_ << msg;                                   \
      throw ::trafficloc::Error(tl_check_os_.str());         \
    }                                                        \
  } while (0)

#pragma once
// Thrown by an inference algorithm when a model is beyond what its options
// allow (too many joint states for brute force, a clique above the width limit
// of the junction tree). It is raised before any large allocation; the message
// names the limit, the size found and the option to change.

#include <stdexcept>

namespace pgm {

class InferenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace pgm

#pragma once
// The exceptions of pgm, in one light header (no Eigen, no solver
// interfaces), so that code which only validates or throws needs nothing
// else:
//   ModelError   a model built from inconsistent pieces (bad scope, wrong
//                table size, NaN, label out of range);
//   OptionsError an options struct's validate() naming the bad field;
//   FormatError  a file reader or writer (format_error.hpp: file and line).

#include <stdexcept>

#include "pgm/format_error.hpp"

namespace pgm {

/// Thrown when a model is built from inconsistent pieces (bad scope, wrong
/// table size, NaN, label out of range). File readers throw pgm::FormatError.
class ModelError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Thrown by Options::validate() with the name of the bad field.
class OptionsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace pgm

#pragma once
// The YAML fluent listing of the paper's Listings 1 and 2:
//
//   !Fluent
//   Class_Instance: [Coffee, mug1]
//   StartTime: [0.0, 0.0]
//   FinishTime: [0.0, 0.0]          # 0 = still valid (open)
//   Properties:
//     - [hasPose, Pose, poseMug1_0]
//     - [hasX, xsd:float, 5.59]
//   ---
//   !Fluent
//   ...
//
// One fluent per YAML document. Times are written as [t, t] (the RACE
// blackboard's earliest/latest bounds); a scalar time is accepted on import,
// a pair with different bounds is rejected. Numeric XSD types hold numbers,
// every other type a name or text. A line "!Fluent" also starts a new fluent
// when the "---" separator is missing (as at a page break of Listing 1).
// Unknown keys, missing Class_Instance / StartTime, malformed properties and
// a finish time before the start time raise ListingError with file and line.

#include <iosfwd>
#include <string>
#include <vector>

#include "anchoring/fluent.hpp"

namespace anchoring {

/// A malformed listing; the message is "<source>:<line>: <problem>".
class ListingError : public BlackboardError {
 public:
  using BlackboardError::BlackboardError;
};

/// Writes fluents in the listing format (numbers in their shortest exact form).
void write_listing(std::ostream& out, const std::vector<Fluent>& fluents);
std::string to_listing(const std::vector<Fluent>& fluents);
/// Writes to `path` through a temporary file and a rename.
void save_listing(const std::string& path, const std::vector<Fluent>& fluents);

/// Parses a listing; `source` names it in error messages.
std::vector<Fluent> parse_listing(const std::string& text, const std::string& source);
/// Reads and parses a listing file; throws ListingError when unreadable or a
/// directory.
std::vector<Fluent> load_listing(const std::string& path);

}  // namespace anchoring

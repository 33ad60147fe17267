#pragma once
// The buffers a solver keeps from one solve to the next. A solver that offers
// reuse names its workspace type (Icm::Workspace, LoopyBp::Workspace, ...);
// each is a SolverWorkspace over the solver's private buffer type, which is
// complete only in the solver's source file.
//
// Contract of every workspace: once its buffers have grown to a model's size,
// a solve given the workspace allocates only its result (exceptions are named
// by the solver). A solve writes into the workspace: one workspace per thread.
// Results never depend on what the workspace held before: a solve with a
// workspace returns exactly what the same solve without one returns.

#include <memory>

namespace pgm {

namespace detail {
struct WorkspaceAccess;
}  // namespace detail

template <class Buffers>
class SolverWorkspace {
 public:
  SolverWorkspace();
  ~SolverWorkspace();
  SolverWorkspace(SolverWorkspace&&) noexcept;
  /// A moved-from workspace stays usable: its next solve grows new buffers.
  SolverWorkspace& operator=(SolverWorkspace&&) noexcept;

 private:
  friend struct detail::WorkspaceAccess;
  std::unique_ptr<Buffers> buffers_;
};

}  // namespace pgm

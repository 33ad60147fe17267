#pragma once
// The members of SolverWorkspace (pgm/workspace.hpp). A solver's source file
// includes this after defining its buffer type and instantiates the template
// for it (template class SolverWorkspace<detail::XBuffers>;), so that users of
// the public header link against that one instantiation.

#include <memory>

#include "pgm/workspace.hpp"

namespace pgm {

template <class Buffers>
SolverWorkspace<Buffers>::SolverWorkspace() : buffers_(std::make_unique<Buffers>()) {}
template <class Buffers>
SolverWorkspace<Buffers>::~SolverWorkspace() = default;
template <class Buffers>
SolverWorkspace<Buffers>::SolverWorkspace(SolverWorkspace&&) noexcept = default;
template <class Buffers>
SolverWorkspace<Buffers>& SolverWorkspace<Buffers>::operator=(SolverWorkspace&&) noexcept = default;

namespace detail {

/// The solvers' way to their workspace's buffers.
struct WorkspaceAccess {
  template <class Buffers>
  static Buffers& buffers(SolverWorkspace<Buffers>& workspace) {
    if (!workspace.buffers_) workspace.buffers_ = std::make_unique<Buffers>();
    return *workspace.buffers_;
  }
};

template <class Buffers>
Buffers& buffers_of(SolverWorkspace<Buffers>& workspace) {
  return WorkspaceAccess::buffers(workspace);
}

}  // namespace detail
}  // namespace pgm

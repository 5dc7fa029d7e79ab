// A function given on the grid one line at a time, the form in which a solve takes a target
// or a state constraint (SolveHooks): f(idx, values) fills `values` (grid.points(N - 1) of them)
// with the function on the grid line whose slow indices (axes 0..N-2) are idx. The solver calls
// it from its threads at once, for different lines, so it must only read shared state.
#pragma once

#include <functional>
#include <span>

namespace hjzones {

template <class T>
using LineFunction = std::function<void(std::span<const int> idx, std::span<T> values)>;

}  // namespace hjzones

// Heap-allocation counting for tests of the real-time path.
//
// alloc_counter.cpp replaces the global operator new; every test executable
// links it. Wrap the code under test in an AllocationCounter and compare
// count() against zero.
#pragma once

#include <cstddef>

namespace rlc::test {

/// Number of global operator new calls made by this thread so far.
std::size_t allocations_on_this_thread() noexcept;

/// Counts the heap allocations made by this thread during its lifetime.
class AllocationCounter {
 public:
  AllocationCounter() noexcept : start_(allocations_on_this_thread()) {}
  std::size_t count() const noexcept { return allocations_on_this_thread() - start_; }

 private:
  std::size_t start_;
};

}  // namespace rlc::test

// Counts heap allocations made by the calling thread while counting is on. Linking
// allocation_counter.cpp replaces glibc's malloc family, so operator new, Eigen's aligned
// allocator and C code are all seen. Other threads (publishers, ROS spinners) are
// not counted: only the real-time thread's allocations matter.
#pragma once

namespace tgc_test {

void startCountingAllocations();  // resets the count
long stopCountingAllocations();   // the number of allocations since start

}  // namespace tgc_test

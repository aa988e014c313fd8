// Counts heap allocations (global operator new) while counting is on, for the tests that
// prove a simulation loop allocates nothing. Linking this library replaces operator new and
// delete for the whole test executable, so give such a test its own executable.
#pragma once

namespace aeroblocks::testing {

void start_counting_allocations();  // resets the count
long stop_counting_allocations();   // the number of allocations since start

}  // namespace aeroblocks::testing

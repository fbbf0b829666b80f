# vdbvox_base — the types and host services every concern shares: platform
# macros, maths, coordinates, voxels, rays, Morton keys, the radix sort,
# checked binary I/O, memory-mapped files, errors, progress, statistics, the machine, interrupts
# and the memory budget.
vdbvox_add_library(vdbvox_base
  SOURCES
    src/binary_io.cpp
    src/content_stamp.cpp
    src/interrupt.cpp
    src/mapped_file.cpp
    src/memory_budget.cpp
    src/progress.cpp
    src/statistics.cpp
    src/system.cpp
    src/transform.cpp
  PUBLIC glm::glm TBB::tbb Threads::Threads)

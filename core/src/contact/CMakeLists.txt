# Contact detection: broad phase (cell list), its shape-aware candidate trim
# and the batch narrow-phase driver.
# The per-pair kernels are header-only (KOKKOS_INLINE_FUNCTION) under
# core/include/sqdem/contact/.
target_sources(sqdem_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/broad_phase.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/candidate_filter.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/narrow_phase.cpp)
# The narrow phase's kernels call sqrt per support value; without errno it is
# one instruction with no libm fallback branch (values unchanged).
# TARGET_DIRECTORY: the target is defined in core/, where the property must be set.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/narrow_phase.cpp TARGET_DIRECTORY sqdem_core
                            PROPERTIES COMPILE_OPTIONS -fno-math-errno)

# Contact detection: broad phase (cell list) and the batch narrow-phase driver.
# The per-pair kernels are header-only (KOKKOS_INLINE_FUNCTION) under
# core/include/sqdem/contact/.
target_sources(sqdem_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/broad_phase.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/narrow_phase.cpp)

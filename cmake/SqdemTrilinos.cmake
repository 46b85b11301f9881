# Debian's Trilinos 13.2 exports plain library lists, not usable targets for
# Tpetra/Belos/MueLu; wrap them in two interface targets. The include dir is
# SYSTEM so that Trilinos' own warnings do not trip -Werror.
if(TARGET sqdem_trilinos)
  return()
endif()
find_package(Kokkos REQUIRED)
find_package(Tpetra REQUIRED)
find_package(Belos REQUIRED)
find_package(MueLu REQUIRED)
find_package(Zoltan2 REQUIRED)  # the particle partition (core/src/parallel)

add_library(sqdem_kokkos INTERFACE)
target_include_directories(sqdem_kokkos SYSTEM INTERFACE ${Kokkos_INCLUDE_DIRS})
target_link_libraries(sqdem_kokkos INTERFACE ${Kokkos_LIBRARIES})
target_link_directories(sqdem_kokkos INTERFACE ${Kokkos_LIBRARY_DIRS})

add_library(sqdem_trilinos INTERFACE)
# MueLu_TPL_INCLUDE_DIRS is left out on purpose: it holds /usr/include, and
# -isystem /usr/include breaks libstdc++'s #include_next.
target_include_directories(sqdem_trilinos SYSTEM INTERFACE ${MueLu_INCLUDE_DIRS}
  ${Belos_INCLUDE_DIRS} ${Tpetra_INCLUDE_DIRS} ${Zoltan2_INCLUDE_DIRS})
# Zoltan2's headers include Scotch's (/usr/include/scotch), again without /usr/include.
set(sqdem_zoltan2_tpl_includes ${Zoltan2_TPL_INCLUDE_DIRS})
list(REMOVE_ITEM sqdem_zoltan2_tpl_includes /usr/include)
target_include_directories(sqdem_trilinos SYSTEM INTERFACE ${sqdem_zoltan2_tpl_includes})
target_link_directories(sqdem_trilinos INTERFACE ${MueLu_LIBRARY_DIRS})
target_link_libraries(sqdem_trilinos INTERFACE ${MueLu_LIBRARIES} ${Belos_LIBRARIES}
  ${Zoltan2_LIBRARIES} ${Tpetra_LIBRARIES} ${MueLu_TPL_LIBRARIES} sqdem_kokkos)

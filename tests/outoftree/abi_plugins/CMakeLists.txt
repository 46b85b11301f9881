# Two copies of a tiny observer built against the installed sqdem with a
# libstdc++ configuration the core was not built with: the registry must
# refuse both from their ABI record, before loading them.
cmake_minimum_required(VERSION 3.18)
project(abi_probe_plugins LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sqdem REQUIRED)
sqdem_add_plugin(old-string-abi CATEGORY observer SOURCES abi_probe.cpp)
target_compile_definitions(sqdem_observer_old_string_abi PRIVATE _GLIBCXX_USE_CXX11_ABI=0
  PROBE_NAME="old-string-abi")
sqdem_add_plugin(debug-containers CATEGORY observer SOURCES abi_probe.cpp)
target_compile_definitions(sqdem_observer_debug_containers PRIVATE _GLIBCXX_DEBUG PROBE_NAME="debug-containers")

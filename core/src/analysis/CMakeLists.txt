# Post-processing maths (mixing index, dispersion) used by the observer
# plugins; in the core so it is testable without loading a plugin.
target_sources(sqdem_core PRIVATE lacey.cpp dispersion.cpp order_statistic.cpp)

# Super-quadric shape geometry: host-side validation and integral properties.
# The per-shape kernel functions are header-only (include/sqdem/geometry/).
target_sources(sqdem_core PRIVATE
  elliptic_integrals.cpp
  projected_area.cpp
  shape_properties.cpp
  shape_validation.cpp)

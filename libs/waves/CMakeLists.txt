# Wave forces on the hull (docs/waves.md): pure C++, no DDS. Models calm, regular, table and
# irregular behind one interface; the closed-form Froude–Krylov box is public for the tests.
harbour_add_library(waves
  SOURCES src/component.cpp src/hull.cpp src/froude_krylov.cpp src/random.cpp src/jonswap.cpp src/regular.cpp
          src/table.cpp src/irregular.cpp src/wave_model.cpp
  DEPS harbour::common)

# The topic contract, generated once by idlc into one C library that everything else links.
# The generated C types never leak past the DDS edge of a service.
idlc_generate(TARGET harbour_idl_generated FILES ${CMAKE_CURRENT_SOURCE_DIR}/harbour.idl
              WARNINGS no-implicit-extensibility)
# idlc_generate gives an INTERFACE target whose sources every consumer would recompile; compile
# them once into a static library instead.
add_library(harbour_idl STATIC)
target_link_libraries(harbour_idl PRIVATE harbour_idl_generated PUBLIC CycloneDDS::ddsc)
target_include_directories(harbour_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
add_library(harbour::idl ALIAS harbour_idl)

# Pure C++ access to the SQLite log (no DDS): schema, batched writer, readers.
harbour_add_library(logstore
  SOURCES src/sqlite.cpp src/schema.cpp src/writer.cpp src/reader.cpp src/models.cpp
  DEPS harbour::common
  PRIVATE_DEPS SQLite::SQLite3)

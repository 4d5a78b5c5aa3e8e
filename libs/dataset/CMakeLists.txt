# harbour::dataset — training samples from the SQLite log (through logstore), feature recipes
# applied, random / by-run splits, CSV export. No DDS.
harbour_add_library(dataset
  SOURCES src/dataset.cpp
  DEPS harbour::ann harbour::logstore harbour::common)

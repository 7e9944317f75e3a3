papertrack_library(cli SOURCES src/args.cpp)

# Orders of names (camera ids, file names) as people read them. Standard library only.
papertrack_library(text SOURCES src/natural_order.cpp)

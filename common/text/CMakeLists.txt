# Text as people read it: orders of names (camera ids, file names), inputs fit for one-line error
# messages. Standard library only.
papertrack_library(text SOURCES src/natural_order.cpp src/one_line.cpp)

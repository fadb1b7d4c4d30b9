pomnet_library(NAME core SOURCES src/clock.cpp PUBLIC_DEPS Threads::Threads)

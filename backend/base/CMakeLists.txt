# Foundation utilities shared by every folder: errors, configs, files, RNG, threads, progress.
add_library(s2c_base STATIC config.cpp csv.cpp fileio.cpp hash.cpp paths.cpp progress.cpp text.cpp
            thread_pool.cpp)
target_link_libraries(s2c_base PUBLIC Threads::Threads yaml-cpp OpenSSL::Crypto)

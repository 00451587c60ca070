# Run as `cmake -DHEADERS=a.hpp;b.hpp -P harden_lcm_headers.cmake` right after lcm-gen.
#
# lcm-gen 1.3.1's C++ decoders trust a string's length prefix: they check
# `len > maxlen - pos` but not `len <= 0`, and then copy `len - 1` bytes, so a
# crafted length (0x80000000: len - 1 overflows to INT_MAX) reads far past the
# buffer. The console decodes untrusted network input, so every string-length
# check gets the missing lower bound (a string's length counts its NUL, so a
# valid one is >= 1). Negative array counts are already safe: std::vector
# resize throws, and comm::decode turns that into "malformed".
#
# The rewrite must find at least one check in every header that has strings;
# a header whose strings no longer match the pattern fails the build, so a
# different lcm-gen is noticed rather than silently left unhardened.
foreach(h ${HEADERS})
  file(READ "${h}" text)
  string(REGEX MATCHALL "assign\\(\\(\\(const char\\*\\)buf\\)" copies "${text}")
  list(LENGTH copies n_copies)
  string(REGEX REPLACE "if\\((__[A-Za-z0-9_]+) > maxlen - pos\\) return -1;"
         "if(\\1 <= 0 || \\1 > maxlen - pos) return -1; /* s2c: lower bound */" text "${text}")
  string(REGEX MATCHALL "/\\* s2c: lower bound \\*/" fixed "${text}")
  list(LENGTH fixed n_fixed)
  if(NOT n_fixed EQUAL n_copies)
    message(FATAL_ERROR "${h}: ${n_copies} string copies but ${n_fixed} hardened length checks; "
                        "lcm-gen output changed, update backend/comm/harden_lcm_headers.cmake")
  endif()
  file(WRITE "${h}" "${text}")
endforeach()

# Writes OUT (a one-line C++ file defining s2c::app::kRevision) with the source
# revision: `git describe --always --dirty --tags` of SRC, or "unknown" where
# SRC is not a git checkout (a release tarball) or git is missing. Run at every
# build by the s2c_revision target (app/CMakeLists.txt); the file is rewritten
# only when the revision changed, so nothing recompiles otherwise.
#   cmake -DSRC=<source dir> -DOUT=<file> -P revision.cmake
set(rev "unknown")
find_program(GIT git)
if(GIT AND EXISTS "${SRC}/.git")
  execute_process(COMMAND "${GIT}" -C "${SRC}" describe --always --dirty --tags
                  OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND out MATCHES "^[A-Za-z0-9._+-]+$")
    set(rev "${out}")
  endif()
endif()
set(text "namespace s2c::app { extern const char* const kRevision; const char* const kRevision = \"${rev}\"; }\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()

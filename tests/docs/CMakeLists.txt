# Docs and the command line's manuals cannot drift:
#   test_manuals        the man pages (packaging/man) and bash completion (packaging/completion)
#                       against the CLI's own --help; --version; unknown commands
#   test_doc_examples   every fenced block tagged `sh runnable` in README.md and docs/*.md
#                       runs and exits 0 (docs/DOCS.md)
# Runs `s2c CMD --help` for every command (about 40): seconds on an idle machine.
s2c_add_test(test_manuals SOURCES test_manuals.cpp LABELS e2e TIMEOUT 600)
target_compile_definitions(test_manuals PRIVATE S2C_EXE="$<TARGET_FILE:s2c>" S2C_MAN_DIR="${PROJECT_BINARY_DIR}/packaging/man/man1"
                           S2C_COMPLETION="${PROJECT_BINARY_DIR}/packaging/completion/s2c")  # made by packaging/
add_dependencies(test_manuals s2c s2c_man s2c_completion)

# The examples are read when the binary lists its tests, so the binary is
# rebuilt (and its test list rediscovered) whenever a doc changes.
file(GLOB S2C_DOC_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
list(APPEND S2C_DOC_FILES ${PROJECT_SOURCE_DIR}/README.md)
set_source_files_properties(test_doc_examples.cpp PROPERTIES OBJECT_DEPENDS "${S2C_DOC_FILES}")
s2c_add_test(test_doc_examples SOURCES test_doc_examples.cpp LIBS s2c_base LABELS e2e TIMEOUT 120)
target_compile_definitions(test_doc_examples PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_doc_examples s2c)

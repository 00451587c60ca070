# training/eval: game records, rates, Elo + bootstrap, exploitability (full and
# split sample), seed-level statistics, curves,
# the report (needs gnuplot for the figures); and `s2c report` end to end.
s2c_add_test(test_eval SOURCES test_games.cpp test_aggregate.cpp test_elo.cpp test_curves.cpp test_report.cpp
             test_transfer.cpp test_exploitability.cpp test_seedstats.cpp test_tournament_keys.cpp test_compare.cpp
             LIBS s2c_training)

s2c_add_test(test_eval_cli SOURCES test_report_cli.cpp LIBS s2c_training LABELS e2e)
target_compile_definitions(test_eval_cli PRIVATE S2C_EXE="${S2C_EXE}")
add_dependencies(test_eval_cli s2c)

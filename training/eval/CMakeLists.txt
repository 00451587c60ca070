# training/eval: game records, win/safe rates, Elo (Bradley–Terry MM) with
# bootstrap intervals, empirical exploitability (full-sample and split-sample),
# seed-level statistics (cluster bootstrap, paired tests), training curves, and the
# experiment report (Markdown, CSV, LaTeX, gnuplot figures).
target_sources(s2c_training PRIVATE
  games.cpp aggregate.cpp elo.cpp exploitability.cpp seedstats.cpp curves.cpp paper.cpp plots.cpp report.cpp transfer.cpp compare.cpp)

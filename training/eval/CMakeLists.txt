# training/eval: game records, win/safe rates, Elo (Bradley–Terry MM) with
# bootstrap intervals, empirical exploitability, training curves, and the
# experiment report (Markdown, CSV, LaTeX, gnuplot figures).
target_sources(s2c_training PRIVATE
  games.cpp aggregate.cpp elo.cpp exploitability.cpp curves.cpp paper.cpp plots.cpp report.cpp transfer.cpp)

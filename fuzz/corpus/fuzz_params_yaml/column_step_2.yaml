# Robust mode with the columns sampled every second row (faster, see README "Robust mode").
mode: robust
scan:
  column_step: 2

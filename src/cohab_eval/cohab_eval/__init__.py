"""cohab_eval: the evaluation of section 4 without ROS (instance sets, runs, tables, figures)."""

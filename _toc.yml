format: jb-book
root: intro
parts:
  - caption: The lesson
    numbered: false
    chapters:
      - file: chapters/00_why_trajectories
      - file: chapters/01_path_vs_trajectory
      - file: chapters/02_polynomials
      - file: chapters/03_nonholonomic
      - file: chapters/04_flatness
      - file: chapters/05_pipeline
      - file: chapters/06_time_scaling
      - file: chapters/07_optimization
      - file: chapters/08_interactive_planner
      - file: chapters/09_open_closed_loop
      - file: chapters/10_summary
  - caption: Exercises
    chapters:
      - file: exercises/ex1_cubic
      - file: exercises/ex2_flatness
      - file: exercises/ex3_timescaling
      - file: exercises/ex4_drivable
      - file: exercises/ex5_min_snap_qp
      - file: exercises/ex6_closed_loop
  - caption: Reference
    chapters:
      - file: bibliography

format: jb-book
root: intro
parts:
  - caption: The lesson
    chapters:
      - file: chapters/02_polynomials
  - caption: Reference
    chapters:
      - file: bibliography

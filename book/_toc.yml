format: jb-book
root: intro
parts:
  - caption: Appendices
    chapters:
      - file: appendices/magic-formula
      - file: appendices/parameters

format: jb-book
root: intro
parts:
  - caption: The thesis, chapter by chapter
    chapters:
      - file: ch2/string-models
        sections:
          - file: ch2/stability
      - file: ch3/energy-flow
      - file: ch5/hopf-and-pitchfork
  - caption: Appendices
    chapters:
      - file: appendices/magic-formula
      - file: appendices/parameters
      - file: appendices/numerical-bifurcation

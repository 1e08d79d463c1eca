format: jb-book
root: intro
parts:
  - caption: The thesis, chapter by chapter
    chapters:
      - file: ch2/string-models
        sections:
          - file: ch2/stability
      - file: ch3/energy-flow
      - file: ch4/nonlinear-models
        sections:
          - file: ch4/rigid-ring
      - file: ch5/hopf-and-pitchfork
        sections:
          - file: ch5/contact-patch
          - file: ch5/turn-slip
          - file: ch5/turn-slip-lateral
          - file: ch5/bistability
      - file: ch6/frequency-response
        sections:
          - file: ch6/energy
          - file: ch6/modes
          - file: ch6/stability
          - file: ch6/limit-cycle
          - file: ch6/beyond-one-frequency
      - file: conclusions
      - file: scorecard
  - caption: Beyond the thesis
    chapters:
      - file: beyond/which-parameter-matters
      - file: beyond/tolerance-atlas
  - caption: Your own gear
    chapters:
      - file: gear/your-own-gear
  - caption: Appendices
    chapters:
      - file: appendices/magic-formula
      - file: appendices/parameters
      - file: appendices/numerical-bifurcation
  - caption: Reference
    chapters:
      - file: api/index
        sections:
          - file: api/parameters
          - file: api/tyres
          - file: api/models
          - file: api/studies
          - file: api/gear
          - file: api/continuation

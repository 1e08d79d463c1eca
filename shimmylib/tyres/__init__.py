"""Tyre models: the one registry of names, the string models of chapter 2, the Magic Formula of
Appendix I, supplier property files (.tir) and the tyre-only protocol."""

"""Project tooling for the book: stage, execute, check. Not part of shimmylib."""
